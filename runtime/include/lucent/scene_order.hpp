// lucent/scene_order.hpp — moving objects and frame-to-frame updates (included by lucent/runtime.hpp).
//
// Once: load each model, make a SceneOrder of them (moving objects) and, per model, an OrderUpdate (the
// index buffer kept from frame to frame). Every frame: set the transforms that changed, call
// SceneOrder::order(view) for the models' draw order, and for each model OrderUpdate::update() with
// SceneOrder::local_view(model, view); upload the byte ranges it returns. Both classes keep a pointer
// to their models, which must outlive them unchanged. Neither is safe to call from several threads at
// once on the same object (each keeps per-frame state); different objects are independent.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "lucent/runtime.hpp"

namespace lucent {

/// world = rotation * local + translation. The rotation is row-major, orthonormal, determinant +1 (a
/// reflection would flip the models' plane sides; SceneOrder::set_transform checks it within 1e-9).
struct RigidTransform {
  double rotation[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double translation[3] = {0, 0, 0};
};

/// The view as seen from a model's own frame: eye = R^T (eye - t), direction = R^T direction.
View view_in_model_frame(const RigidTransform& transform, const View& world);

/// The models' draw order for one view, and where it is approximate.
struct SceneOrderResult {
  std::vector<uint32_t> models;  ///< model indices, far to near: draw in this order
  /// Pairs (a < b) for which no separating plane with a margin was found (their world hulls overlap,
  /// or nearly touch): nothing orders them exactly without building them into one tree.
  std::vector<std::pair<uint32_t, uint32_t>> overlapping;
  /// Sets of models (each ascending, sets ordered by first member) whose separating planes order
  /// them cyclically for this view: A before B before C before A. No order of whole models is right.
  std::vector<std::vector<uint32_t>> cycles;
  /// True when the order is exact: each model's own order is (BSP), and so is the order among them.
  bool exact() const { return overlapping.empty() && cycles.empty(); }
};

/// Orders several moving models among themselves.
///
/// Two models are ordered exactly when a plane separates their world convex hulls (of the vertices of
/// their translucent triangles): seen from the eye's side of it, the model on the other side is
/// farther, for every ray (a ray crosses the plane at most once); for an eye on the plane no ray meets
/// both. The plane is found by Gilbert's distance algorithm (Gilbert 1966, "An iterative procedure for
/// computing the minimum of a quadratic form on a convex set") on the Minkowski difference of the two
/// vertex sets, stopped as soon as a direction separates them with a margin of 2^-30 of their
/// coordinates' magnitude (so that rounding cannot put the eye on the wrong side: the plane is put in
/// the middle of the gap, and an eye within rounding of it is in the gap, where both orders are right),
/// or after 64 steps: the pair is then reported as overlapping. Each pair's plane is cached: a frame in
/// which neither model moved reuses it, and after a move the cached direction is tried first (one pass
/// over the vertices when it still separates them).
///
/// The planes give "before" constraints; strongly connected sets of them (Tarjan 1972) are the cycles.
/// The fallback, documented and deterministic: the sets (single models or cycles) are emitted in an
/// order that respects every constraint between them, choosing among the free ones the one whose
/// farthest member centroid is farthest from the eye (largest dot(c, direction) when orthographic);
/// a cycle's members are drawn by centroid, far to near; overlapping pairs get no constraint and so are
/// ordered by the same rule. Centroids are area-weighted over the translucent triangles. Ties: lower
/// model index first.
///
/// Cost per frame: O(models^2) for the pairs whose models did not move, plus one or more passes over
/// both vertex sets for each pair with a moved model.
class SceneOrder {
 public:
  SceneOrder() = default;
  /// Every model must be valid and outlive the SceneOrder unchanged. Transforms start as identity.
  /// Throws std::invalid_argument for a null model or one with no translucent triangles.
  explicit SceneOrder(std::vector<const BspModel*> models);

  std::size_t model_count() const { return models_.size(); }
  const BspModel& model(std::size_t index) const { return *models_.at(index).model; }
  /// Throws std::invalid_argument when the rotation is not orthonormal with determinant +1 (1e-9) or
  /// a value is not finite; std::out_of_range for a bad index.
  void set_transform(std::size_t model, const RigidTransform& transform);
  const RigidTransform& transform(std::size_t model) const { return models_.at(model).transform; }
  /// The view to give this model's BackToFrontOrder or OrderUpdate.
  View local_view(std::size_t model, const View& world) const {
    return view_in_model_frame(models_.at(model).transform, world);
  }

  /// The order among the models for `view` (world space). The reference stays valid until the next call.
  const SceneOrderResult& order(const View& view);

  /// The plane the last order() used for models a != b: true and plane = (n, d) with n unit, where
  /// n.p + d > 0 for every hull vertex p of a and < 0 for every one of b; false for an overlapping pair
  /// (or before the first order()).
  bool separating_plane(std::size_t a, std::size_t b, double plane[4]) const;

  /// For tests and benchmarks: support passes over vertex sets made by the last order() call.
  std::size_t last_support_passes() const { return support_passes_; }

 private:
  struct Model {
    const BspModel* model = nullptr;
    RigidTransform transform;
    std::vector<double> local;  // vertices of the translucent triangles, x y z, model frame
    double local_centroid[3] = {0, 0, 0};
    double local_radius = 0;  // max |p| over local
    bool moved = true;
  };
  struct Pair {
    bool separated = false;
    bool valid = false;               // computed for the current transforms
    double normal[3] = {1, 0, 0};     // unit, from the second model's hull toward the first's
    double offset = 0;                // plane normal . x = offset, in the middle of the gap
    double direction[3] = {0, 0, 0};  // the cached search direction (world)
  };
  void separate(std::size_t a, std::size_t b, Pair& pair);
  void support(const Model& m, const double world_dir[3], double out_point[3], double& out_value);

  std::vector<Model> models_;
  std::vector<Pair> pairs_;  // a < b, at a * n + b
  SceneOrderResult result_;
  std::size_t support_passes_ = 0;
  // Scratch of order(): constraint graph and Tarjan's state.
  std::vector<std::vector<uint32_t>> after_;
  std::vector<double> depth_;
  std::vector<int32_t> component_;
};

/// A byte range of an index buffer: [offset, offset + size).
struct ByteRange {
  std::size_t offset = 0;
  std::size_t size = 0;
};

/// The BSP order of one model kept from frame to frame: an update rewrites, in the caller's index buffer
/// (the order of the previous view), only the parts the new view changed, and says which bytes changed,
/// so that only those are uploaded (glBufferSubData).
///
/// In a back-to-front BSP order every subtree occupies one contiguous range of the buffer, whose place
/// depends only on the sides of its ancestors' planes; the eye crossing node N's plane swaps N's two
/// subtrees (and moves N's own triangles) inside N's range and changes nothing outside it. So the
/// update keeps, per node, the side the previous view was on and where its subtree's range starts.
/// Each frame it decides the new view's side of every node plane exactly as BackToFrontOrder does (the
/// same float filter over flat plane arrays, AVX2 where the processor has it, the exact test where the
/// filter cannot decide), finds the topmost nodes whose side changed and writes only their subtrees
/// anew, each into its own range. Unresolved leaves (a split budget) are sorted by centroid depth for
/// every view, so they are re-sorted every frame. Within the rewritten ranges the new values are compared
/// with the buffer's: the reported ranges hold exactly the values that differ. The result is byte for
/// byte BackToFrontOrder::indices for the new view.
///
/// Cost per update: the side tests of all nodes (16 bytes per node read, one bit written), plus the
/// rewritten subtrees (the full order's walk, its steps from those side bits), one pass over them that
/// copies them into the buffer while comparing, and the unresolved leaves' sorts. A step that crosses a
/// plane near the root rewrites most of the buffer. On the models of lucent_frame_update_bench a 1-degree
/// orbit step rewrites 25 to 86 % of the triangles and an update takes 1.1 to 1.5 times a full order
/// (0.6 to 1.3 on walks): most of what a full order writes moves anyway, and what the update saves is
/// upload, not CPU time (docs/performance.md). Memory: 12 bytes and 2 bits per node, a scratch buffer
/// of index_count() values, and one of the changed ranges' ends (grown as needed, at most about
/// index_count() values). No allocation per update once the scratch lists have their capacity.
class OrderUpdate {
 public:
  OrderUpdate();
  /// Prepares the model's BackToFrontOrder (its errors: std::invalid_argument) and the per-node state;
  /// keeps a pointer to the model (valid, unchanged, outliving this).
  explicit OrderUpdate(const BspModel& model);
  OrderUpdate(const BspModel&&) = delete;  // would keep a pointer to a temporary
  OrderUpdate(OrderUpdate&&) noexcept;
  OrderUpdate& operator=(OrderUpdate&&) noexcept;
  ~OrderUpdate();

  /// uint32 values of the translucent index buffer: 3 per translucent triangle.
  std::size_t index_count() const { return 3 * full_.triangle_count(); }
  /// The full order for `view` into indices[0, index_count()) (what BackToFrontOrder::indices writes).
  void reset(const View& view, uint32_t* indices);
  /// `indices` must hold what the last reset() or update() left there. Rewrites it for `view` and
  /// returns the byte ranges that changed (ascending, disjoint, not adjacent, each a whole number of
  /// uint32 values; empty when nothing changed), valid until the next call. Throws std::logic_error
  /// before the first reset().
  const std::vector<ByteRange>& update(const View& view, uint32_t* indices);
  /// Bytes in the ranges of the last update (or all of them after reset): for benchmarks.
  std::size_t last_changed_bytes() const { return changed_bytes_; }
  /// Triangles the last update wrote anew (rewritten subtrees and unresolved leaves): for benchmarks.
  std::size_t last_rewritten_triangles() const { return rewritten_; }

 private:
  struct State;
  BackToFrontOrder full_;
  std::unique_ptr<State> state_;
  std::vector<ByteRange> changed_;
  std::size_t changed_bytes_ = 0, rewritten_ = 0;
  bool has_order_ = false;
};

}  // namespace lucent
