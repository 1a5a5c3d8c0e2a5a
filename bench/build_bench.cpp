// build_bench.cpp — the build harness: exact BSP builds of the shared meshes and of generated scenes
// from 10^3 to 2 x 10^6 triangles, one line per case and one CSV row per case:
//
//   name: N tris -> M fragments (growth G, depth D) in T ms (R tris/s, U us/tri; input a, planes b,
//         tree c, tjunctions d, output e ms; S convex shells), peak RSS X MB (Y bytes/input tri),
//         lbsp Z bytes/fragment
//
// T is build_bsp() alone (loading and encoding excluded), R = N / T, U = T / N, and a..e are BuildStats'
// phases. With --repeat K each case runs K times and the run of median T is the one reported. The scaling
// family is the generator "knot" (a closed, folded, self-overlapping tube) from 10^3 to 2 x 10^6
// triangles. --presets builds each mesh with every lucent::Quality preset (the table of
// docs/performance.md); --compare-threads N builds each chosen case with 1 and with N threads and
// prints the speed-up and whether the two .lbsp files are the same bytes. Peak
// RSS is per case: each case runs in a child process forked from this small parent, and the parent reads the
// child's ru_maxrss from wait4(). It covers everything the child touched (the process baseline, the loaded
// scene, the build and the encoded file), so it is an upper bound on the builder's own memory. A child is
// also how a case is stopped at --max-seconds (SIGKILL) and kept from exhausting a shared machine
// (RLIMIT_AS); the fork, limits and wait live in child_process.cpp, shared with the robustness harness.
//
// usage: lucent_build_bench [--quick] [--filter SUBSTR] [--csv FILE] [--max-seconds S] [--max-memory-mb M]
//                           [--data DIR] [--threads N] [--tries K] [--repeat K] [--presets]
//                           [--compare-threads N] [--mesh FILE]...
// The meshes are read from data/meshes by default (LUCENT_DATA_DIR, tests/support/data.hpp).

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "bench_args.hpp"
#include "child_process.hpp"
#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/runtime.hpp"
#include "support/data.hpp"

namespace {

struct Options {
  bool quick = false;
  std::string filter;
  std::string csv = "out/bench/build.csv";
  double max_seconds = 120.0;
  double max_memory_mb = 8192.0;
  std::string data = lucent::test::data_dir() + "/meshes";
  uint32_t threads = 0;             // BuildOptions::threads
  uint32_t tries = 1;               // BuildOptions::tries
  uint32_t repeat = 1;              // runs of each case; the median build time is reported
  bool presets = false;             // each mesh once per lucent::Quality
  uint32_t compare_threads = 0;     // 0: off; else each case with 1 and with this many threads
  std::vector<std::string> meshes;  // --mesh: these files are the cases instead
};

struct Case {
  std::string name;
  std::string family;  // a case that times out or fails skips the larger cases of its family
  std::string params;  // mesh path or generator parameters, for the CSV
  bool quick = false;  // part of --quick (the CI smoke test): all of them together well under 2 s
  std::function<lucent::Scene()> make;
  std::string required_file;                           // empty for generated scenes
  lucent::Quality quality = lucent::Quality::Default;  // the splitter's preset (--presets)
  uint32_t threads = 0;                                // BuildOptions::threads
};

// BuildStats's phases, in the CSV's column order; the last (the trials) is shown only with --tries.
constexpr const char* kPhases[] = {"input", "planes", "tree", "tjunctions", "output", "tries"};
constexpr int kPhaseCount = int(std::size(kPhases));

// What a child sends back through its pipe: plain bytes, no pointers.
struct CaseResult {
  int ok = 0;
  int build_error = 0;  // the builder refused (lucent::BuildError), as opposed to a crash or a bug
  char error[480] = {0};
  uint64_t input_triangles = 0;
  uint64_t fragments = 0;
  uint64_t depth = 0;
  uint64_t nodes = 0;
  uint64_t splits = 0;
  uint64_t lbsp_bytes = 0;
  uint64_t lbsp_hash = 0;    // FNV-1a of the encoded file: whether two builds wrote the same bytes
  uint64_t load_hwm_kb = 0;  // VmHWM right after loading: the scene's share of the peak
  uint64_t convex_shells = 0;
  double load_ms = 0.0;
  double build_ms = 0.0;
  double phase_ms[kPhaseCount] = {};  // as kPhases
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

uint64_t vm_hwm_kb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::strtoull(line.c_str() + 6, nullptr, 10);
  return 0;
}

void set_error(CaseResult& r, const std::string& message) {
  std::snprintf(r.error, sizeof r.error, "%s", message.c_str());
}

// FNV-1a, 64 bits (Fowler, Noll and Vo).
uint64_t fnv1a(const std::vector<uint8_t>& bytes) {
  uint64_t h = 14695981039346656037ull;
  for (uint8_t b : bytes) h = (h ^ b) * 1099511628211ull;
  return h;
}

// The options a case builds with: the defaults (exact kernel), or with --presets the case's preset.
lucent::BuildOptions case_options(const Case& c, const Options& opt) {
  lucent::BuildOptions options;
  options.exact_vertices = false;  // only the order checker needs them
  options.threads = c.threads;
  options.tries = opt.tries;
  return opt.presets ? lucent::quality_preset(c.quality, options) : options;
}

// Runs in the child: load, build with case_options, encode.
CaseResult run_case(const Case& c, const Options& opt) {
  CaseResult r;
  try {
    auto t0 = std::chrono::steady_clock::now();
    lucent::Scene scene = c.make();
    r.load_ms = ms_since(t0);
    r.load_hwm_kb = vm_hwm_kb();
    const lucent::BuildOptions options = case_options(c, opt);
    t0 = std::chrono::steady_clock::now();
    lucent::BuildResult built = lucent::build_bsp(scene, options);
    r.build_ms = ms_since(t0);
    r.input_triangles = built.stats.input_triangles;
    r.fragments = built.model.translucent_triangles;
    r.depth = built.stats.depth;
    r.nodes = built.stats.nodes;
    r.splits = built.stats.splits;
    r.convex_shells = built.stats.convex_shells;
    const lucent::BuildStats& st = built.stats;
    const double phases[kPhaseCount] = {st.input_seconds,     st.planes_seconds, st.tree_seconds,
                                        st.tjunction_seconds, st.output_seconds, st.tries_seconds};
    for (int k = 0; k < kPhaseCount; ++k) r.phase_ms[k] = 1000.0 * phases[k];
    const std::vector<uint8_t> lbsp = lucent::encode_lbsp(built.model);
    r.lbsp_bytes = lbsp.size();
    r.lbsp_hash = fnv1a(lbsp);
    r.ok = 1;
  } catch (const lucent::BuildError& e) {
    r.build_error = 1;
    set_error(r, e.what());
  } catch (const std::bad_alloc&) {
    set_error(r, "out of memory (--max-memory-mb)");
  } catch (const std::exception& e) {
    set_error(r, e.what());
  }
  return r;
}

enum class Outcome { Ok, Failed, TimedOut };

struct Measured {
  Outcome outcome = Outcome::Failed;
  CaseResult result;
  uint64_t peak_rss_bytes = 0;
  double wall_s = 0.0;
};

Measured measure_in_child(const Case& c, const Options& opt) {
  Measured m;
  const lucent::bench::ChildRun run = lucent::bench::run_in_child(
      [&c, &opt] {
        const CaseResult r = run_case(c, opt);
        return std::string(reinterpret_cast<const char*>(&r), sizeof r);
      },
      {opt.max_seconds, opt.max_memory_mb});
  m.wall_s = run.wall_s;
  m.peak_rss_bytes = run.peak_rss_bytes;
  if (run.outcome == lucent::bench::ChildRun::Outcome::TimedOut) {
    m.outcome = Outcome::TimedOut;
  } else if (run.outcome == lucent::bench::ChildRun::Outcome::Returned &&
             run.bytes.size() == sizeof(CaseResult)) {
    std::memcpy(&m.result, run.bytes.data(), sizeof m.result);
    m.outcome = m.result.ok ? Outcome::Ok : Outcome::Failed;
  } else {
    set_error(m.result, run.error.empty() ? "child sent a malformed result" : run.error);
  }
  return m;
}

// --repeat K: the case K times, each in its own child; the run of median build time (the first failure,
// if one fails: a case that fails once is not timed).
Measured measure(const Case& c, const Options& opt) {
  std::vector<Measured> runs;
  for (uint32_t k = 0; k < opt.repeat; ++k) {
    runs.push_back(measure_in_child(c, opt));
    if (runs.back().outcome != Outcome::Ok) return runs.back();
  }
  std::sort(runs.begin(), runs.end(),
            [](const Measured& a, const Measured& b) { return a.result.build_ms < b.result.build_ms; });
  return runs[runs.size() / 2];
}

// The harness's own cases: the shared meshes and the generated families.
std::vector<Case> standard_cases(const Options& opt) {
  std::vector<Case> cases;
  auto mesh = [&](const std::string& name, const std::string& file, bool quick) {
    const std::string path = opt.data + "/" + file;
    cases.push_back({name, name, path, quick, [path] { return lucent::load_scene(path); }, path});
  };
  mesh("tetra_intersected_by_triangle", "tetra_intersected_by_triangle.off", true);
  mesh("pig", "pig.off", true);
  mesh("teapot_npm", "teapot_npm.off", true);
  mesh("mask_cone", "mask_cone.off", false);
  mesh("bones", "bones.off", false);
  mesh("elephant", "elephant.off", false);
  mesh("spot", "spot.obj", false);
  mesh("FlightHelmet", "FlightHelmet/FlightHelmet_world.obj", false);

  auto generated = [&](const std::string& name, const std::string& generator, const std::string& params,
                       bool quick) {
    cases.push_back({name, generator, params, quick,
                     [generator, params] { return lucent::generate_scene(generator, params); }, ""});
  };
  // Closed, non-intersecting objects: shells * segments * (segments - 2) triangles.
  generated("nested-shells-1k", "nested-shells", R"({"shells": 4, "segments": 16})", true);      // 896
  generated("nested-shells-10k", "nested-shells", R"({"shells": 10, "segments": 32})", false);   // 9,600
  generated("nested-shells-100k", "nested-shells", R"({"shells": 25, "segments": 64})", false);  // 99,200
  generated("nested-shells-1M", "nested-shells", R"({"shells": 64, "segments": 128})", false);   // 1,032,192
  // Closed, disjoint objects on a grid: nx * ny * nz translated copies of a UV sphere (32 segments, 960
  // triangles), spaced 2.5 radii apart.
  auto grid = [&](const std::string& name, int nx, int ny, int nz, bool quick) {
    const std::string params =
        std::to_string(nx) + "x" + std::to_string(ny) + "x" + std::to_string(nz) + " spheres, 32 segments";
    cases.push_back({name, "sphere-grid", params, quick,
                     [nx, ny, nz] {
                       const lucent::Scene one =
                           lucent::generate_scene("nested-shells", R"({"shells": 1, "segments": 32})");
                       lucent::Scene scene;
                       scene.source = "sphere grid";
                       for (int i = 0; i < nx; ++i)
                         for (int j = 0; j < ny; ++j)
                           for (int k = 0; k < nz; ++k) {
                             lucent::Object o = one.objects.at(0);
                             o.name = "sphere" + std::to_string(scene.objects.size());
                             for (glm::dvec3& p : o.mesh.positions) p += 2.5 * glm::dvec3(i, j, k);
                             scene.objects.push_back(std::move(o));
                           }
                       return scene;
                     },
                     ""});
  };
  grid("sphere-grid-1k", 1, 1, 1, true);      // 960
  grid("sphere-grid-10k", 2, 2, 3, false);    // 11,520
  grid("sphere-grid-100k", 5, 5, 4, false);   // 96,000
  grid("sphere-grid-1M", 10, 10, 10, false);  // 960,000
  // Random intersecting triangles: the worst case for growth.
  generated("soup-1k", "soup", R"({"n": 1000, "seed": 1})", true);
  generated("soup-10k", "soup", R"({"n": 10000, "seed": 1})", false);
  generated("soup-100k", "soup", R"({"n": 100000, "seed": 1})", false);
  generated("soup-1M", "soup", R"({"n": 1000000, "seed": 1})", false);
  // The scaling family: one closed, non-convex knot tube that overlaps itself in every projection,
  // 2 x segments x sides triangles.
  generated("knot-1k", "knot", R"({"segments": 50, "sides": 10})", false);      // 1,000
  generated("knot-10k", "knot", R"({"segments": 250, "sides": 20})", false);    // 10,000
  generated("knot-100k", "knot", R"({"segments": 1000, "sides": 50})", false);  // 100,000
  generated("knot-1M", "knot", R"({"segments": 5000, "sides": 100})", false);   // 1,000,000
  generated("knot-2M", "knot", R"({"segments": 10000, "sides": 100})", false);  // 2,000,000
  return cases;
}

// What this run measures: the standard cases or the --mesh files, with their threads, and with --presets
// each mesh once per preset.
std::vector<Case> all_cases(const Options& opt) {
  std::vector<Case> cases;
  if (opt.meshes.empty()) {
    cases = standard_cases(opt);
  } else {
    // Each named file, by its file name without the extension (scripts/bench --peer times these).
    for (const std::string& path : opt.meshes) {
      const std::string name = std::filesystem::path(path).stem().string();
      cases.push_back({name, name, path, false, [path] { return lucent::load_scene(path); }, path});
    }
  }
  for (Case& c : cases) c.threads = opt.compare_threads ? 1 : opt.threads;  // --compare-threads: 1 first
  if (!opt.presets) return cases;
  // Each mesh once per preset, the three of a mesh one after another (their times are compared).
  std::vector<Case> presets;
  for (const Case& c : cases) {
    if (c.required_file.empty()) continue;
    for (lucent::Quality q : {lucent::Quality::Fast, lucent::Quality::Default, lucent::Quality::Best}) {
      Case p = c;
      p.name = c.name + "/" + lucent::quality_name(q);
      p.family = p.name;
      p.quality = q;
      presets.push_back(p);
    }
  }
  return presets;
}

std::string csv_quote(const std::string& s) {
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return text;
}

constexpr const char* kCsvHeader =
    "run,name,family,params,status,input_triangles,fragments,growth,depth,nodes,splits,"
    "load_ms,build_ms,input_triangles_per_s,peak_rss_bytes,peak_rss_bytes_per_input_triangle,"
    "load_peak_rss_bytes,lbsp_bytes,lbsp_bytes_per_fragment,input_ms,planes_ms,tree_ms,tjunctions_ms,"
    "output_ms,tries_ms,convex_shells,threads,tries,quality,lbsp_fnv1a,message";

class CsvLog {
 public:
  CsvLog(const std::string& path, const Options& opt) : run_(utc_now()), opt_(opt) {
    const std::filesystem::path p(path);
    if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
    const bool fresh = !std::filesystem::exists(p) || std::filesystem::file_size(p) == 0;
    if (!fresh) {
      // Rows are appended under the file's header: one with other columns would be misread.
      std::ifstream in(path);
      std::string header;
      std::getline(in, header);
      if (header != kCsvHeader)
        throw std::runtime_error(path +
                                 ": its header is not this harness's (columns changed); pass another " +
                                 "--csv FILE or move this one away");
    }
    file_ = std::fopen(path.c_str(), "a");
    if (!file_) throw std::runtime_error(path + ": cannot open for appending: " + std::strerror(errno));
    if (fresh) std::fprintf(file_, "%s\n", kCsvHeader);
  }
  ~CsvLog() {
    if (file_) std::fclose(file_);
  }
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;

  void row(const Case& c, const std::string& status, const Measured* m, const std::string& message) {
    std::fprintf(file_, "%s,%s,%s,%s,%s", run_.c_str(), csv_quote(c.name).c_str(),
                 csv_quote(c.family).c_str(), csv_quote(c.params).c_str(), status.c_str());
    if (m && m->outcome == Outcome::Ok) {
      const CaseResult& r = m->result;
      const double n = double(r.input_triangles), f = double(r.fragments);
      std::fprintf(file_, ",%llu,%llu,%.6g,%llu,%llu,%llu,%.6g,%.6g,%.6g,%llu,%.6g,%llu,%llu,%.6g",
                   (unsigned long long)r.input_triangles, (unsigned long long)r.fragments, n ? f / n : 0.0,
                   (unsigned long long)r.depth, (unsigned long long)r.nodes, (unsigned long long)r.splits,
                   r.load_ms, r.build_ms, r.build_ms > 0 ? n / (r.build_ms / 1000.0) : 0.0,
                   (unsigned long long)m->peak_rss_bytes, n ? double(m->peak_rss_bytes) / n : 0.0,
                   (unsigned long long)(r.load_hwm_kb * 1024), (unsigned long long)r.lbsp_bytes,
                   f ? double(r.lbsp_bytes) / f : 0.0);
      for (double ms : r.phase_ms) std::fprintf(file_, ",%.6g", ms);
      std::fprintf(file_, ",%llu", (unsigned long long)r.convex_shells);
    } else {
      std::fprintf(file_, ",,,,,,,,,,,,,,,,,,,,,");
    }
    const lucent::BuildOptions options = case_options(c, opt_);
    char hash[24] = "";
    if (m && m->outcome == Outcome::Ok)
      std::snprintf(hash, sizeof hash, "%016llx", (unsigned long long)m->result.lbsp_hash);
    std::fprintf(file_, ",%u,%u,%s,%s,%s\n", options.threads, options.tries, lucent::quality_name(c.quality),
                 hash, csv_quote(message).c_str());
    std::fflush(file_);  // a row per finished case, even if the run is interrupted
  }

 private:
  std::string run_;
  Options opt_;  // how each row's case was built (case_options)
  std::FILE* file_ = nullptr;
};

[[noreturn]] void usage(int code) {
  std::fprintf(
      code ? stderr : stdout,
      "usage: lucent_build_bench [--quick] [--filter SUBSTR] [--csv FILE] [--max-seconds S]\n"
      "                          [--max-memory-mb M] [--data DIR] [--threads N] [--tries K]\n"
      "                          [--repeat K] [--presets] [--compare-threads N] [--mesh FILE]...\n"
      "  --quick          only the small cases (a CI smoke test, well under 2 s)\n"
      "  --filter SUBSTR  only cases whose name contains SUBSTR\n"
      "  --csv FILE       append one row per case (default out/bench/build.csv)\n"
      "  --max-seconds S  stop a case after S s and skip the larger ones of its family (default 120)\n"
      "  --max-memory-mb M  address-space limit of each case, 0 = none (default 8192)\n"
      "  --data DIR       folder of the meshes (default: $LUCENT_DATA_DIR/meshes, else the build's "
      "data/meshes)\n"
      "  --threads N      worker threads of each build, 0 = one per core (default 0)\n"
      "  --tries K        build each small subtree K ways, the best kept (lucent build --tries; default "
      "1)\n"
      "  --repeat K       run each case K times, report the run of median build time (default 1)\n"
      "  --presets        the meshes only, each with --quality fast, default and best (not with --tries)\n"
      "  --compare-threads N  each case with 1 and with N threads: the speed-up, and whether the .lbsp "
      "files are the same bytes\n"
      "  --mesh FILE      this mesh file as the only case (repeatable), named by its file name\n");
  std::exit(code);
}

Options parse(int argc, char** argv) {
  Options opt;
  lucent::bench::ArgReader args("lucent_build_bench", argc, argv, usage);
  auto value = [&] { return args.value(); };
  auto number = [&](double min) { return args.number(min); };
  while (args.next()) {
    const std::string& a = args.flag();
    if (a == "--quick")
      opt.quick = true;
    else if (a == "--filter")
      opt.filter = value();
    else if (a == "--csv")
      opt.csv = value();
    else if (a == "--max-seconds")
      opt.max_seconds = number(0.001);
    else if (a == "--max-memory-mb")
      opt.max_memory_mb = number(0.0);
    else if (a == "--data")
      opt.data = value();
    else if (a == "--threads")
      opt.threads = static_cast<uint32_t>(number(0.0));
    else if (a == "--tries") {
      const double k = number(1.0);
      if (k > 64 || k != std::floor(k)) {
        std::fprintf(stderr, "lucent_build_bench: --tries: expected a whole number from 1 to 64, got %g\n",
                     k);
        usage(1);
      }
      opt.tries = static_cast<uint32_t>(k);
    } else if (a == "--repeat")
      opt.repeat = static_cast<uint32_t>(number(1.0));
    else if (a == "--mesh")
      opt.meshes.push_back(value());
    else if (a == "--presets")
      opt.presets = true;
    else if (a == "--compare-threads")
      opt.compare_threads = static_cast<uint32_t>(number(1.0));
    else if (a == "--help" || a == "-h")
      usage(0);
    else {
      std::fprintf(stderr, "lucent_build_bench: unknown argument '%s'\n", a.c_str());
      usage(1);
    }
  }
  if (opt.presets && opt.tries != 1) {
    std::fprintf(stderr, "lucent_build_bench: --presets sets --tries itself (best tries several ways)\n");
    usage(1);
  }
  return opt;
}

std::string ok_line(const Case& c, const Measured& m, const Options& opt) {
  const CaseResult& r = m.result;
  const lucent::BuildOptions options = case_options(c, opt);
  const double n = double(r.input_triangles), f = double(r.fragments);
  char phases[256];
  int used = 0;
  for (int k = 0; k < (options.tries > 1 ? kPhaseCount : kPhaseCount - 1); ++k)
    used += std::snprintf(phases + used, sizeof phases - std::size_t(used), "%s%s %.0f", k ? ", " : "",
                          kPhases[k], r.phase_ms[k]);
  char line[1024];
  std::snprintf(
      line, sizeof line,
      "%s: %llu tris -> %llu fragments (growth %.3f, depth %llu) in %.1f ms (%.0f tris/s, %.2f us/tri; %s "
      "ms; %llu convex shells; %s threads%s), peak RSS %.1f MB (%.0f bytes/input tri), lbsp %.1f "
      "bytes/fragment",
      c.name.c_str(), (unsigned long long)r.input_triangles, (unsigned long long)r.fragments, n ? f / n : 0.0,
      (unsigned long long)r.depth, r.build_ms, r.build_ms > 0 ? n / (r.build_ms / 1000.0) : 0.0,
      n ? 1000.0 * r.build_ms / n : 0.0, phases, (unsigned long long)r.convex_shells,
      c.threads ? std::to_string(c.threads).c_str() : "all",
      options.tries > 1 ? ("; " + std::to_string(options.tries) + " tries").c_str() : "",
      double(m.peak_rss_bytes) / 1048576.0, n ? double(m.peak_rss_bytes) / n : 0.0,
      f ? double(r.lbsp_bytes) / f : 0.0);
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  std::vector<Case> cases = all_cases(opt);
  std::unique_ptr<CsvLog> csv;
  try {
    csv = std::make_unique<CsvLog>(opt.csv, opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lucent_build_bench: %s\n", e.what());
    return 4;
  }

  // Family -> why its larger cases are skipped (its first case that timed out or failed).
  std::map<std::string, std::string> stopped;
  int failures = 0, ran = 0;
  for (const Case& c : cases) {
    if (opt.quick && !c.quick) continue;
    if (!opt.filter.empty() && c.name.find(opt.filter) == std::string::npos) continue;
    if (auto s = stopped.find(c.family); s != stopped.end()) {
      std::printf("%s: skipped (%s)\n", c.name.c_str(), s->second.c_str());
      csv->row(c, "skipped", nullptr, s->second);
      continue;
    }
    if (!c.required_file.empty() && !std::filesystem::exists(c.required_file)) {
      std::printf("%s: skipped (%s not found)\n", c.name.c_str(), c.required_file.c_str());
      csv->row(c, "missing", nullptr, c.required_file + " not found");
      continue;
    }
    ++ran;
    const Measured m = measure(c, opt);
    if (m.outcome == Outcome::Ok) {
      std::printf("%s\n", ok_line(c, m, opt).c_str());
      csv->row(c, "ok", &m, "");
      if (opt.compare_threads) {
        // The same case with compare_threads threads: the speed-up over the run above, and the bytes.
        Case more = c;
        more.threads = opt.compare_threads;
        const Measured mm = measure(more, opt);
        if (mm.outcome == Outcome::Ok) {
          std::printf("%s\n", ok_line(more, mm, opt).c_str());
          csv->row(more, "ok", &mm, "");
          const bool same =
              mm.result.lbsp_hash == m.result.lbsp_hash && mm.result.lbsp_bytes == m.result.lbsp_bytes;
          if (!same) ++failures;  // the output must not depend on the thread count
          std::printf("%s: threads %u vs %u: %.1f ms vs %.1f ms, speed-up %.2fx, .lbsp %s\n", c.name.c_str(),
                      c.threads, more.threads, m.result.build_ms, mm.result.build_ms,
                      mm.result.build_ms > 0 ? m.result.build_ms / mm.result.build_ms : 0.0,
                      same ? "identical" : "DIFFERENT");
        } else {
          ++failures;
          std::printf("%s: with %u threads: %s\n", c.name.c_str(), more.threads,
                      mm.outcome == Outcome::TimedOut ? "timed out" : mm.result.error);
        }
      }
      continue;
    }
    // A larger case of the same family would take longer and need more: skip it.
    char why[640];
    if (m.outcome == Outcome::TimedOut) {
      std::printf("%s: timed out after %g s (--max-seconds); larger %s cases skipped\n", c.name.c_str(),
                  opt.max_seconds, c.family.c_str());
      std::snprintf(why, sizeof why, "%s timed out after --max-seconds %g", c.name.c_str(), opt.max_seconds);
      csv->row(c, "timeout", &m, why);
    } else {
      // BuildError (e.g. the fragment limit) is a result of the case; anything else is a harness failure.
      if (!m.result.build_error) ++failures;
      std::printf("%s: %s after %.1f s: %s; larger %s cases skipped\n", c.name.c_str(),
                  m.result.build_error ? "build error" : "failed", m.wall_s, m.result.error,
                  c.family.c_str());
      std::snprintf(why, sizeof why, "%s failed: %s", c.name.c_str(), m.result.error);
      csv->row(c, m.result.build_error ? "build-error" : "failed", &m, m.result.error);
    }
    stopped[c.family] = why;
  }
  std::printf("build bench: %d cases run, CSV appended to %s\n", ran, opt.csv.c_str());
  return failures ? 3 : 0;
}
