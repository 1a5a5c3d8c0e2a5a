// lucent_frame_update_bench: the frame-to-frame index buffer (OrderUpdate) against a full order every
// frame (BackToFrontOrder::indices) and a full upload, on camera paths: an orbit at 1 degree per frame
// around each model, and a walk along the diagonal of the bounds, through the model; one model is also
// built with a split budget (unresolved leaves, re-sorted every frame). Every frame both
// buffers are compared (the bench stops with status 1 if they ever differ). One line per case, CSV.
//
//   lucent_frame_update_bench [--quick] [--filter TEXT] [--csv PATH] [--repeat N]
//
// Times are the best of N runs of the whole path (per frame: the mean over the path); bytes changed is
// what a caller would upload with glBufferSubData, against the full buffer a glBufferData re-upload
// sends; rewritten is the share of the triangles the update wrote anew (subtrees of crossed planes and
// unresolved leaves). Speed claims are ratios within one run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_args.hpp"
#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/runtime.hpp"
#include "support/data.hpp"
#include "support/view_paths.hpp"

namespace {

using namespace lucent;
using Clock = std::chrono::steady_clock;

void usage(int status) {
  std::fprintf(status ? stderr : stdout,
               "usage: lucent_frame_update_bench [--quick] [--filter TEXT] [--csv PATH] [--repeat N]\n");
  std::exit(status);
}

struct Case {
  std::string name;
  std::string scene;        // a path under the data folder
  double max_growth = 0.0;  // the split budget (BuildOptions::max_growth); 0: an exact build
};

struct Result {
  double full_seconds = 1e300, update_seconds = 1e300;
  std::size_t changed_bytes = 0, ranges = 0, rewritten = 0;
  bool same = true;
};

Result run_path(const BspModel& m, const std::vector<View>& views, int repeat) {
  const BackToFrontOrder full(m);
  OrderUpdate update(m);
  std::vector<uint32_t> a(update.index_count()), b(update.index_count());
  Result r;
  for (int rep = 0; rep < repeat; ++rep) {
    auto t0 = Clock::now();
    for (const View& v : views) full.indices(v, a.data());
    r.full_seconds = std::min(r.full_seconds, std::chrono::duration<double>(Clock::now() - t0).count());
    update.reset(views[0], b.data());
    std::size_t changed = 0, ranges = 0, rewritten = 0;
    t0 = Clock::now();
    for (std::size_t f = 1; f < views.size(); ++f) {
      ranges += update.update(views[f], b.data()).size();
      changed += update.last_changed_bytes();
      rewritten += update.last_rewritten_triangles();
    }
    r.update_seconds = std::min(r.update_seconds, std::chrono::duration<double>(Clock::now() - t0).count());
    r.changed_bytes = changed;
    r.ranges = ranges;
    r.rewritten = rewritten;
  }
  // Correctness, outside the timed loops: every frame the same buffer as the full order.
  update.reset(views[0], b.data());
  for (std::size_t f = 1; f < views.size() && r.same; ++f) {
    update.update(views[f], b.data());
    full.indices(views[f], a.data());
    r.same = a == b;
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  std::string filter, csv_path = "out/bench/frame_update.csv";
  int repeat = 3;
  lucent::bench::ArgReader args("lucent_frame_update_bench", argc, argv, usage);
  while (args.next()) {
    if (args.flag() == "--quick")
      quick = true;
    else if (args.flag() == "--filter")
      filter = args.value();
    else if (args.flag() == "--csv")
      csv_path = args.value();
    else if (args.flag() == "--repeat")
      repeat = static_cast<int>(args.number(1));
    else if (args.flag() == "--help")
      usage(0);
    else
      usage(1);
  }
  std::vector<Case> cases = {{"pig", "meshes/pig.off"},
                             {"elephant", "meshes/elephant.off"},
                             {"showcase", "scenes/showcase.json"},
                             {"flight-helmet", "scenes/flight-helmet.json"},
                             {"elephant-budget", "meshes/elephant.off", 1.2}};
  if (quick) cases.resize(1);
  const std::filesystem::path parent = std::filesystem::path(csv_path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  std::FILE* csv = std::fopen(csv_path.c_str(), "w");
  if (!csv) {
    std::fprintf(stderr, "lucent_frame_update_bench: cannot write %s\n", csv_path.c_str());
    return 1;
  }
  std::fprintf(csv,
               "case,path,frames,triangles,nodes,full_bytes_per_frame,changed_bytes_per_frame,changed_share,"
               "ranges_per_frame,rewritten_share,full_order_us_per_frame,update_us_per_frame,"
               "update_over_full,same\n");
  bool all_same = true;
  for (const Case& c : cases) {
    for (const char* path : {"orbit", "walk"}) {
      const std::string name = c.name + "/" + path;
      if (!filter.empty() && name.find(filter) == std::string::npos) continue;
      static std::string built_name;
      static BspModel model;
      if (built_name != c.name) {
        BuildOptions options;
        options.exact_vertices = false;
        options.max_growth = c.max_growth;
        model = build_bsp(load_scene(lucent::test::data_path(c.scene)), options).model;
        built_name = c.name;
      }
      const int frames = quick ? 31 : (path[0] == 'o' ? 361 : 241);
      const std::vector<View> views = path[0] == 'o'
                                          ? lucent::test::orbit_views(model, {frames, 1.0, 1.2, 0.25})
                                          : lucent::test::walk_views(model, frames, -0.25, 1.25);
      const Result r = run_path(model, views, repeat);
      all_same = all_same && r.same;
      const double steps = frames - 1;
      const double full_bytes = 12.0 * model.translucent_triangles;
      const double changed = r.changed_bytes / steps;
      const double rewritten_share = r.rewritten / steps / std::max<double>(model.translucent_triangles, 1);
      const double full_us = 1e6 * r.full_seconds / frames, update_us = 1e6 * r.update_seconds / steps;
      std::printf(
          "%-22s %4d frames %8u tris: changed %10.0f of %10.0f bytes/frame (%6.2f%%, %6.1f ranges), "
          "rewritten %6.2f%%, full order %8.1f us, update %8.1f us (%.2fx)%s\n",
          name.c_str(), frames, model.translucent_triangles, changed, full_bytes, 100 * changed / full_bytes,
          r.ranges / steps, 100 * rewritten_share, full_us, update_us, update_us / full_us,
          r.same ? "" : "  DIFFERENT OUTPUT");
      std::fprintf(csv, "%s,%s,%d,%u,%zu,%.0f,%.1f,%.6f,%.2f,%.6f,%.3f,%.3f,%.4f,%d\n", c.name.c_str(), path,
                   frames, model.translucent_triangles, model.nodes.size(), full_bytes, changed,
                   changed / full_bytes, r.ranges / steps, rewritten_share, full_us, update_us,
                   update_us / full_us, r.same ? 1 : 0);
      std::fflush(stdout);
    }
  }
  std::fclose(csv);
  return all_same ? 0 : 1;
}
