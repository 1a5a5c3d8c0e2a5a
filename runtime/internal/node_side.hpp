// node_side.hpp — the traversal's side test for one node, internal to lucent_runtime.
//
// The order update (order_update.cpp) must decide every side exactly as the full traversal does, so
// that its index buffers are identical; it calls the traversal's own test (traversal.cpp) rather than a
// copy of it.
#pragma once

#include "lucent/runtime.hpp"

namespace lucent::detail {

/// True when the viewer is in front of the node's plane, as back_to_front_triangles decides it:
/// exactly for the plane through plane_points when `exact_planes` (models whose nodes have them), from
/// the rounded plane otherwise. On the plane: false.
bool viewer_in_front(const BspNode& node, const View& view, bool exact_planes);

/// True when the model's nodes carry exact plane points (a valid model has them on all or none).
bool model_has_plane_points(const BspModel& model);

}  // namespace lucent::detail
