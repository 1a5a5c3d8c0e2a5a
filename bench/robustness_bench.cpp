// robustness_bench.cpp — the robustness sweep: every case of robustness_cases.cpp built with
// every arithmetic kernel, each build in its own child process (a crash or a hang is a result, not the
// end of the run), checked with the exact order checker and for coverage defects. One line per case:
//
//   name: N tris | exact ok, M fragments, V violations, C coverage defects, T ms | filtered ... (S x exact) |
//   ...
//
// and one CSV row per case and kernel; at the end a Markdown report (docs/robustness.md for the full
// sweep) with a summary per kernel, a family x kernel table and every case. Speed is the exact kernel's
// build time over the kernel's, both measured in this run.
//
// usage: lucent_robustness_bench [--quick] [--filter SUBSTR] [--kernels LIST] [--csv FILE] [--report FILE]
//                                [--max-seconds S] [--max-memory-mb M] [--views N] [--size PX] [--data DIR]
// The meshes are read from data/meshes by default (LUCENT_DATA_DIR, tests/support/data.hpp).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "bench_args.hpp"
#include "lucent/build.hpp"
#include "robustness_cases.hpp"
#include "support/data.hpp"

namespace {

using lucent::ArithmeticKernel;
using lucent::robustness::Case;
using lucent::robustness::Measurement;
using lucent::robustness::Status;

struct Options {
  bool quick = false;
  std::string filter;
  std::vector<lucent::robustness::KernelVariant> kernels = lucent::robustness::kernel_variants();
  std::string csv;     // default: out/robustness/robustness[-quick].csv
  std::string report;  // default: docs/robustness.md, or out/robustness/robustness-quick.md with --quick
  double max_seconds = 120.0;
  double max_memory_mb = 4096.0;
  std::size_t views = 12;
  int size = 256;
  std::string data = lucent::test::data_dir() + "/meshes";
  std::string command;  // how this run was started, for the report
};

struct Row {
  const Case* c = nullptr;
  bool missing = false;
  std::vector<Measurement> by_kernel;  // in Options::kernels order
};

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return text;
}

std::string csv_quote(const std::string& s) {
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

std::string md_escape(const std::string& s) {
  std::string out;
  for (char ch : s) out += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return out;
}

// 12,345
std::string thousands(uint64_t n) {
  std::string digits = std::to_string(n), out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

std::string fixed(double x, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, x);
  return text;
}

// Build time in the unit that keeps 2-3 significant digits.
std::string duration(double seconds) {
  if (seconds < 1e-3) return fixed(seconds * 1e6, 0) + " us";
  if (seconds < 1.0) return fixed(seconds * 1e3, seconds < 0.1 ? 2 : 1) + " ms";
  return fixed(seconds, 2) + " s";
}

bool ok(const Measurement& m) {
  return m.status == Status::Ok;
}

// Exact build time over this one: > 1 means faster than exact. 0 when either did not build.
double speed_vs_exact(const Row& row, std::size_t k, const Options& opt) {
  for (std::size_t e = 0; e < opt.kernels.size(); ++e) {
    if (opt.kernels[e].kernel != ArithmeticKernel::Exact) continue;
    const Measurement &x = row.by_kernel[e], &m = row.by_kernel[k];
    if (ok(x) && ok(m) && m.build_seconds > 0) return x.build_seconds / m.build_seconds;
  }
  return 0.0;
}

// "error (fragment limit)", "crash (Segmentation fault)", "timeout", "ok".
std::string status_text(const Measurement& m) {
  std::string s = lucent::robustness::status_name(m.status);
  if (m.status == Status::Error && m.error_kind[0]) s += std::string(" (") + m.error_kind + ")";
  if (m.status == Status::Crash && m.signal) s += std::string(" (") + strsignal(m.signal) + ")";
  return s;
}

std::string one_line(const Row& row, const Options& opt) {
  std::string line = row.c->name + ":";
  const Measurement* first = nullptr;
  for (const Measurement& m : row.by_kernel)
    if (m.input_triangles) first = first ? first : &m;
  if (first) line += " " + thousands(first->input_triangles) + " tris";
  for (std::size_t k = 0; k < opt.kernels.size(); ++k) {
    const Measurement& m = row.by_kernel[k];
    line += std::string(" | ") + opt.kernels[k].name + " " + status_text(m);
    if (m.status == Status::Ok || (m.status == Status::Timeout && m.fragments)) {
      line += ", " + thousands(m.fragments) + " fragments, " + thousands(m.violations) + " violations";
      if (m.status == Status::Ok && !m.checks_complete)
        line += " (checks cut at " + std::to_string(m.views) + " views)";
      if (m.coverage_cameras) line += ", " + thousands(m.coverage_differing) + " coverage defects";
      line += ", " + duration(m.build_seconds);
      const double s = speed_vs_exact(row, k, opt);
      if (opt.kernels[k].kernel != ArithmeticKernel::Exact && s > 0) line += " (" + fixed(s, 2) + "x exact)";
    }
  }
  return line;
}

void write_csv(const std::string& path, const std::vector<Row>& rows, const Options& opt) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
  std::fprintf(
      f,
      "case,family,kernel,status,error_kind,input_triangles,fragments,growth,depth,views,views_planned,"
      "checks_complete,violations,violating_views,coverage_cameras,coverage_pixels_differing,coverage_pixels_"
      "fewer,"
      "coverage_pixels_more,coverage_pixels_covered,gpu_pixels_differing,gpu_input_noise,"
      "gpu_pixels_saturated,build_seconds,"
      "speed_vs_exact,check_seconds,peak_rss_bytes,message\n");
  for (const Row& row : rows) {
    for (std::size_t k = 0; k < opt.kernels.size(); ++k) {
      const Measurement& m = row.by_kernel[k];
      const bool built = m.fragments > 0 || ok(m);
      std::fprintf(f, "%s,%s,%s,%s,%s,", csv_quote(row.c->name).c_str(), csv_quote(row.c->family).c_str(),
                   opt.kernels[k].name.c_str(),
                   row.missing ? "missing" : lucent::robustness::status_name(m.status),
                   csv_quote(m.error_kind).c_str());
      if (built) {
        std::fprintf(f, "%llu,%llu,%.6g,%llu,", (unsigned long long)m.input_triangles,
                     (unsigned long long)m.fragments,
                     m.input_triangles ? double(m.fragments) / double(m.input_triangles) : 0.0,
                     (unsigned long long)m.depth);
      } else {
        std::fprintf(f, ",,,,");
      }
      if (ok(m)) {
        std::fprintf(f, "%llu,%llu,%d,%llu,%llu,", (unsigned long long)m.views,
                     (unsigned long long)m.views_planned, int(m.checks_complete),
                     (unsigned long long)m.violations, (unsigned long long)m.violating_views);
      } else {
        std::fprintf(f, ",,,,,");
      }
      if (ok(m) && m.coverage_cameras) {
        std::fprintf(f, "%llu,%llu,%llu,%llu,%llu,%llu,%llu,%llu,", (unsigned long long)m.coverage_cameras,
                     (unsigned long long)m.coverage_differing, (unsigned long long)m.coverage_fewer,
                     (unsigned long long)m.coverage_more, (unsigned long long)m.coverage_covered,
                     (unsigned long long)m.coverage_gpu_differing, (unsigned long long)m.coverage_gpu_noise,
                     (unsigned long long)m.coverage_saturated);
      } else {
        std::fprintf(f, ",,,,,,,,");
      }
      const double s = speed_vs_exact(row, k, opt);
      if (built)
        std::fprintf(f, "%.6g,", m.build_seconds);
      else
        std::fprintf(f, ",");
      if (s > 0)
        std::fprintf(f, "%.6g,", s);
      else
        std::fprintf(f, ",");
      if (ok(m))
        std::fprintf(f, "%.6g,", m.check_seconds);
      else
        std::fprintf(f, ",");
      std::fprintf(f, "%llu,%s\n", (unsigned long long)m.peak_rss_bytes, csv_quote(m.message).c_str());
    }
  }
  std::fclose(f);
}

// ---- the Markdown report ------------------------------------------------------------------------

struct Totals {
  int cases = 0, ok = 0, errors = 0, crashes = 0, timeouts = 0;
  std::map<std::string, int> error_kinds;
  int violating_cases = 0, coverage_cases = 0, defective_cases = 0, partial_checks = 0;
  uint64_t violations = 0, views = 0, defects = 0, covered = 0, gpu = 0, gpu_noise = 0;
  double seconds = 0.0, exact_seconds = 0.0;  // over the cases that every kernel built
  int timed_cases = 0;
};

Totals totals(const std::vector<const Row*>& rows, std::size_t k, const Options& opt) {
  Totals t;
  std::size_t exact = opt.kernels.size();
  for (std::size_t e = 0; e < opt.kernels.size(); ++e)
    if (opt.kernels[e].kernel == ArithmeticKernel::Exact) exact = e;
  for (const Row* row : rows) {
    if (row->missing) continue;
    const Measurement& m = row->by_kernel[k];
    ++t.cases;
    switch (m.status) {
      case Status::Ok:
        ++t.ok;
        break;
      case Status::Error:
        ++t.errors;
        ++t.error_kinds[m.error_kind];
        break;
      case Status::Crash:
        ++t.crashes;
        break;
      case Status::Timeout:
        ++t.timeouts;
        break;
    }
    if (!ok(m)) continue;
    t.partial_checks += !m.checks_complete;
    t.views += m.views;
    t.violations += m.violations;
    t.violating_cases += m.violations > 0;
    if (m.coverage_cameras) {
      ++t.coverage_cases;
      t.defects += m.coverage_differing;
      t.covered += m.coverage_covered;
      t.gpu += m.coverage_gpu_differing;
      t.gpu_noise += m.coverage_gpu_noise;
      t.defective_cases += m.coverage_differing > 0;
    }
    bool all = true;
    for (const Measurement& x : row->by_kernel) all = all && ok(x);
    if (all && exact < opt.kernels.size()) {
      t.seconds += m.build_seconds;
      t.exact_seconds += row->by_kernel[exact].build_seconds;
      ++t.timed_cases;
    }
  }
  return t;
}

std::string failures_text(const Totals& t) {
  std::string s;
  auto add = [&](const std::string& part) { s += (s.empty() ? "" : ", ") + part; };
  for (const auto& [kind, n] : t.error_kinds)
    add(std::to_string(n) + " error (" + (kind.empty() ? "?" : kind) + ")");
  if (t.crashes) add(std::to_string(t.crashes) + " crash");
  if (t.timeouts) add(std::to_string(t.timeouts) + " timeout");
  if (t.partial_checks) add(std::to_string(t.partial_checks) + " built, checks cut at the time limit");
  return s.empty() ? "none" : s;
}

// The report's fixed text: what the kernels are and what each column means.
const char* const kKernelsAndColumns =
    "The kernels:\n\n"
    "- `exact` (the default): fragment vertices defined by the input (an input vertex, an input edge cut "
    "by a plane, or three planes), exact predicates on them, shared split vertices and repaired "
    "T-junctions. It must show 0 violations, 0 coverage defects, no crash and no timeout everywhere.\n"
    "- `filtered`: exact predicates (CGAL Epick) on split points rounded to double: each decision is exact "
    "for the rounded point it is asked about, but the points are off their planes by an ulp. Exact signs of "
    "rounded points can also disagree with convexity: a plane passing close to a run of nearly collinear "
    "vertices (a split point between the two ends of an edge) can give them alternating signs, and "
    "clipping then makes overlapping pieces, which is the filtered kernel's double coverage.\n"
    "- `double`: plain double with a tolerance (`--epsilon`, default 1e-5 of the scene's diagonal).\n"
    "- `double-abs`: the same with the fixed absolute tolerance common BSP libraries use (`--kernel double "
    "--epsilon 1e-5 --epsilon-absolute`): coarse on small scenes, finer than rounding on big or far ones.\n\n"
    "Columns:\n\n"
    "- **status**: `ok`; `error (kind)` when the builder refused with a BuildError (kinds: fragment limit, "
    "memory limit, coordinate range, ...); `crash (signal)`; `timeout` (the build ran past the time limit; "
    "when only the checks did, the status is `ok` and the counts cover the views checked).\n"
    "- **fragments**: translucent triangles out (the input's are under *tris*).\n"
    "- **violations**: pairs drawn in the wrong order, counted exactly by `count_order_violations` over the "
    "case's views (*views*: perspective eyes inside, around, exactly on input triangles' planes, 1e-12 "
    "diagonals off them, 1e6 diagonals away, and orthographic directions, each checked from the nearest eye "
    "back along it that gives the same order; 12 per case, 6 and none of the far ones for meshes of "
    "thousands of triangles, which `eyes-far/bones` takes that far) against the model's vertices: exact "
    "ones for `exact`, the doubles the other kernels computed for theirs.\n";
const char* const kCoverageColumns =
    "): cracks (fewer layers) and double coverage (more); *covered* is the pixels covered at all. Counted "
    "by sampling pixel centres as a rasteriser does (top-left rule), in double, from the vertices as the "
    "file stores them (`coverage_defects`, render/src/coverage.cpp).\n"
    "- **GPU**: the same comparison drawn by OSMesa with additive blending of 1/255 per layer. The GPU "
    "snaps vertices to its sub-pixel grid, which moves every edge through a new vertex a little, so it "
    "shows a few pixels of difference even for fragments that tile their triangles exactly; *noise* is "
    "how many pixels its count of the unsplit input itself differs from the exact sampling. A GPU count "
    "at the level of the noise is no defect; one far above it is the same defect the first column "
    "counts.\n"
    "- **build**: `build_bsp` alone; **speed**: the exact kernel's build time over this kernel's, same run "
    "(> 1: faster than exact). Tiny builds are noisy; the totals below are the steadier ratio.\n\n";

std::string report(const std::vector<Row>& rows, const Options& opt, double wall_s) {
  std::ostringstream md;
  md << "# Robustness: what each arithmetic kernel buys\n\n"
     << "<!-- Generated by bench/robustness_bench.cpp; do not edit, rerun scripts/robustness. -->\n\n"
     << "Generated by `scripts/robustness" << (opt.quick ? " --quick" : "") << "`, which runs `"
     << opt.command << "`, on " << utc_now() << " (" << sysconf(_SC_NPROCESSORS_ONLN)
     << " cores, Release build; the sweep "
     << "took " << fixed(wall_s / 60.0, 1)
     << " min). Every case of `tests/support/robustness_cases.cpp` is built with "
     << "each kernel of `lucent build --kernel` in its own child process (limits: "
     << fixed(opt.max_seconds, 0) << " s for the build and its checks, " << fixed(opt.max_memory_mb, 0)
     << " MB of address space), then checked. Raw numbers: `" << opt.csv
     << "` (one row per case and kernel).\n\n"
     << kKernelsAndColumns;
  md << "- **coverage defects**: pixels whose translucent layer count differs from that of the unsplit "
        "input, "
     << "summed over four cameras (three perspective ones around the bounds and one orthographic, "
     << opt.size << "x" << opt.size << kCoverageColumns;

  md << "## Summary\n\n"
     << "| kernel | cases | ok | failures | cases with violations | violations | cases with coverage defects "
        "| "
        "defect pixels / covered | GPU pixels (noise) | build s (cases all built) | speed vs exact |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<const Row*> all;
  for (const Row& r : rows) all.push_back(&r);
  for (std::size_t k = 0; k < opt.kernels.size(); ++k) {
    const Totals t = totals(all, k, opt);
    md << "| " << opt.kernels[k].name << " | " << t.cases << " | " << t.ok << " | " << failures_text(t)
       << " | " << t.violating_cases << " | " << thousands(t.violations) << " | " << t.defective_cases
       << " of " << t.coverage_cases << " | " << thousands(t.defects) << " / " << thousands(t.covered)
       << " | " << thousands(t.gpu) << " (" << thousands(t.gpu_noise) << ") | " << fixed(t.seconds, 2)
       << " | " << (t.seconds > 0 ? fixed(t.exact_seconds / t.seconds, 2) + "x" : "-") << " |\n";
  }

  // Family x kernel: where each kernel fails.
  // The exact kernel's promise, checked: every case where it did not hold, or "nowhere".
  for (std::size_t k = 0; k < opt.kernels.size(); ++k) {
    if (opt.kernels[k].kernel != ArithmeticKernel::Exact) continue;
    md << "\n## Where the exact kernel falls short\n\n";
    int shown = 0;
    for (const Row& row : rows) {
      if (row.missing) continue;
      const Measurement& m = row.by_kernel[k];
      if (ok(m) && m.violations == 0 && m.coverage_differing == 0 && m.checks_complete && m.coverage_cameras)
        continue;
      ++shown;
      md << "- `" << row.c->name << "` (" << md_escape(row.c->description)
         << "): " << md_escape(status_text(m));
      if (ok(m)) {
        md << ", " << thousands(m.violations) << " violations in " << m.violating_views << " of " << m.views
           << " views, " << thousands(m.coverage_differing) << " coverage defects";
        if (!m.checks_complete) md << ", checks cut at the time limit";
        if (m.coverage_cameras == 0) md << ", coverage not measured";
      }
      if (m.message[0]) md << " (" << md_escape(m.message) << ")";
      md << "\n";
    }
    if (!shown)
      md << "Nowhere: 0 violations, 0 coverage defects and no error, crash or timeout in every case.\n";
  }

  std::vector<std::string> families;
  for (const Row& r : rows)
    if (std::find(families.begin(), families.end(), r.c->family) == families.end())
      families.push_back(r.c->family);
  md << "\n## By family\n\nEach cell: cases ok / cases, then violating cases, coverage-defective cases and "
        "failures where there are any.\n\n| family |";
  for (const auto& k : opt.kernels) md << " " << k.name << " |";
  md << "\n|---|";
  for (std::size_t k = 0; k < opt.kernels.size(); ++k) md << "---|";
  md << "\n";
  for (const std::string& family : families) {
    std::vector<const Row*> in;
    for (const Row& r : rows)
      if (r.c->family == family) in.push_back(&r);
    md << "| " << family << " |";
    for (std::size_t k = 0; k < opt.kernels.size(); ++k) {
      const Totals t = totals(in, k, opt);
      md << " " << t.ok << "/" << t.cases;
      if (t.violating_cases)
        md << ", " << t.violating_cases << " violating (" << thousands(t.violations) << ")";
      if (t.defective_cases)
        md << ", " << t.defective_cases << " with defects (" << thousands(t.defects) << " px)";
      if (t.ok < t.cases || t.partial_checks) md << ", " << failures_text(t);
      md << " |";
    }
    md << "\n";
  }

  md << "\n## Every case\n\n"
     << "| case | tris | kernel | status | fragments | violations / views | coverage defects / covered | "
        "GPU (noise) | build | speed |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& row : rows) {
    if (row.missing) {
      md << "| " << row.c->name << " | | | missing (" << md_escape(row.c->required_file)
         << ") | | | | | | |\n";
      continue;
    }
    for (std::size_t k = 0; k < opt.kernels.size(); ++k) {
      const Measurement& m = row.by_kernel[k];
      const bool built = m.fragments > 0 || ok(m);
      md << "| " << (k == 0 ? "`" + row.c->name + "`" : "") << " | "
         << (k == 0 && m.input_triangles ? thousands(m.input_triangles) : "") << " | " << opt.kernels[k].name
         << " | " << md_escape(status_text(m)) << " | " << (built ? thousands(m.fragments) : "-") << " | "
         << (ok(m) ? thousands(m.violations) + " / " + std::to_string(m.views) +
                         (m.checks_complete ? "" : " of " + std::to_string(m.views_planned) + " (cut)")
                   : "-")
         << " | "
         << (ok(m) && m.coverage_cameras
                 ? thousands(m.coverage_differing) + " / " + thousands(m.coverage_covered)
                 : "-")
         << " | "
         << (ok(m) && m.coverage_cameras
                 ? thousands(m.coverage_gpu_differing) + " (" + thousands(m.coverage_gpu_noise) + ")"
                 : "-")
         << " | " << (built ? duration(m.build_seconds) : "-") << " | ";
      const double s = speed_vs_exact(row, k, opt);
      md << (opt.kernels[k].kernel != ArithmeticKernel::Exact && s > 0 ? fixed(s, 2) + "x" : "") << " |\n";
    }
  }
  md << "\nCase descriptions:\n\n";
  for (const Row& row : rows) md << "- `" << row.c->name << "`: " << md_escape(row.c->description) << "\n";
  return md.str();
}

void write_text(const std::string& path, const std::string& text) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !written) throw std::runtime_error(path + ": write failed");
  std::filesystem::rename(tmp, path);
}

[[noreturn]] void usage(int code) {
  std::fprintf(
      code ? stderr : stdout,
      "usage: lucent_robustness_bench [--quick] [--filter SUBSTR] [--kernels LIST] [--csv FILE]\n"
      "                               [--report FILE] [--max-seconds S] [--max-memory-mb M] [--views N]\n"
      "                               [--size PX] [--data DIR]\n"
      "  --quick          only the small cases (about a minute)\n"
      "  --filter SUBSTR  only cases whose name contains SUBSTR\n"
      "  --kernels LIST   comma list of exact, filtered, double, double-abs (default all four)\n"
      "  --csv FILE       one row per case and kernel (default out/robustness/robustness[-quick].csv)\n"
      "  --report FILE    the Markdown report (default docs/robustness.md; with --quick\n"
      "                   out/robustness/robustness-quick.md); '-' for none\n"
      "  --max-seconds S  time limit of one case and kernel: build and checks (default 120)\n"
      "  --max-memory-mb M  address-space limit of each child, 0 = none (default 4096)\n"
      "  --views N        views per case for the order check (default 12)\n"
      "  --size PX        coverage image edge (default 256)\n"
      "  --data DIR       folder of the meshes (default: $LUCENT_DATA_DIR/meshes, else the build's "
      "data/meshes)\n");
  std::exit(code);
}

Options parse(int argc, char** argv) {
  Options opt;
  opt.command = "lucent_robustness_bench";
  for (int i = 1; i < argc; ++i) opt.command += std::string(" ") + argv[i];
  lucent::bench::ArgReader args("lucent_robustness_bench", argc, argv, usage);
  auto value = [&] { return args.value(); };
  auto number = [&](double min) { return args.number(min); };
  while (args.next()) {
    const std::string& a = args.flag();
    if (a == "--quick") {
      opt.quick = true;
    } else if (a == "--filter") {
      opt.filter = value();
    } else if (a == "--kernels") {
      opt.kernels.clear();
      std::stringstream list(value());
      std::string name;
      while (std::getline(list, name, ',')) {
        try {
          opt.kernels.push_back(lucent::robustness::find_kernel_variant(name));
        } catch (const std::invalid_argument& e) {
          std::fprintf(stderr, "lucent_robustness_bench: --kernels: %s\n", e.what());
          usage(1);
        }
      }
      if (opt.kernels.empty()) usage(1);
    } else if (a == "--csv") {
      opt.csv = value();
    } else if (a == "--report") {
      opt.report = value();
    } else if (a == "--max-seconds") {
      opt.max_seconds = number(0.001);
    } else if (a == "--max-memory-mb") {
      opt.max_memory_mb = number(0.0);
    } else if (a == "--views") {
      opt.views = std::size_t(number(1.0));
    } else if (a == "--size") {
      opt.size = int(number(8.0));
    } else if (a == "--data") {
      opt.data = value();
    } else if (a == "--help" || a == "-h") {
      usage(0);
    } else {
      std::fprintf(stderr, "lucent_robustness_bench: unknown argument '%s'\n", a.c_str());
      usage(1);
    }
  }
  if (opt.csv.empty())
    opt.csv = opt.quick ? "out/robustness/robustness-quick.csv" : "out/robustness/robustness.csv";
  if (opt.report.empty())
    opt.report = opt.quick ? "out/robustness/robustness-quick.md" : "docs/robustness.md";
  return opt;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Case> cases = lucent::robustness::all_cases(opt.data);
  std::vector<Row> rows;
  int crashes = 0;
  for (const Case& c : cases) {
    if (opt.quick && !c.quick) continue;
    if (!opt.filter.empty() && c.name.find(opt.filter) == std::string::npos) continue;
    Row row;
    row.c = &c;
    row.by_kernel.resize(opt.kernels.size());
    if (!c.required_file.empty() && !std::filesystem::exists(c.required_file)) {
      row.missing = true;
      std::printf("%s: skipped (%s not found)\n", c.name.c_str(), c.required_file.c_str());
      rows.push_back(row);
      continue;
    }
    for (std::size_t k = 0; k < opt.kernels.size(); ++k) {
      lucent::robustness::MeasureOptions mo;
      mo.build = opt.kernels[k].apply(mo.build);
      mo.view_count = opt.views;
      mo.coverage_size = opt.size;
      row.by_kernel[k] = lucent::robustness::measure_in_child(c, mo, {opt.max_seconds, opt.max_memory_mb});
      if (opt.kernels[k].kernel == ArithmeticKernel::Exact && row.by_kernel[k].status == Status::Crash)
        ++crashes;
    }
    std::printf("%s\n", one_line(row, opt).c_str());
    std::fflush(stdout);
    rows.push_back(row);
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  try {
    write_csv(opt.csv, rows, opt);
    if (opt.report != "-") write_text(opt.report, report(rows, opt, wall_s));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lucent_robustness_bench: %s\n", e.what());
    return 4;
  }
  std::printf("robustness: %zu cases x %zu kernels in %.1f s; CSV %s%s%s\n", rows.size(), opt.kernels.size(),
              wall_s, opt.csv.c_str(), opt.report != "-" ? ", report " : "",
              opt.report != "-" ? opt.report.c_str() : "");
  return crashes ? 3 : 0;
}
