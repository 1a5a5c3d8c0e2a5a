// cli/render_commands.cpp — `lucent render` and `lucent compare`, on the render.hpp API.
//
// INPUT is a scene or mesh (loaded, then built in memory when a method needs the BSP) or a .lbsp (read;
// it then serves as the "original" too, so the baselines sort its fragments). Scenes without cameras
// get default_cameras(bounds).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "input.hpp"
#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/render.hpp"
#include "lucent/runtime.hpp"
#include "output_file.hpp"

namespace lucent::cli {

namespace fs = std::filesystem;

namespace {

// What both commands draw: the original (unsplit) model and, when needed, the BSP model.
struct Models {
  BspModel original;
  BspModel bsp;
  bool has_bsp = false;
  bool from_lbsp = false;
  std::vector<Camera> cameras;
  RenderSettings per_object;    ///< set_object_settings of the scene (a .lbsp does not carry them)
  std::vector<Mirror> mirrors;  ///< the scene's, unless --no-mirrors

  /// `settings` with the scene's per-object settings and mirrors.
  RenderSettings with_scene(RenderSettings settings) const {
    settings.alpha_cutoff = per_object.alpha_cutoff;
    settings.cull_back_objects = per_object.cull_back_objects;
    settings.texture_wrap = per_object.texture_wrap;
    settings.mirrors = mirrors;
    return settings;
  }
};

Models load_models(const InputArgs& input, const BuildOptions& build, bool need_bsp) {
  Models m;
  Bounds bounds;
  if (is_lbsp_path(input.path)) {
    m.bsp = read_model(input.path);
    m.original = m.bsp;
    m.has_bsp = true;
    m.from_lbsp = true;
    for (int k = 0; k < 3; ++k) {
      bounds.min[k] = m.bsp.bounds_min[k];
      bounds.max[k] = m.bsp.bounds_max[k];
    }
  } else {
    Scene scene = load_input_scene(input.path, input.load);
    m.original = flat_model(scene);
    if (need_bsp) {
      BuildOptions bo = build;
      bo.exact_vertices = false;
      BuildResult built = build_bsp(scene, bo);
      m.bsp = std::move(built.model);
      m.has_bsp = true;
    }
    m.cameras = scene.cameras;
    m.mirrors = scene.mirrors;
    bounds = scene.bounds();
    set_object_settings(scene, m.per_object);
  }
  if (m.cameras.empty() && !bounds.empty()) m.cameras = default_cameras(bounds);
  if (m.cameras.empty()) m.cameras.push_back(Camera{});
  return m;
}

Camera choose_camera(const Models& m, const CameraArgs& v) {
  Camera cam;
  if (v.eye) {
    cam.name.clear();
    cam.eye = *v.eye;
    if (v.target) {
      cam.target = *v.target;
    } else {
      const BspModel& b = m.original;
      cam.target = 0.5 * (glm::dvec3(b.bounds_min[0], b.bounds_min[1], b.bounds_min[2]) +
                          glm::dvec3(b.bounds_max[0], b.bounds_max[1], b.bounds_max[2]));
    }
  } else {
    if (v.camera < 0 || std::size_t(v.camera) >= m.cameras.size())
      throw CliError(kExitUsage, "--camera " + std::to_string(v.camera) + " is out of range (the scene has " +
                                     std::to_string(m.cameras.size()) + " cameras, 0.." +
                                     std::to_string(m.cameras.size() - 1) + ")");
    cam = m.cameras[std::size_t(v.camera)];
  }
  if (v.up) cam.up = *v.up;
  if (v.fov) cam.fov_deg = *v.fov;
  if (v.ortho) cam.orthographic = true;
  if (cam.target == cam.eye) throw CliError(kExitUsage, "the camera's eye and target are the same point");
  return cam;
}

std::string describe(const Camera& c) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s%seye %.6g,%.6g,%.6g target %.6g,%.6g,%.6g fov %.4g%s", c.name.c_str(),
                c.name.empty() ? "" : ": ", c.eye.x, c.eye.y, c.eye.z, c.target.x, c.target.y, c.target.z,
                c.fov_deg, c.orthographic ? " (orthographic)" : "");
  return buf;
}

}  // namespace

int run(const RenderCommand& c) {
  check_output_path(c.output);
  Models m = load_models(c.input, c.build, method_needs_bsp(c.method));
  Camera camera = choose_camera(m, c.camera);

  const RenderSettings settings = m.with_scene(c.settings);
  Renderer renderer;
  MethodResult r = render_method(renderer, c.method, m.original, m.has_bsp ? &m.bsp : nullptr, camera,
                                 settings, c.max_layers);
  try {
    write_png(c.output, r.image);
  } catch (const std::exception& e) {
    throw CliError(kExitIo, e.what());
  }
  std::printf("method: %s\n", c.method.c_str());
  std::printf("camera: %s\n", describe(camera).c_str());
  std::printf("size: %dx%d\n", r.image.width, r.image.height);
  std::printf("order_ms: %.4f\n", r.order_ms);
  std::printf("draw_ms: %.4f\n", r.stats.draw_ms);
  std::printf("passes: %d\n", r.stats.passes);
  std::printf("triangles: %zu\n", r.stats.triangles);
  if (!settings.mirrors.empty()) std::printf("mirrors: %zu\n", settings.mirrors.size());
  std::printf("output: %s\n", c.output.c_str());
  return kExitOk;
}

int run(const CompareCommand& c) {
  CompareOptions options = c.options;

  // The folder is created by compare_methods; its parent must exist and it must not be a file.
  std::error_code ec;
  fs::path dir(options.out_dir);
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw CliError(kExitIo, "cannot write " + options.out_dir + ": it is a file, not a folder");
  if (!fs::exists(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec) throw CliError(kExitIo, "cannot create folder " + options.out_dir + ": " + ec.message());
  }

  bool need_bsp = method_needs_bsp(options.reference);
  for (const std::string& method : options.methods) need_bsp = need_bsp || method_needs_bsp(method);
  Models m = load_models(c.input, c.build, need_bsp);
  options.camera = choose_camera(m, c.camera);
  options.settings = m.with_scene(options.settings);

  std::vector<CompareRow> rows;
  try {
    rows = compare_methods(m.original, m.has_bsp ? m.bsp : m.original, options);
  } catch (const RenderError&) {
    throw;
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw CliError(kExitIo, e.what());  // a PNG or metrics.json that could not be written
  }

  std::printf("input: %s%s\n", c.input.path.c_str(),
              m.from_lbsp ? " (.lbsp: the baselines sort its fragments)" : "");
  std::printf("camera: %s\n", describe(options.camera).c_str());
  std::printf("size: %dx%d, reference: %s\n", options.settings.width, options.settings.height,
              options.reference.c_str());
  std::fputs(format_compare_table(rows).c_str(), stdout);
  for (const CompareRow& r : rows)
    if (r.unresolved_nodes > 0)
      std::printf("%s: growth %.4f, unresolved %zu nodes, %zu triangles (ordered by centroid depth)\n",
                  r.name.c_str(), r.growth, r.unresolved_nodes, r.unresolved_triangles);
  fs::path out(options.out_dir);
  std::printf("images: %s/<method>.png, diffs: %s/diff-<method>.png\n", out.string().c_str(),
              out.string().c_str());
  std::printf("sheet: %s\n", (out / "sheet.png").string().c_str());
  std::printf("metrics: %s\n", (out / "metrics.json").string().c_str());
  return kExitOk;
}

}  // namespace lucent::cli
