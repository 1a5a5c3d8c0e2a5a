// Method dispatch and the comparison harness: render each method, measure it against the reference,
// write the pictures, metrics.json and the table.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "lucent/atomic_file.hpp"
#include "lucent/render.hpp"

namespace lucent {

namespace {

// K of "<prefix>K", or 0 when `method` is not of that form, -1 when K is not a whole number.
int whole_parameter(const std::string& method, const std::string& prefix) {
  if (method.compare(0, prefix.size(), prefix) != 0) return 0;
  const std::string k = method.substr(prefix.size());
  if (k.empty() || k.size() > 6 || k.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stoi(k);
}

int peel_front_layers(const std::string& method) {
  return whole_parameter(method, "peel-front:");
}

// N of "raycast" (1) or "raycast:N"; 0 for other methods, -1 for a bad N.
int raycast_samples(const std::string& method) {
  if (method == "raycast") return 1;
  const int n = whole_parameter(method, "raycast:");
  return n > 16 ? -1 : n;
}

// K of "abuffer:K" (a positive number), 0 for "abuffer" (sized from the scene), -1 for other methods.
double abuffer_layers(const std::string& method) {
  if (method == "abuffer") return 0.0;
  const std::string prefix = "abuffer:";
  if (method.compare(0, prefix.size(), prefix) != 0) return -1.0;
  const std::string k = method.substr(prefix.size());
  if (k.empty() || k.size() > 8 || k.find_first_not_of("0123456789.") != std::string::npos) return -1.0;
  const double v = std::strtod(k.c_str(), nullptr);
  return v > 0.0 && v <= 4096.0 ? v : -1.0;
}

bool is_order_method(const std::string& m) {
  return m == "bsp" || m == "unsorted" || m == "object" || m == "triangle";
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(c));
      out += buf;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

}  // namespace

void check_method_name(const std::string& method) {
  if (is_order_method(method) || method == "peel" || peel_front_layers(method) >= 1 ||
      method == "peel-dual" || method == "wboit" || abuffer_layers(method) >= 0.0 ||
      raycast_samples(method) >= 1)
    return;
  throw std::invalid_argument("unknown method '" + method +
                              "' (expected bsp, unsorted, object, triangle, peel, peel-front:K with K >= 1, "
                              "peel-dual, abuffer, abuffer:K with K > 0, wboit, raycast or raycast:N with N "
                              "in 1..16)");
}

std::vector<std::string> method_names() {
  return {"bsp",       "unsorted", "object",    "triangle", "peel",    "peel-front:4",
          "peel-dual", "abuffer",  "abuffer:4", "wboit",    "raycast", "raycast:4"};
}

bool method_needs_bsp(const std::string& method) {
  return method == "bsp";
}

MethodResult render_method(Renderer& renderer, const std::string& method, const BspModel& original,
                           const BspModel* bsp, const Camera& camera, const RenderSettings& settings,
                           int max_layers) {
  check_method_name(method);
  if (!settings.mirrors.empty() && !is_order_method(method) && raycast_samples(method) < 1)
    throw std::invalid_argument("method " + method +
                                " does not draw mirrors (bsp, unsorted, object, triangle and raycast do; "
                                "--no-mirrors leaves them out)");
  MethodResult out;
  if (is_order_method(method)) {
    const OrderMethod order_method = parse_order_method(method);
    const BspModel* model = &original;
    if (order_method == OrderMethod::Bsp) {
      if (!bsp) throw std::invalid_argument("method bsp needs the BSP model");
      model = bsp;
    }
    std::vector<uint32_t> order;
    order.reserve(model->translucent_triangles);
    const View view = view_of(camera);
    const auto start = std::chrono::steady_clock::now();
    back_to_front_triangles(*model, view, order_method, order);
    // Each mirror's reflection is drawn with the order for the eye reflected through its plane.
    std::vector<std::vector<uint32_t>> mirror_orders(settings.mirrors.size());
    for (std::size_t i = 0; i < settings.mirrors.size(); ++i)
      back_to_front_triangles(*model, view_of(mirrored_camera(camera, settings.mirrors[i])), order_method,
                              mirror_orders[i]);
    out.order_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    RenderResult r = settings.mirrors.empty()
                         ? renderer.draw_sorted(*model, camera, order, settings)
                         : renderer.draw_sorted_mirrored(*model, camera, order, mirror_orders, settings);
    out.image = std::move(r.image);
    out.stats = r.stats;
  } else {
    RenderResult r;
    if (method == "peel")
      r = renderer.peel_back_to_front(original, camera, settings, max_layers);
    else if (method == "peel-dual")
      r = renderer.peel_dual(original, camera, settings, max_layers);
    else if (method == "wboit")
      r = renderer.weighted_blended(original, camera, settings);
    else if (abuffer_layers(method) >= 0.0)
      r = renderer.abuffer(original, camera, settings, abuffer_layers(method));
    else if (raycast_samples(method) >= 1)
      r = ray_cast(original, camera, settings, raycast_samples(method));
    else
      r = renderer.peel_front_to_back(original, camera, settings, peel_front_layers(method));
    out.image = std::move(r.image);
    out.stats = r.stats;
  }
  return out;
}

BudgetStats budget_stats(const BspModel& model) {
  BudgetStats out;
  for (const BspNode& n : model.nodes)
    if (n.unresolved) {
      ++out.unresolved_nodes;
      out.unresolved_triangles += n.triangle_count;
    }
  if (model.info.input_triangles > 0)
    out.growth = double(model.translucent_triangles) / double(model.info.input_triangles);
  return out;
}

MethodResult measure_method(Renderer& renderer, const std::string& method, const BspModel& original,
                            const BspModel* bsp, const Camera& camera, const RenderSettings& settings,
                            int max_layers, bool warm_up, int runs) {
  if (warm_up) render_method(renderer, method, original, bsp, camera, settings, max_layers);
  MethodResult r;
  for (int run = 0; run < std::max(1, runs); ++run) {
    MethodResult again = render_method(renderer, method, original, bsp, camera, settings, max_layers);
    if (run > 0) {
      again.order_ms = std::min(again.order_ms, r.order_ms);
      again.stats.draw_ms = std::min(again.stats.draw_ms, r.stats.draw_ms);
    }
    r = std::move(again);
  }
  return r;
}

CompareRow compare_row(const std::string& name, const MethodResult& r, const Image& reference) {
  CompareRow row;
  row.name = name;
  row.order_ms = r.order_ms;
  row.draw_ms = r.stats.draw_ms;
  row.passes = r.stats.passes;
  row.triangles = r.stats.triangles;
  row.fragments = r.stats.fragments;
  row.overflow = r.stats.overflow;
  row.metrics = compare_images(r.image, reference);
  return row;
}

std::vector<CompareRow> compare_methods(const BspModel& original, const BspModel& bsp,
                                        const CompareOptions& options) {
  check_method_name(options.reference);
  std::vector<std::string> names{options.reference};
  for (const std::string& m : options.methods) {
    check_method_name(m);
    bool seen = false;
    for (const std::string& n : names) seen = seen || n == m;
    if (!seen) names.push_back(m);
  }

  Renderer renderer;
  std::vector<CompareRow> rows;
  std::vector<Image> images, diffs;
  for (const std::string& name : names) {
    MethodResult r = measure_method(renderer, name, original, &bsp, options.camera, options.settings,
                                    options.max_layers, options.warm_up, options.timed_runs);
    rows.push_back(compare_row(name, r, images.empty() ? r.image : images.front()));
    images.push_back(std::move(r.image));
    if (method_needs_bsp(name)) {
      const BudgetStats budget = budget_stats(bsp);
      rows.back().unresolved_nodes = budget.unresolved_nodes;
      rows.back().unresolved_triangles = budget.unresolved_triangles;
      rows.back().growth = budget.growth;
    }
  }

  if (!options.out_dir.empty()) {
    std::filesystem::create_directories(options.out_dir);
    const std::filesystem::path dir(options.out_dir);
    std::vector<std::string> labels;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      diffs.push_back(diff_heat_map(images[i], images.front()));
      write_png((dir / (rows[i].name + ".png")).string(), images[i]);
      write_png((dir / ("diff-" + rows[i].name + ".png")).string(), diffs.back());
      labels.push_back(rows[i].name);
    }
    for (std::size_t i = 0; i < rows.size(); ++i) labels.push_back("diff " + rows[i].name);
    std::vector<Image> all = images;
    all.insert(all.end(), diffs.begin(), diffs.end());
    write_png((dir / "sheet.png").string(), contact_sheet(all, labels, int(rows.size())));
    const std::string json = compare_json(rows, options);
    write_file_atomically((dir / "metrics.json").string(), json.data(), json.size());
  }
  return rows;
}

std::string compare_json(const std::vector<CompareRow>& rows, const CompareOptions& options) {
  std::string s = "{\"reference\": " + json_string(options.reference) + ", \"size\": [" +
                  std::to_string(options.settings.width) + ", " + std::to_string(options.settings.height) +
                  "], \"methods\": [";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const CompareRow& r = rows[i];
    s += i ? ",\n  " : "\n  ";
    s += "{\"name\": " + json_string(r.name) + ", \"order_ms\": " + json_number(r.order_ms) +
         ", \"draw_ms\": " + json_number(r.draw_ms) + ", \"passes\": " + std::to_string(r.passes) +
         ", \"triangles\": " + std::to_string(r.triangles) +
         ", \"max_abs\": " + std::to_string(r.metrics.max_abs) +
         ", \"rmse\": " + json_number(r.metrics.rmse) + ", \"psnr\": " + json_number(r.metrics.psnr) +
         ", \"frac_gt1\": " + json_number(r.metrics.frac_gt1) +
         ", \"frac_gt2\": " + json_number(r.metrics.frac_gt2) +
         ", \"frac_gt8\": " + json_number(r.metrics.frac_gt8);
    if (abuffer_layers(r.name) >= 0.0)
      s +=
          ", \"fragments\": " + std::to_string(r.fragments) + ", \"overflow\": " + std::to_string(r.overflow);
    if (r.unresolved_nodes > 0)
      s += ", \"growth\": " + json_number(r.growth) +
           ", \"unresolved_nodes\": " + std::to_string(r.unresolved_nodes) +
           ", \"unresolved_triangles\": " + std::to_string(r.unresolved_triangles);
    s += "}";
  }
  s += "\n]}\n";
  return s;
}

std::string format_compare_table(const std::vector<CompareRow>& rows) {
  std::string s;
  char line[256];
  std::snprintf(line, sizeof line, "%-16s %10s %10s %7s %11s %8s %9s %9s\n", "method", "order ms", "draw ms",
                "passes", "triangles", "max err", "RMSE", ">2 px %");
  s += line;
  for (const CompareRow& r : rows) {
    std::snprintf(line, sizeof line, "%-16s %10.3f %10.3f %7d %11zu %8d %9.3f %9.3f\n", r.name.c_str(),
                  r.order_ms, r.draw_ms, r.passes, r.triangles, r.metrics.max_abs, r.metrics.rmse,
                  100.0 * r.metrics.frac_gt2);
    s += line;
  }
  return s;
}

}  // namespace lucent
