// cli/commands.cpp — `lucent build`, `info`, `order`, `check` and `export`.
//
// Each command loads its input, calls the library, prints plain `key: value` lines (or one JSON object
// with --json) on stdout, and writes its output file atomically. Errors are thrown and mapped to an exit
// code by main.cpp.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "gltf_writer.hpp"
#include "input.hpp"
#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/render.hpp"
#include "lucent/runtime.hpp"
#include "mesh_writer.hpp"
#include "output_file.hpp"

namespace lucent::cli {

using nlohmann::json;

namespace {

std::string format_vec3(const double* v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g", v[0], v[1], v[2]);
  return buf;
}
std::string format_vec3(const glm::dvec3& v) {
  const double a[3] = {v.x, v.y, v.z};
  return format_vec3(a);
}

double median_ms(std::vector<double> samples) {
  if (samples.empty()) return 0.0;
  std::sort(samples.begin(), samples.end());
  std::size_t n = samples.size();
  return n % 2 ? samples[n / 2] : 0.5 * (samples[n / 2 - 1] + samples[n / 2]);
}

const char* kernel_name(uint32_t kernel) {
  return kernel <= 2 ? lucent::kernel_name(static_cast<ArithmeticKernel>(kernel)) : "unknown";
}

const char* blend_name(uint8_t blend) {
  switch (blend) {
    case 0:
      return "over";
    case 1:
      return "premultiplied";
    case 2:
      return "transmit";
    case 3:
      return "additive";
    default:
      return "unknown";
  }
}

// The world-space mesh of triangles `ids` of `model` (in that order), with only the vertices they use,
// numbered in the model's vertex order so that two views give the same vertex list. Colours are what
// flat shading draws: vertex colour times the object's base RGBA (a vertex takes the object of the
// first triangle that uses it; the builder never shares a vertex between objects).
OutputMesh model_triangles(const BspModel& model, const std::vector<uint32_t>& ids) {
  const std::size_t nv = model.vertex_count();
  const bool objects = model.triangle_object.size() == model.triangle_count();
  const bool sources = model.triangle_source.size() == model.triangle_count();
  std::vector<uint32_t> remap(nv, UINT32_MAX);
  std::vector<uint32_t> vertex_object(nv, UINT32_MAX);
  for (uint32_t t : ids) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = model.indices[3 * std::size_t(t) + k];
      remap[v] = 0;
      if (objects && vertex_object[v] == UINT32_MAX) vertex_object[v] = model.triangle_object[t];
    }
  }
  OutputMesh out;
  const bool colors = model.colors.size() == 4 * nv;
  for (std::size_t v = 0; v < nv; ++v) {
    if (remap[v] == UINT32_MAX) continue;
    remap[v] = uint32_t(out.positions.size());
    double p[3];
    world_position(model, v, p);
    out.positions.emplace_back(p[0], p[1], p[2]);
    const float* base =
        vertex_object[v] < model.objects.size() ? model.objects[vertex_object[v]].base_rgba : nullptr;
    if (!colors && !base) continue;
    std::array<uint8_t, 4> rgba{};
    for (int k = 0; k < 4; ++k) {
      double c = colors ? model.colors[4 * v + k] / 255.0 : 1.0;
      if (base) c *= double(base[k]);
      rgba[k] = uint8_t(std::lround(std::clamp(c, 0.0, 1.0) * 255.0));
    }
    out.colors.push_back(rgba);
  }
  if (out.colors.size() != out.positions.size()) out.colors.clear();
  out.triangles.reserve(ids.size());
  for (uint32_t t : ids) {
    const uint32_t* i = &model.indices[3 * std::size_t(t)];
    out.triangles.push_back({remap[i[0]], remap[i[1]], remap[i[2]]});
    if (objects) out.face_object.push_back(model.triangle_object[t]);
    if (sources) out.face_source.push_back(model.triangle_source[t]);
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------- build

int run(const BuildCommand& c) {
  check_output_path(c.output);
  Scene scene = load_input_scene(c.input.path, c.input.load);

  BuildOptions options = c.options;
  options.exact_vertices = false;  // only the order checker needs them
  // A status line on a terminal only, so that scripts see nothing on stderr but errors.
  const bool status = isatty(STDERR_FILENO) != 0;
  if (status) {
    std::fprintf(stderr, "lucent: building the BSP of %zu translucent triangles",
                 scene.translucent_triangle_count());
    std::fflush(stderr);
    options.progress = [](const char* phase, double fraction) {
      std::fprintf(stderr, "\r\033[Klucent: %s %3.0f%%", phase, 100.0 * fraction);
      std::fflush(stderr);
    };
  }
  BuildResult result = build_bsp(scene, options);
  if (status) std::fprintf(stderr, "\r\033[K");

  std::vector<uint8_t> bytes = encode_lbsp(result.model);
  write_file_atomically(c.output, bytes.data(), bytes.size());

  const BuildStats& s = result.stats;
  // The input's topology, summed over its objects (validate_scene records it; nothing is refused).
  std::size_t boundary_edges = 0, non_manifold_edges = 0;
  for (const MeshTopology& t : scene.stats.topology) {
    boundary_edges += t.boundary_edges;
    non_manifold_edges += t.non_manifold_edges;
  }
  json j = {{"input", c.input.path},
            {"output", c.output},
            {"bytes", bytes.size()},
            {"kernel", kernel_name(options.kernel)},
            {"input_triangles", s.input_triangles},
            {"dropped_degenerate", s.dropped_degenerate},
            {"opaque_triangles", s.opaque_triangles},
            {"objects", scene.objects.size()},
            {"closed_objects", scene.stats.closed_objects()},
            {"boundary_edges", boundary_edges},
            {"non_manifold_edges", non_manifold_edges},
            {"polygons", s.polygons},
            {"fragments", s.fragments},
            {"splits", s.splits},
            {"tjunction_vertices", s.tjunction_vertices},
            {"splits_by_node_size", s.splits_by_node_size},
            {"point_planes", s.point_planes},
            {"inherited_free_cuts", s.inherited_free_cuts},
            {"inherited_free_cuts_tried", s.inherited_free_cuts_tried},
            {"free_search_tests", s.free_search_tests},
            {"searched_free_cuts", s.searched_free_cuts},
            {"tries", s.tries},
            {"tried_subtrees", s.tried_subtrees},
            {"tried_vertices_saved", s.tried_vertices_saved},
            {"scoring_checked", s.scoring_checked},
            {"scoring_mismatches", s.scoring_mismatches},
            {"side_tests", s.side_tests},
            {"scoring_side_tests", s.scoring_side_tests},
            {"growth", s.growth()},
            {"max_growth", options.max_growth},
            {"unresolved_nodes", s.unresolved_nodes},
            {"unresolved_triangles", s.unresolved_triangles},
            {"depth", s.depth},
            {"nodes", s.nodes},
            {"build_seconds", s.seconds},
            {"phase_seconds",
             {{"input", s.input_seconds},
              {"planes", s.planes_seconds},
              {"tree", s.tree_seconds},
              {"tree_scoring", s.scoring_seconds},
              {"tjunctions", s.tjunction_seconds},
              {"output", s.output_seconds},
              {"tries", s.tries_seconds}}}};
  if (c.json) {
    std::printf("%s\n", j.dump().c_str());
    return kExitOk;
  }
  std::printf("input: %s\n", c.input.path.c_str());
  std::printf("kernel: %s\n", kernel_name(options.kernel));
  std::printf("input_triangles: %zu\n", s.input_triangles);
  std::printf("dropped_degenerate: %zu\n", s.dropped_degenerate);
  std::printf("opaque_triangles: %zu\n", s.opaque_triangles);
  std::printf("objects: %zu (%zu closed)\n", scene.objects.size(), scene.stats.closed_objects());
  std::printf("boundary_edges: %zu\n", boundary_edges);
  std::printf("non_manifold_edges: %zu\n", non_manifold_edges);
  std::printf("polygons: %zu\n", s.polygons);
  std::printf("fragments: %zu\n", s.fragments);
  std::printf("splits: %zu\n", s.splits);
  std::printf("tjunction_vertices: %zu\n", s.tjunction_vertices);
  std::printf("splits_by_node_size:");  // [b]: at nodes of 2^b to 2^(b+1) - 1 fragments
  for (std::size_t n : s.splits_by_node_size) std::printf(" %zu", n);
  std::printf("\n");
  std::printf("point_planes: %zu\n", s.point_planes);
  std::printf("inherited_free_cuts: %zu (of %zu tried)\n", s.inherited_free_cuts,
              s.inherited_free_cuts_tried);
  std::printf("searched_free_cuts: %zu (free-search tests: %zu)\n", s.searched_free_cuts,
              s.free_search_tests);
  if (s.tries > 1)
    std::printf("tries: %zu (%zu subtrees, %zu vertices saved)\n", s.tries, s.tried_subtrees,
                s.tried_vertices_saved);
  std::printf("scoring_checked: %zu (mismatches: %zu)\n", s.scoring_checked, s.scoring_mismatches);
  std::printf("side_tests: %zu exact (scoring: %zu floating-point vertex tests)\n", s.side_tests,
              s.scoring_side_tests);
  std::printf("growth: %.4f\n", s.growth());
  if (options.max_growth > 0)
    std::printf("unresolved: %zu nodes, %zu triangles (--max-growth %g)\n", s.unresolved_nodes,
                s.unresolved_triangles, options.max_growth);
  std::printf("depth: %zu\n", s.depth);
  std::printf("nodes: %zu\n", s.nodes);
  std::printf("build_seconds: %.4f\n", s.seconds);
  std::printf(
      "phase_seconds: input %.4f, planes %.4f, tree %.4f (scoring %.4f), tjunctions %.4f, output %.4f",
      s.input_seconds, s.planes_seconds, s.tree_seconds, s.scoring_seconds, s.tjunction_seconds,
      s.output_seconds);
  if (s.tries > 1) std::printf(", tries %.4f", s.tries_seconds);
  std::printf("\n");
  std::printf("output: %s (%zu bytes)\n", c.output.c_str(), bytes.size());
  return kExitOk;
}

// ----------------------------------------------------------------------------------------------- info

int run(const InfoCommand& c) {
  BspModel model = read_model(c.input);
  const BuildInfo& b = model.info;

  std::vector<std::size_t> per_object(model.objects.size(), 0);
  if (model.triangle_object.size() == model.triangle_count())
    for (uint32_t o : model.triangle_object)
      if (o < per_object.size()) ++per_object[o];

  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(c.input, ec);
  const int version = lbsp_version(c.input);

  json objects = json::array();
  for (std::size_t i = 0; i < model.objects.size(); ++i) {
    const BspObject& o = model.objects[i];
    objects.push_back({{"name", o.name},
                       {"translucent", o.translucent},
                       {"base_rgba", {o.base_rgba[0], o.base_rgba[1], o.base_rgba[2], o.base_rgba[3]}},
                       {"blend", blend_name(o.blend)},
                       {"texture", o.texture},
                       {"triangles", per_object[i]}});
  }
  const BudgetStats budget = budget_stats(model);  // the split budget's (--max-growth)
  const std::size_t unresolved_nodes = budget.unresolved_nodes;
  const std::size_t unresolved_triangles = budget.unresolved_triangles;
  if (c.json) {
    json j = {{"file", c.input},
              {"bytes", ec ? 0 : file_bytes},
              {"version", version},
              {"vertices", model.vertex_count()},
              {"triangles", model.triangle_count()},
              {"fragments", model.translucent_triangles},
              {"opaque_triangles", model.opaque_triangles()},
              {"nodes", model.nodes.size()},
              {"root", model.root},
              {"bounds_min", {model.bounds_min[0], model.bounds_min[1], model.bounds_min[2]}},
              {"bounds_max", {model.bounds_max[0], model.bounds_max[1], model.bounds_max[2]}},
              {"origin", {model.origin[0], model.origin[1], model.origin[2]}},
              {"normals", !model.normals.empty()},
              {"colors", !model.colors.empty()},
              {"uvs", !model.uvs.empty()},
              {"build",
               {{"kernel", kernel_name(b.kernel)},
                {"candidates", b.candidates},
                {"seed", b.seed},
                {"epsilon", b.epsilon},
                {"input_triangles", b.input_triangles},
                {"dropped_degenerate", b.dropped_degenerate},
                {"depth", b.depth},
                {"build_seconds", b.build_seconds}}},
              {"objects", objects}};
    if (unresolved_nodes > 0) {
      j["unresolved_nodes"] = unresolved_nodes;
      j["unresolved_triangles"] = unresolved_triangles;
    }
    std::printf("%s\n", j.dump().c_str());
    return kExitOk;
  }
  std::printf("file: %s (%llu bytes)\n", c.input.c_str(), ec ? 0ull : (unsigned long long)file_bytes);
  if (version >= 0) std::printf("version: %d\n", version);
  std::printf("vertices: %zu\n", model.vertex_count());
  std::printf("triangles: %zu\n", model.triangle_count());
  std::printf("fragments: %u\n", model.translucent_triangles);
  std::printf("opaque_triangles: %zu\n", model.opaque_triangles());
  std::printf("nodes: %zu\n", model.nodes.size());
  std::printf("root: %d\n", model.root);
  std::printf("depth: %u\n", b.depth);
  if (unresolved_nodes > 0)
    std::printf("unresolved: %zu nodes, %zu triangles (ordered by centroid depth)\n", unresolved_nodes,
                unresolved_triangles);
  std::printf("bounds_min: %s\n", format_vec3(model.bounds_min).c_str());
  std::printf("bounds_max: %s\n", format_vec3(model.bounds_max).c_str());
  std::printf("origin: %s\n", format_vec3(model.origin).c_str());
  std::printf("attributes: normals %s, colors %s, uvs %s\n", model.normals.empty() ? "no" : "yes",
              model.colors.empty() ? "no" : "yes", model.uvs.empty() ? "no" : "yes");
  std::printf("build: kernel %s, candidates %u, seed %llu, epsilon %g\n", kernel_name(b.kernel), b.candidates,
              (unsigned long long)b.seed, b.epsilon);
  std::printf("build_input_triangles: %llu\n", (unsigned long long)b.input_triangles);
  std::printf("build_dropped_degenerate: %llu\n", (unsigned long long)b.dropped_degenerate);
  std::printf("build_seconds: %.4f\n", b.build_seconds);
  std::printf("objects: %zu\n", model.objects.size());
  for (std::size_t i = 0; i < model.objects.size(); ++i) {
    const BspObject& o = model.objects[i];
    std::printf("  %zu: %s  %s  rgba %.3g,%.3g,%.3g,%.3g  blend %s  triangles %zu%s%s\n", i,
                o.name.empty() ? "(unnamed)" : o.name.c_str(), o.translucent ? "translucent" : "opaque",
                o.base_rgba[0], o.base_rgba[1], o.base_rgba[2], o.base_rgba[3], blend_name(o.blend),
                per_object[i], o.texture.empty() ? "" : "  texture ", o.texture.c_str());
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------- order

int run(const OrderCommand& c) {
  const OrderMethod method = c.method;
  const View& view = c.view;
  if (!c.output.empty()) check_output_path(c.output);

  BspModel model = read_model(c.input);

  std::vector<uint32_t> order;
  back_to_front_triangles(model, view, method, order);

  std::printf("method: %s\n", order_method_name(method));
  std::printf("triangles: %zu\n", order.size());
  if (c.repeat > 0) {
    // Times the GL index buffer a renderer would upload; the buffer is reused, as in a frame loop.
    // The BSP order is prepared once, as a viewer does at load; the preparation is reported apart.
    std::vector<uint32_t> indices(3 * std::size_t(model.translucent_triangles));
    std::vector<double> ms;
    ms.reserve(c.repeat);
    BackToFrontOrder prepared;
    if (method == OrderMethod::Bsp) {
      auto t0 = std::chrono::steady_clock::now();
      prepared = BackToFrontOrder(model);
      auto t1 = std::chrono::steady_clock::now();
      std::printf("order_prepare_ms: %.4f\n", std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    for (uint32_t r = 0; r < c.repeat; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      if (method == OrderMethod::Bsp)
        prepared.indices(view, indices.data());
      else
        back_to_front_indices(model, view, method, indices);
      auto t1 = std::chrono::steady_clock::now();
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::printf("order_repeats: %u\n", c.repeat);
    std::printf("order_ms_median: %.4f\n", median_ms(ms));
  }
  if (!c.output.empty()) {
    OutputMesh mesh = model_triangles(model, order);
    write_mesh(mesh, c.output,
               {std::string("lucent order: method ") + order_method_name(method) + ", " + c.view_label,
                "faces in draw order: first face drawn first; world coordinates (origin + float offset)"});
    std::printf("output: %s (%zu faces)\n", c.output.c_str(), mesh.triangles.size());
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------- check

namespace {

// The translucent input triangles, exactly as loaded, numbered like flat_model()'s translucent
// triangles (submission order, object by object), so that a baseline order of flat_model() can be
// checked against the exact input instead of its float copy.
struct ExactInput {
  std::vector<glm::dvec3> positions;
  std::vector<Triangle> triangles;
};

ExactInput exact_input(const Scene& scene) {
  ExactInput in;
  for (const Object& o : scene.objects) {
    if (!o.translucent) continue;
    const uint32_t base = uint32_t(in.positions.size());
    in.positions.insert(in.positions.end(), o.mesh.positions.begin(), o.mesh.positions.end());
    for (const auto& t : o.mesh.triangles) in.triangles.push_back({base + t[0], base + t[1], base + t[2]});
  }
  return in;
}

std::vector<Triangle> as_triangles(const BspModel& model, const std::vector<uint32_t>& ids) {
  std::vector<Triangle> out;
  out.reserve(ids.size());
  for (uint32_t t : ids) {
    const uint32_t* i = &model.indices[3 * std::size_t(t)];
    out.push_back({i[0], i[1], i[2]});
  }
  return out;
}

}  // namespace

int run(const CheckCommand& c) {
  const std::vector<OrderMethod>& methods = c.methods;
  std::vector<glm::dvec3> eyes = c.eyes;
  Scene scene = load_input_scene(c.input.path, c.input.load);
  if (eyes.empty()) {
    std::vector<Camera> cameras = scene.cameras.empty() ? default_cameras(scene.bounds()) : scene.cameras;
    for (const Camera& cam : cameras) eyes.push_back(cam.eye);
  }

  const bool need_bsp = std::count(methods.begin(), methods.end(), OrderMethod::Bsp) > 0;
  const bool need_flat = methods.size() > std::size_t(need_bsp ? 1 : 0);
  BuildResult built;
  if (need_bsp) {
    BuildOptions options = c.options;
    options.exact_vertices = true;
    built = build_bsp(scene, options);
  }
  // Baselines sort the unsplit input (what an engine submits), checked on the exact input doubles.
  BspModel flat;
  ExactInput input;
  ExactPoints input_points;
  if (need_flat) {
    flat = flat_model(scene);
    input = exact_input(scene);
    if (input.triangles.size() != flat.translucent_triangles) {
      throw CliError(kExitBuild, "flat_model has " + std::to_string(flat.translucent_triangles) +
                                     " translucent triangles, the scene " +
                                     std::to_string(input.triangles.size()));
    }
    input_points = ExactPoints::from_doubles(input.positions);
  }

  std::size_t total = 0;
  std::vector<uint32_t> ids;
  std::vector<Triangle> draw;
  for (OrderMethod method : methods) {
    const bool bsp = method == OrderMethod::Bsp;
    std::size_t method_total = 0;
    for (const glm::dvec3& eye : eyes) {
      View view;
      for (int k = 0; k < 3; ++k) view.eye[k] = eye[k];
      OrderCheckStats s;
      if (bsp) {
        back_to_front_triangles(built.model, view, method, ids);
        s = count_order_violations(built.exact_vertices, as_triangles(built.model, ids), eye);
      } else {
        back_to_front_triangles(flat, view, method, ids);
        draw.clear();
        for (uint32_t t : ids) draw.push_back(input.triangles[t]);
        s = count_order_violations(input_points, draw, eye);
      }
      std::printf("%s eye %s: %zu violations in %zu triangles (%zu pairs tested)\n",
                  order_method_name(method), format_vec3(eye).c_str(), s.violations, ids.size(),
                  s.pairs_tested);
      std::fflush(stdout);
      method_total += s.violations;
    }
    if (methods.size() > 1) std::printf("%s violations: %zu\n", order_method_name(method), method_total);
    total += method_total;
  }
  std::printf("violations: %zu\n", total);
  std::fflush(stdout);
  if (c.expect_zero && total > 0) {
    throw CliError(kExitViolations, std::to_string(total) + " order violations (--expect-zero)");
  }
  return kExitOk;
}

// --------------------------------------------------------------------------------------------- export

int run(const ExportCommand& c) {
  check_output_path(c.output);
  BspModel model = read_model(c.input);
  if (is_gltf_path(c.output)) {
    write_gltf(model, c.output);
    std::printf(
        "output: %s (%zu objects, %u fragments, %zu opaque triangles; fragments in the .lbsp's node "
        "order)\n",
        c.output.c_str(), model.objects.size(), model.translucent_triangles, model.opaque_triangles());
    return kExitOk;
  }
  std::vector<uint32_t> all(model.triangle_count());
  for (std::size_t t = 0; t < all.size(); ++t) all[t] = uint32_t(t);
  OutputMesh mesh = model_triangles(model, all);
  write_mesh(mesh, c.output,
             {"lucent export of " + std::filesystem::path(c.input).filename().string(),
              "faces [0, " + std::to_string(model.translucent_triangles) + ")" +
                  " are the BSP fragments in node order, the rest opaque"});
  std::printf("output: %s (%zu vertices, %zu faces, %u fragments, %zu opaque)\n", c.output.c_str(),
              mesh.positions.size(), mesh.triangles.size(), model.translucent_triangles,
              model.opaque_triangles());
  return kExitOk;
}

}  // namespace lucent::cli
