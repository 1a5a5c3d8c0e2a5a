// order_bench.cpp — order emission at 10^5 and 10^6 fragments, against the two speeds that frame it:
//
//   <model>/bsp            BackToFrontOrder::indices(view, out): the prepared BSP walk (32-byte nodes
//                          in blocks of eight), writing into the caller's buffer: what an engine calls
//                          per frame
//   <model>/bsp-scalar,    the same with each variant of its first pass (the side tests) that this
//   <model>/bsp-avx2       processor runs; bsp uses the fastest
//   <model>/bsp-model      back_to_front_indices(model, view, OrderMethod::Bsp, out): the same order
//                          walked on the model's 120-byte BspNodes, for comparison
//   <model>/memcpy         a memcpy of as many bytes as the prepared walk reads and writes: its node
//                          array (read once) plus the index bytes written. What "memory speed" means
//   <model>/triangle-sort  back_to_front_indices(..., OrderMethod::Triangle, out): the per-frame
//                          std::sort of centroid depths (distance from the eye, in double) that
//                          `lucent order --method triangle` times, centroids taken from the vertices
//   <model>/engine-sort    the leanest per-frame std::sort an engine would write: centroids computed
//                          once at load (float), per frame a float squared distance per triangle, a
//                          std::sort of 8-byte (depth, id) keys, then the index buffer gathered
//
// All run in the same process on the same model and eye, and each reports per_fragment (CPU time per
// fragment) and bytes/s (of the prepared walk's traffic). After the run one line per model gives the
// ratios bsp/memcpy, triangle-sort/bsp and engine-sort/bsp (medians when --benchmark_repetitions is
// given); --summary-csv=FILE also writes them as CSV.
//
// Models: synthetic-N is a balanced BSP built directly (a k-d split per node, small triangles lying in
// each node's plane inside its cell, so the triangles never overlap and the tree is a valid order; exact
// plane points on every node, as the builder writes them), because the exact builder would take minutes
// at 10^6 for arbitrary scenes; shells-100k and shells-1M are the real builder's output on nested
// shells (closed, so not split: 98,000 and 1,032,192 fragments, each shell one long chain of nodes;
// built once, about 1 and 5 s, 0.8 GB at 10^6). synthetic-1k is for the CI smoke test.

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/runtime.hpp"
#include "order_kernels.hpp"  // runtime/internal: the first-pass variants

namespace {

struct OrderCase {
  lucent::BspModel model;
  lucent::View view;
  lucent::BackToFrontOrder order;                              // prepared once, as an engine would at load
  std::unique_ptr<lucent::BackToFrontOrder> order_noprefetch;  // without the output prefetch (on first use)
  std::size_t traffic_bytes = 0;  // nodes read + index bytes written by one traversal
};

// Balanced k-d BSP over the box [lo, hi]: this node's plane halves the box along `axis`, its triangles
// lie side by side in that plane around the box centre, and the remaining ones go half to each side.
// Every other node holds two triangles: about 0.8 nodes per fragment (the builder gives 0.7 on nested
// shells, whose quads are coplanar pairs), so the walk does no more node work than on real output.
// Preorder numbering, as the builder does, so that each node's triangle range is contiguous.
int32_t add_kd_nodes(lucent::BspModel& m, glm::dvec3 lo, glm::dvec3 hi, std::size_t count, int depth) {
  if (count == 0) return lucent::kNoChild;
  const int axis = depth % 3;
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  const double mid = 0.5 * (lo[axis] + hi[axis]);
  const int32_t index = int32_t(m.nodes.size());
  const uint32_t own = (index % 2 == 1 && count >= 2) ? 2 : 1;
  m.nodes.emplace_back();
  {
    lucent::BspNode& node = m.nodes.back();
    node.plane[axis] = 1.0;
    node.plane[3] = -mid;
    // p0 on the plane, then steps along u and v: (p1 - p0) x (p2 - p0) points along +axis.
    double* p = node.plane_points;
    for (int j = 0; j < 3; ++j) p[j] = p[3 + j] = p[6 + j] = j == axis ? mid : lo[j];
    p[3 + u] = hi[u];
    p[6 + v] = hi[v];
    node.first_triangle = m.translucent_triangles;
    node.triangle_count = own;
    m.translucent_triangles += own;
  }
  const double su = 0.15 * (hi[u] - lo[u]), sv = 0.3 * (hi[v] - lo[v]);
  for (uint32_t t = 0; t < own; ++t) {
    glm::dvec3 c = 0.5 * (lo + hi);
    c[u] += (t == 0 ? -1.2 : 1.2) * su;  // two disjoint triangles when own == 2
    const uint32_t base = uint32_t(m.vertex_count());
    for (int k = 0; k < 3; ++k) {
      glm::dvec3 p = c;
      p[u] += k == 1 ? su : -su;
      p[v] += k == 2 ? sv : -sv;
      for (int j = 0; j < 3; ++j) m.positions.push_back(float(p[j]));  // origin is 0
      m.indices.push_back(base + uint32_t(k));
    }
    m.triangle_object.push_back(0);
    m.triangle_source.push_back(uint32_t(m.triangle_source.size()));
  }
  const std::size_t rest = count - own, front_count = rest / 2;
  glm::dvec3 front_lo = lo, back_hi = hi;
  front_lo[axis] = mid;
  back_hi[axis] = mid;
  const int32_t front = add_kd_nodes(m, front_lo, hi, front_count, depth + 1);
  const int32_t back = add_kd_nodes(m, lo, back_hi, rest - front_count, depth + 1);
  m.nodes[std::size_t(index)].front = front;
  m.nodes[std::size_t(index)].back = back;
  return index;
}

// Prepares the order as an engine would at load, and the memcpy size that matches its walk.
void prepare(OrderCase& c) {
  c.order = lucent::BackToFrontOrder(c.model);
  c.traffic_bytes = c.order.node_bytes() + c.order.triangle_count() * 3 * sizeof(uint32_t);
}

std::unique_ptr<OrderCase> synthetic(std::size_t fragments) {
  auto c = std::make_unique<OrderCase>();
  lucent::BspModel& m = c->model;
  m.positions.reserve(9 * fragments);
  m.indices.reserve(3 * fragments);
  m.nodes.reserve(fragments);
  m.root = add_kd_nodes(m, glm::dvec3(0.0), glm::dvec3(1.0), fragments, 0);
  for (int k = 0; k < 3; ++k) m.bounds_max[k] = 1.0;
  m.objects.emplace_back();
  m.objects.back().name = "synthetic";
  lucent::validate_lbsp_model(m, "synthetic-" + std::to_string(fragments));
  // Inside the box, off every splitting plane: the walk takes both orders at different nodes.
  c->view.eye[0] = 0.3712;
  c->view.eye[1] = 0.6183;
  c->view.eye[2] = 0.4521;
  prepare(*c);
  return c;
}

// Closed, disjoint shells, which the builder does not split: shells * segments * (segments - 2) fragments.
std::unique_ptr<OrderCase> built_shells(int shells, int segments) {
  auto c = std::make_unique<OrderCase>();
  lucent::Scene scene =
      lucent::generate_scene("nested-shells", "{\"shells\": " + std::to_string(shells) +
                                                  ", \"segments\": " + std::to_string(segments) + "}");
  lucent::BuildOptions options;
  options.exact_vertices = false;
  c->model = lucent::build_bsp(scene, options).model;
  // Off centre inside the innermost shell, like the generator's "inside" camera: every shell surrounds it.
  c->view.eye[0] = 0.021;
  c->view.eye[1] = -0.013;
  c->view.eye[2] = 0.017;
  prepare(*c);
  return c;
}

// Built on first use only, so a filtered run (the smoke test) never pays for the large ones.
OrderCase& get_case(const std::string& name) {
  static std::map<std::string, std::unique_ptr<OrderCase>> cache;
  std::unique_ptr<OrderCase>& slot = cache[name];
  if (!slot) {
    if (name == "shells-100k")
      slot = built_shells(10, 100);  // 98,000
    else if (name == "shells-1M")
      slot = built_shells(64, 128);  // 1,032,192
    else if (name == "synthetic-1k")
      slot = synthetic(1000);
    else if (name == "synthetic-100k")
      slot = synthetic(100000);
    else
      slot = synthetic(1000000);
  }
  return *slot;
}

void set_counters(benchmark::State& state, const OrderCase& c) {
  const double n = double(c.model.translucent_triangles);
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(c.traffic_bytes));
  // Inverted rate of n per iteration: seconds per fragment (shown as e.g. "1.2ns").
  state.counters["per_fragment"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["fragments"] = n;
  state.counters["nodes"] = double(c.model.nodes.size());
}

// The prepared walk with the given first-pass variant (bsp: the one a call picks; bsp-scalar,
// bsp-avx2: each one this processor runs, to compare them; bsp-noprefetch: without prefetching the
// output, see kPrefetchTriangles in traversal.cpp).
void prepared_order(benchmark::State& state, const std::string& name, lucent::detail::OrderKernel kernel,
                    bool prefetch) {
  OrderCase& c = get_case(name);
  if (!prefetch && !c.order_noprefetch) {
    lucent::detail::use_prefetch_limit(0);
    c.order_noprefetch = std::make_unique<lucent::BackToFrontOrder>(c.model);
    lucent::detail::use_prefetch_limit(lucent::detail::default_prefetch_limit());
  }
  const lucent::BackToFrontOrder& order = prefetch ? c.order : *c.order_noprefetch;
  const lucent::detail::OrderKernel chosen = lucent::detail::order_kernel();
  lucent::detail::use_order_kernel(kernel);
  std::vector<uint32_t> out(3 * order.triangle_count());
  order.indices(c.view, out.data());  // sizes the walk's scratch
  for (auto _ : state) {
    order.indices(c.view, out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  lucent::detail::use_order_kernel(chosen);
  set_counters(state, c);
}

void model_order(benchmark::State& state, const std::string& name, lucent::OrderMethod method) {
  const OrderCase& c = get_case(name);
  std::vector<uint32_t> out;
  lucent::back_to_front_indices(c.model, c.view, method, out);  // sizes `out` and the scratch buffers
  for (auto _ : state) {
    lucent::back_to_front_indices(c.model, c.view, method, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, c);
}

struct EngineKey {
  float depth;  // squared distance from the eye: larger is farther
  uint32_t id;
};

void engine_sort(benchmark::State& state, const std::string& name) {
  const OrderCase& c = get_case(name);
  const lucent::BspModel& m = c.model;
  const std::size_t n = m.translucent_triangles;
  // At load: centroids relative to the model origin, and the eye there once per frame.
  std::vector<float> centroids(3 * n);
  for (std::size_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) {
      float sum = 0;
      for (int i = 0; i < 3; ++i) sum += m.positions[3 * std::size_t(m.indices[3 * t + i]) + k];
      centroids[3 * t + k] = sum / 3.0f;
    }
  std::vector<EngineKey> keys(n);
  std::vector<uint32_t> out(3 * n);
  for (auto _ : state) {
    float eye[3];
    for (int k = 0; k < 3; ++k) eye[k] = float(c.view.eye[k] - m.origin[k]);
    for (std::size_t t = 0; t < n; ++t) {
      const float x = centroids[3 * t] - eye[0], y = centroids[3 * t + 1] - eye[1],
                  z = centroids[3 * t + 2] - eye[2];
      keys[t] = {x * x + y * y + z * z, uint32_t(t)};
    }
    std::sort(keys.begin(), keys.end(), [](const EngineKey& a, const EngineKey& b) {
      return a.depth > b.depth || (a.depth == b.depth && a.id < b.id);
    });
    uint32_t* w = out.data();
    for (const EngineKey& k : keys) {
      std::memcpy(w, &m.indices[3 * std::size_t(k.id)], 3 * sizeof(uint32_t));
      w += 3;
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, c);
}

void copy(benchmark::State& state, const std::string& name) {
  const OrderCase& c = get_case(name);
  std::vector<unsigned char> from(c.traffic_bytes, 1), to(c.traffic_bytes, 0);  // touched: no page faults
  for (auto _ : state) {
    std::memcpy(to.data(), from.data(), from.size());
    benchmark::DoNotOptimize(to.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, c);
}

// Console output as usual, and the seconds per iteration of each run kept for the summary lines.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  // Colour only on a terminal, so that logs and CTest output stay plain text.
  SummaryReporter() : ConsoleReporter(isatty(fileno(stdout)) ? OO_ColorTabular : OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      const std::string name = run.run_name.str();
      // CPU time, like the counters: the machine is shared, and a descheduled thread is not slower code.
      const double seconds = run.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
      if (run.run_type == Run::RT_Aggregate) {
        if (run.aggregate_name == "median") median_[name] = seconds;
      } else {
        auto& [sum, count] = iterations_[name];
        sum += seconds;
        count += 1;
      }
      // Aggregates such as stddev report 0 here: keep the largest.
      if (auto f = run.counters.find("fragments"); f != run.counters.end())
        fragments_[name] = std::max(fragments_[name], f->second.value);
    }
    ConsoleReporter::ReportRuns(runs);
  }

  // Median over repetitions if there were any, else the mean of the runs; negative when not run.
  double seconds(const std::string& name) const {
    if (auto m = median_.find(name); m != median_.end()) return m->second;
    if (auto it = iterations_.find(name); it != iterations_.end())
      return it->second.first / it->second.second;
    return -1.0;
  }
  double fragments(const std::string& name) const {
    auto f = fragments_.find(name);
    return f == fragments_.end() ? 0.0 : f->second;
  }

 private:
  std::map<std::string, double> median_;
  std::map<std::string, std::pair<double, int>> iterations_;
  std::map<std::string, double> fragments_;
};

}  // namespace

int main(int argc, char** argv) {
  // Our one flag, taken out before Google Benchmark sees the arguments.
  std::string summary_csv;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--summary-csv=", 0) == 0)
      summary_csv = a.substr(14);
    else
      args.push_back(argv[i]);
  }
  int count = int(args.size());
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;

  const std::vector<std::string> models = {"synthetic-1k", "synthetic-100k", "shells-100k", "synthetic-1M",
                                           "shells-1M"};
  for (const std::string& model : models) {
    benchmark::RegisterBenchmark((model + "/bsp").c_str(), prepared_order, model,
                                 lucent::detail::order_kernel(), true)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark((model + "/bsp-noprefetch").c_str(), prepared_order, model,
                                 lucent::detail::order_kernel(), false)
        ->Unit(benchmark::kMicrosecond);
    for (lucent::detail::OrderKernel k :
         {lucent::detail::OrderKernel::Scalar, lucent::detail::OrderKernel::Avx2})
      if (lucent::detail::order_kernel_supported(k))
        benchmark::RegisterBenchmark((model + "/bsp-" + lucent::detail::order_kernel_name(k)).c_str(),
                                     prepared_order, model, k, true)
            ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark((model + "/bsp-model").c_str(), model_order, model, lucent::OrderMethod::Bsp)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark((model + "/memcpy").c_str(), copy, model)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark((model + "/triangle-sort").c_str(), model_order, model,
                                 lucent::OrderMethod::Triangle)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark((model + "/engine-sort").c_str(), engine_sort, model)
        ->Unit(benchmark::kMicrosecond);
  }
  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::fflush(stderr);

  std::FILE* csv = nullptr;
  if (!summary_csv.empty()) {
    csv = std::fopen(summary_csv.c_str(), "w");
    if (!csv) {
      std::fprintf(stderr, "lucent_order_bench: %s: cannot open for writing\n", summary_csv.c_str());
      return 4;
    }
    std::fprintf(
        csv,
        "model,fragments,bsp_ms,bsp_noprefetch_ms,bsp_model_ms,memcpy_ms,triangle_sort_ms,engine_sort_ms,"
        "bsp_ns_per_fragment,bsp_over_memcpy,triangle_sort_over_bsp,engine_sort_over_bsp\n");
  }
  // Optional rows (filtered out): "not run" on the console, an empty CSV field.
  const auto console_ms = [](double seconds) {
    char text[32];
    if (seconds > 0)
      std::snprintf(text, sizeof text, "%.3f ms", 1e3 * seconds);
    else
      std::snprintf(text, sizeof text, "not run");
    return std::string(text);
  };
  const auto csv_ms = [](double seconds) {
    char text[32] = "";
    if (seconds > 0) std::snprintf(text, sizeof text, "%.6g", 1e3 * seconds);
    return std::string(text);
  };
  for (const std::string& model : models) {
    const double bsp = reporter.seconds(model + "/bsp"), plain = reporter.seconds(model + "/bsp-noprefetch"),
                 walk = reporter.seconds(model + "/bsp-model"), mem = reporter.seconds(model + "/memcpy"),
                 sort = reporter.seconds(model + "/triangle-sort"),
                 engine = reporter.seconds(model + "/engine-sort");
    if (bsp <= 0 || mem <= 0 || sort <= 0 || engine <= 0) continue;  // filtered out
    const double n = reporter.fragments(model + "/bsp");
    std::printf(
        "%s: %.0f fragments -> bsp order %.3f ms (%.2f ns/fragment; without the prefetch %s, on the model's "
        "nodes %s), memcpy %.3f ms, triangle sort %.3f ms, engine sort %.3f ms: bsp/memcpy %.2f, "
        "triangle-sort/bsp %.1f, engine-sort/bsp %.1f\n",
        model.c_str(), n, 1e3 * bsp, 1e9 * bsp / n, console_ms(plain).c_str(), console_ms(walk).c_str(),
        1e3 * mem, 1e3 * sort, 1e3 * engine, bsp / mem, sort / bsp, engine / bsp);
    if (csv)
      std::fprintf(csv, "%s,%.0f,%.6g,%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", model.c_str(), n,
                   1e3 * bsp, csv_ms(plain).c_str(), csv_ms(walk).c_str(), 1e3 * mem, 1e3 * sort,
                   1e3 * engine, 1e9 * bsp / n, bsp / mem, sort / bsp, engine / bsp);
  }
  if (csv) std::fclose(csv);
  return 0;
}
