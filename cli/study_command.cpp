// cli/study_command.cpp — `lucent study`: the speed/accuracy trade of every method, measured.
//
// For every scene given, every camera (the scene's own, then --orbit N on a circle around the bounds)
// and every method, the image is compared with the exact CPU ray cast (render.hpp's ray_cast, raycast:N)
// and timed as `lucent compare` times it (measure_method, compare_row). The BSP-based methods run once
// per split budget (--budgets, BuildOptions::max_growth): each budget's BSP is built once per scene and
// serves every camera. Mirrors are never drawn (most methods cannot draw them).
//
// Outputs, in -o DIR, each written atomically once everything is measured:
//   study.csv   one row per scene x camera x method x parameter (the columns are kCsvHeader)
//   study.md    one table per scene: per method and parameter, the mean over cameras of the times and
//               errors, and the worst max error
//   pareto.csv  per method and parameter, over every scene and camera, the geometric mean of frame ms
//               and the mean share of pixels off by more than 2, and on_front: 1 for the points no other
//               point beats on both (the Pareto front of time against error)
//   budget.csv  per scene and budget, the BSP's growth, unresolved triangles, build seconds and error
// scripts/study-plot draws pareto.png and budget.png from the last two.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "input.hpp"
#include "lucent/atomic_file.hpp"
#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/render.hpp"
#include "lucent/runtime.hpp"

namespace lucent::cli {

namespace fs = std::filesystem;

namespace {

const char* kCsvHeader =
    "scene,camera,method,parameter,precompute_s,order_ms,draw_ms,frame_ms,passes,fragments,gpu_bytes,"
    "max_error,rmse,off2_share,off8_share,growth,unresolved_triangles";

struct StudyRow {
  std::string scene, camera, method, parameter;
  double precompute_s = 0.0, order_ms = 0.0, draw_ms = 0.0;
  int passes = 0;
  std::size_t fragments = 0, gpu_bytes = 0;
  ImageMetrics metrics;
  double growth = 1.0;
  std::size_t unresolved_triangles = 0;
  double frame_ms() const { return order_ms + draw_ms; }
};

/// The means over cameras (or over scenes and cameras) of one method and parameter.
struct Summary {
  std::string scene, method, parameter;
  int n = 0;
  double precompute_s = 0.0, order_ms = 0.0, draw_ms = 0.0, frame_ms = 0.0, passes = 0.0, fragments = 0.0,
         gpu_bytes = 0.0, rmse = 0.0, off2 = 0.0, off8 = 0.0, growth = 0.0, unresolved = 0.0;
  /// The geometric mean of frame_ms: over scenes of very different cost (FlightHelmet's opaque helmet
  /// takes ten times the others), each scene's ratios count alike and the heaviest does not decide.
  double frame_ms_geometric = 0.0;
  int worst_max_error = 0;
};

/// One BSP of a scene, built under one budget.
struct Budgeted {
  double max_growth = 0.0;  ///< 0: no budget
  std::string label;        ///< "none" or G
  BspModel model;
  BuildStats stats;
};

std::string budget_label(double max_growth) {
  if (max_growth <= 0.0) return "none";
  char text[32];
  std::snprintf(text, sizeof text, "%g", max_growth);
  return text;
}

/// `n` cameras on a circle around the bounds' centre, 25 degrees above the horizontal plane (+Y up),
/// at the distance default_cameras uses (2.5 bounding radii, 50 degrees field of view).
std::vector<Camera> orbit_cameras(const Bounds& bounds, int n) {
  const glm::dvec3 center = bounds.empty() ? glm::dvec3(0.0) : bounds.center();
  double radius = bounds.empty() ? 1.0 : 0.5 * bounds.diagonal();
  if (!(radius > 0.0)) radius = 1.0;
  const double pi = 3.14159265358979323846;
  const double elevation = 25.0 * pi / 180.0;
  std::vector<Camera> cameras;
  for (int i = 0; i < n; ++i) {
    const double azimuth = 2.0 * pi * (double(i) + 0.125) / double(n);
    Camera c;
    c.name = "orbit" + std::to_string(i);
    const glm::dvec3 dir(std::cos(elevation) * std::sin(azimuth), std::sin(elevation),
                         std::cos(elevation) * std::cos(azimuth));
    c.eye = center + 2.5 * radius * dir;
    c.target = center;
    c.up = glm::dvec3(0.0, 1.0, 0.0);
    c.fov_deg = 50.0;
    cameras.push_back(c);
  }
  return cameras;
}

/// "peel-front:4" -> {"peel-front", "4"}; a method without a parameter -> {name, ""}.
std::pair<std::string, std::string> split_method(const std::string& method) {
  const std::size_t colon = method.find(':');
  if (colon == std::string::npos) return {method, ""};
  return {method.substr(0, colon), method.substr(colon + 1)};
}

std::string scene_label(const std::string& input) {
  if (input.rfind("gen:", 0) == 0) return input;
  return fs::path(input).filename().string();
}

/// A CSV field: quoted (quotes doubled) when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

std::string csv_row(const StudyRow& r) {
  std::string s = csv_field(r.scene) + "," + csv_field(r.camera) + "," + csv_field(r.method) + "," +
                  csv_field(r.parameter);
  for (double v : {r.precompute_s, r.order_ms, r.draw_ms, r.frame_ms()}) s += "," + number(v);
  s += "," + std::to_string(r.passes) + "," + std::to_string(r.fragments) + "," +
       std::to_string(r.gpu_bytes) + "," + std::to_string(r.metrics.max_abs);
  for (double v : {r.metrics.rmse, r.metrics.frac_gt2, r.metrics.frac_gt8, r.growth}) s += "," + number(v);
  return s + "," + std::to_string(r.unresolved_triangles) + "\n";
}

/// Means per method and parameter, per scene (`per_scene`) or over all of them, in first-seen order.
std::vector<Summary> summarize(const std::vector<StudyRow>& rows, bool per_scene) {
  std::vector<Summary> out;
  for (const StudyRow& r : rows) {
    Summary* s = nullptr;
    for (Summary& candidate : out)
      if ((!per_scene || candidate.scene == r.scene) && candidate.method == r.method &&
          candidate.parameter == r.parameter)
        s = &candidate;
    if (!s) {
      out.emplace_back();
      s = &out.back();
      s->scene = per_scene ? r.scene : "";
      s->method = r.method;
      s->parameter = r.parameter;
    }
    ++s->n;
    s->precompute_s += r.precompute_s;
    s->order_ms += r.order_ms;
    s->draw_ms += r.draw_ms;
    s->frame_ms += r.frame_ms();
    s->frame_ms_geometric += std::log(std::max(r.frame_ms(), 1e-6));
    s->passes += r.passes;
    s->fragments += double(r.fragments);
    s->gpu_bytes += double(r.gpu_bytes);
    s->rmse += r.metrics.rmse;
    s->off2 += r.metrics.frac_gt2;
    s->off8 += r.metrics.frac_gt8;
    s->growth += r.growth;
    s->unresolved += double(r.unresolved_triangles);
    s->worst_max_error = std::max(s->worst_max_error, r.metrics.max_abs);
  }
  for (Summary& s : out) {
    const double n = double(s.n);
    for (double* v : {&s.precompute_s, &s.order_ms, &s.draw_ms, &s.frame_ms, &s.passes, &s.fragments,
                      &s.gpu_bytes, &s.rmse, &s.off2, &s.off8, &s.growth, &s.unresolved})
      *v /= n;
    s.frame_ms_geometric = std::exp(s.frame_ms_geometric / n);
  }
  return out;
}

/// on_front[i]: no other summary is at most as slow (frame_ms_geometric) and at most as wrong (off2) with one
/// of the two strictly less. Equal points are all on the front.
std::vector<bool> pareto_front(const std::vector<Summary>& points) {
  std::vector<bool> on(points.size(), true);
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = 0; j < points.size() && on[i]; ++j) {
      const Summary &a = points[i], &b = points[j];
      if (b.frame_ms_geometric <= a.frame_ms_geometric && b.off2 <= a.off2 &&
          (b.frame_ms_geometric < a.frame_ms_geometric || b.off2 < a.off2))
        on[i] = false;
    }
  return on;
}

std::string pareto_csv(const std::vector<Summary>& all) {
  const std::vector<bool> on = pareto_front(all);
  std::string s = "method,parameter,frame_ms,off2_share,rmse,max_error,on_front\n";
  for (std::size_t i = 0; i < all.size(); ++i)
    s += csv_field(all[i].method) + "," + csv_field(all[i].parameter) + "," +
         number(all[i].frame_ms_geometric) + "," + number(all[i].off2) + "," + number(all[i].rmse) + "," +
         std::to_string(all[i].worst_max_error) + "," + (on[i] ? "1" : "0") + "\n";
  return s;
}

std::string budget_csv(const std::vector<Summary>& per_scene, const std::vector<std::string>& bsp_methods) {
  std::string s =
      "scene,method,parameter,growth,unresolved_triangles,precompute_s,frame_ms,off2_share,rmse,"
      "max_error\n";
  for (const Summary& r : per_scene) {
    if (std::find(bsp_methods.begin(), bsp_methods.end(), r.method) == bsp_methods.end()) continue;
    s += csv_field(r.scene) + "," + csv_field(r.method) + "," + csv_field(r.parameter) + "," +
         number(r.growth) + "," + number(r.unresolved) + "," + number(r.precompute_s) + "," +
         number(r.frame_ms) + "," + number(r.off2) + "," + number(r.rmse) + "," +
         std::to_string(r.worst_max_error) + "\n";
  }
  return s;
}

struct SceneFacts {
  std::string label;
  std::size_t translucent = 0, opaque = 0;
  int scene_cameras = 0, orbit_cameras = 0;
};

std::string study_md(const StudyCommand& c, const std::string& reference,
                     const std::vector<SceneFacts>& scenes, const std::vector<Summary>& per_scene) {
  std::string s = "# lucent study\n\n";
  char line[512];
  std::string budgets;
  for (double b : c.budgets) budgets += (budgets.empty() ? "" : ", ") + budget_label(b);
  std::snprintf(line, sizeof line,
                "%zu scenes, %dx%d pixels, reference `%s`, %d timed run(s) after a warm-up (the fastest), "
                "split budgets of the BSP: %s.\n\n",
                scenes.size(), c.settings.width, c.settings.height, reference.c_str(), c.runs,
                budgets.c_str());
  s += line;
  s +=
      "Per method and parameter, the mean over the cameras of frame ms (order + draw), of the errors against "
      "the reference (RMSE of the 0-255 channels; share of pixels whose largest channel error is above 2 "
      "and above 8) and of the counters; max error is the worst over the cameras. GPU bytes: the vertex and "
      "index buffers of the model drawn plus the method's own targets, beyond the frame every method "
      "shares.\n";
  for (const SceneFacts& f : scenes) {
    std::snprintf(
        line, sizeof line,
        "\n## %s\n\n%zu translucent and %zu opaque triangles; %d cameras (%d of the scene, %d on the "
        "orbit).\n\n",
        f.label.c_str(), f.translucent, f.opaque, f.scene_cameras + f.orbit_cameras, f.scene_cameras,
        f.orbit_cameras);
    s += line;
    s +=
        "| method | parameter | frame ms | order ms | draw ms | build s | passes | fragments | GPU MiB | max "
        "error | RMSE | > 2 % | > 8 % | growth | unresolved |\n";
    s += "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const Summary& r : per_scene) {
      if (r.scene != f.label) continue;
      std::snprintf(line, sizeof line,
                    "| %s | %s | %.3f | %.3f | %.3f | %.3f | %.1f | %.0f | %.2f | %d | %.3f | %.3f | %.3f | "
                    "%.3f | %.0f |\n",
                    r.method.c_str(), r.parameter.empty() ? "" : r.parameter.c_str(), r.frame_ms, r.order_ms,
                    r.draw_ms, r.precompute_s, r.passes, r.fragments, r.gpu_bytes / (1024.0 * 1024.0),
                    r.worst_max_error, r.rmse, 100.0 * r.off2, 100.0 * r.off8, r.growth, r.unresolved);
      s += line;
    }
  }
  return s;
}

void write_text(const fs::path& path, const std::string& text) {
  try {
    write_file_atomically(path.string(), text.data(), text.size());
  } catch (const std::exception& e) {
    throw CliError(kExitIo, e.what());
  }
}

}  // namespace

int run(const StudyCommand& c) {
  std::error_code ec;
  const fs::path dir(c.out_dir);
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw CliError(kExitIo, "cannot write " + c.out_dir + ": it is a file, not a folder");
  for (double g : c.budgets)
    if (g > 0.0 && c.build.tries > 1)
      throw CliError(kExitUsage,
                     "--budgets " + budget_label(g) +
                         " needs --tries 1: a split budget builds one way (see lucent study --help)");
  const std::string reference =
      c.reference_samples > 1 ? "raycast:" + std::to_string(c.reference_samples) : "raycast";

  // Every scene is loaded before anything is measured, so a bad one stops the study at once.
  LoadOptions load = c.load;
  load.mirrors = false;
  std::vector<Scene> scenes;
  for (const std::string& input : c.scenes) scenes.push_back(load_input_scene(input, load));

  std::vector<std::string> bsp_methods;
  for (const std::string& m : c.methods)
    if (method_needs_bsp(m) && std::find(bsp_methods.begin(), bsp_methods.end(), m) == bsp_methods.end())
      bsp_methods.push_back(m);

  Renderer renderer;
  std::vector<StudyRow> rows;
  std::vector<SceneFacts> facts;
  for (std::size_t si = 0; si < scenes.size(); ++si) {
    const Scene& scene = scenes[si];
    SceneFacts f;
    f.label = scene_label(c.scenes[si]);
    const BspModel original = flat_model(scene);
    f.translucent = original.translucent_triangles;
    f.opaque = original.opaque_triangles();
    RenderSettings settings = c.settings;
    set_object_settings(scene, settings);
    std::vector<Camera> cameras = scene.cameras;
    f.scene_cameras = int(cameras.size());
    for (const Camera& cam : orbit_cameras(scene.bounds(), c.orbit)) cameras.push_back(cam);
    f.orbit_cameras = c.orbit;
    facts.push_back(f);
    if (cameras.empty())
      throw CliError(kExitUsage, f.label + " has no cameras and --orbit is 0: nothing to measure");

    std::vector<Budgeted> bsps;
    if (!bsp_methods.empty())
      for (double g : c.budgets) {
        std::fprintf(stderr, "study: scene %zu/%zu %s building the BSP, budget %s\n", si + 1, scenes.size(),
                     f.label.c_str(), budget_label(g).c_str());
        BuildOptions options = c.build;
        options.exact_vertices = false;
        options.max_growth = g;
        BuildResult built = build_bsp(scene, options);
        bsps.push_back({g, budget_label(g), std::move(built.model), built.stats});
      }

    for (std::size_t ci = 0; ci < cameras.size(); ++ci) {
      const Camera& camera = cameras[ci];
      const std::string camera_name = camera.name.empty() ? "camera" + std::to_string(ci) : camera.name;
      const auto progress = [&](const std::string& what) {
        std::fprintf(stderr, "study: scene %zu/%zu %s camera %zu/%zu %s\n", si + 1, scenes.size(),
                     f.label.c_str(), ci + 1, cameras.size(), what.c_str());
      };
      progress("reference " + reference);
      const Image ref =
          render_method(renderer, reference, original, nullptr, camera, settings, c.max_layers).image;
      for (const std::string& method : c.methods) {
        const bool bsp_based = method_needs_bsp(method);
        const std::size_t variants = bsp_based ? bsps.size() : 1;
        for (std::size_t v = 0; v < variants; ++v) {
          const Budgeted* bsp = bsp_based ? &bsps[v] : nullptr;
          progress("method " + method + (bsp ? " budget " + bsp->label : ""));
          const MethodResult r = measure_method(renderer, method, original, bsp ? &bsp->model : nullptr,
                                                camera, settings, c.max_layers, true, c.runs);
          const CompareRow cmp = compare_row(method, r, ref);
          StudyRow row;
          row.scene = f.label;
          row.camera = camera_name;
          std::tie(row.method, row.parameter) = split_method(method);
          row.order_ms = cmp.order_ms;
          row.draw_ms = cmp.draw_ms;
          row.passes = cmp.passes;
          row.fragments = cmp.fragments > 0 ? cmp.fragments : cmp.triangles;
          row.gpu_bytes = model_gpu_bytes(bsp ? bsp->model : original) + r.stats.gpu_bytes;
          row.metrics = cmp.metrics;
          if (bsp) {
            row.parameter = bsp->label;
            row.precompute_s = bsp->stats.seconds;
            row.growth = bsp->stats.growth();
            row.unresolved_triangles = bsp->stats.unresolved_triangles;
          }
          rows.push_back(row);
        }
      }
    }
  }

  std::string csv = std::string(kCsvHeader) + "\n";
  for (const StudyRow& r : rows) csv += csv_row(r);
  const std::vector<Summary> per_scene = summarize(rows, true);
  const std::vector<Summary> overall = summarize(rows, false);

  fs::create_directories(dir, ec);
  if (ec) throw CliError(kExitIo, "cannot create folder " + c.out_dir + ": " + ec.message());
  write_text(dir / "study.csv", csv);
  write_text(dir / "study.md", study_md(c, reference, facts, per_scene));
  write_text(dir / "pareto.csv", pareto_csv(overall));
  write_text(dir / "budget.csv", budget_csv(per_scene, bsp_methods));

  std::printf("scenes: %zu, rows: %zu, reference: %s, size: %dx%d\n", scenes.size(), rows.size(),
              reference.c_str(), c.settings.width, c.settings.height);
  for (const char* name : {"study.csv", "study.md", "pareto.csv", "budget.csv"})
    std::printf("output: %s\n", (dir / name).string().c_str());
  return kExitOk;
}

}  // namespace lucent::cli
