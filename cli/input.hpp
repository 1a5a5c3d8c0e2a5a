// cli/input.hpp — how the CLI turns an INPUT argument into a Scene or a BspModel.
#pragma once

#include <string>

#include "lucent/geometry.hpp"
#include "lucent/render.hpp"
#include "lucent/runtime.hpp"

namespace lucent::cli {

/// True for a path ending in .lbsp (any case).
bool is_lbsp_path(const std::string& path);

/// A scene file (.json), a bare mesh (.obj .ply .off .stl), or `gen:NAME[:JSON]` for a procedural scene
/// (`gen:soup:{"n":1000,"seed":7}`). A missing file is reported by name. Throws InputError / CliError.
Scene load_input_scene(const std::string& input, const LoadOptions& options);

/// What `settings` must carry per object of flat_model(scene) or build_bsp(scene) that a .lbsp does
/// not: the materials' alpha cut-offs, back-face culling (doubleSided false) and texture wraps.
void set_object_settings(const Scene& scene, RenderSettings& settings);

/// read_lbsp, with a missing file reported by name. Throws LbspError / CliError.
BspModel read_model(const std::string& path);

/// The .lbsp format version from the header (magic "LBSP" then a uint32), or -1 when unreadable.
int lbsp_version(const std::string& path);

}  // namespace lucent::cli
