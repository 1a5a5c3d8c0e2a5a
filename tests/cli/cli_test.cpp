// End-to-end tests of the `lucent` command: every command's --help, error exits (one line on stderr,
// no partial output), deterministic builds, truncated and corrupted .lbsp files, the order writer's
// precision, and the order checker on pinwheel. Each test runs the executable in its own temp folder.
#include <gtest/gtest.h>

#include "cli_fixture.hpp"
#include "lucent/build.hpp"
#include "support/data.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

using lucent::test::quote;
using lucent::test::read_bytes;

struct RunResult {
  int code = -1;
  std::string out, err;
};

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

class Cli : public lucent::test::LucentExeTest {
 protected:
  // Runs `lucent args...` in the temp folder.
  RunResult lucent(const std::vector<std::string>& args) {
    std::string cmd = "cd " + quote(dir_.string()) + " && " + quote(exe_);
    for (const auto& a : args) cmd += " " + quote(a);
    cmd += " >" + quote((dir_ / ".stdout").string()) + " 2>" + quote((dir_ / ".stderr").string());
    int status = std::system(cmd.c_str());
    RunResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_bytes(dir_ / ".stdout");
    r.err = read_bytes(dir_ / ".stderr");
    fs::remove(dir_ / ".stdout");
    fs::remove(dir_ / ".stderr");
    return r;
  }

  // Files in the temp folder other than `keep` (catches leftover temporaries and partial outputs).
  std::vector<std::string> files_except(const std::vector<std::string>& keep) {
    std::vector<std::string> extra;
    for (const auto& e : fs::directory_iterator(dir_)) {
      std::string name = e.path().filename().string();
      bool kept = false;
      for (const auto& k : keep) kept = kept || k == name;
      if (!kept) extra.push_back(name);
    }
    return extra;
  }

  static std::string pinwheel() {
    fs::path scene = lucent::test::data_path("scenes/pinwheel.json");
    return fs::exists(scene) ? scene.string() : "gen:pinwheel";
  }

  // Builds pinwheel into `name` and returns the build's JSON statistics.
  nlohmann::json build(const std::string& name, const std::string& input = pinwheel()) {
    RunResult r = lucent({"build", input, "-o", name, "--json"});
    EXPECT_EQ(r.code, 0) << r.err;
    if (r.code != 0) return {};
    return nlohmann::json::parse(r.out);
  }
};

// Exactly one line, "lucent: ...", on stderr.
void expect_error_line(const RunResult& r, const std::string& mentions) {
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.rfind("lucent: ", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << r.err;
  if (!mentions.empty()) {
    EXPECT_NE(r.err.find(mentions), std::string::npos) << r.err;
  }
}

// Two triangles crossing each other: a tiny valid mesh the test owns.
const char* kCrossingOff =
    "OFF\n6 2 0\n"
    "-1 0 -1\n1 0 -1\n0 0 1\n"
    "-1 -1 0\n1 -1 0\n0 1 0\n"
    "3 0 1 2\n3 3 4 5\n";

}  // namespace

TEST_F(Cli, HelpOnEveryCommand) {
  for (const char* cmd : {"", "build", "info", "order", "check", "export", "render", "compare"}) {
    std::vector<std::string> args;
    if (*cmd) args.push_back(cmd);
    args.push_back("--help");
    RunResult r = lucent(args);
    EXPECT_EQ(r.code, 0) << cmd << ": " << r.err;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << cmd << ": " << r.out;
    if (*cmd) {
      EXPECT_NE(r.out.find(cmd), std::string::npos) << r.out;
    }
  }
}

TEST_F(Cli, Version) {
  RunResult r = lucent({"--version"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("lucent"), std::string::npos) << r.out;
}

TEST_F(Cli, UsageErrorsExitOne) {
  expect_error_line(lucent({}), "");
  EXPECT_EQ(lucent({}).code, 1);
  EXPECT_EQ(lucent({"frobnicate"}).code, 1);
  RunResult r = lucent({"build", "x.off"});  // no -o
  EXPECT_EQ(r.code, 1);
  expect_error_line(r, "");
  EXPECT_EQ(lucent({"order", "x.lbsp", "--eye", "1,2"}).code, 1);
  EXPECT_EQ(lucent({"order", "x.lbsp", "--eye", "1,2,3", "--ortho", "0,0,1"}).code, 1);
}

TEST_F(Cli, BadOptionValuesAreUsageErrorsBeforeTheInputIsRead) {
  // Option values are checked while the command line is parsed: the error names the option, exits 1
  // although the input is missing too, and nothing is written.
  const std::pair<std::vector<std::string>, std::string> cases[] = {
      {{"render", "missing.obj", "-o", "a.png", "--eye", "1,2"}, "--eye"},
      {{"render", "missing.obj", "-o", "a.png", "--up", "1,2,3,4"}, "--up"},
      {{"render", "missing.obj", "-o", "a.png", "--size", "0x5"}, "--size"},
      {{"render", "missing.obj", "-o", "a.png", "--background", "1,1,1"}, "--background"},
      {{"render", "missing.obj", "-o", "a.png", "--fov", "180"}, "--fov"},
      {{"render", "missing.obj", "-o", "a.png", "--method", "peel-front:0"}, "--method"},
      {{"compare", "missing.obj", "-o", "cmp", "--methods", ","}, "--methods"},
      {{"compare", "missing.obj", "-o", "cmp", "--reference", "depth"}, "--reference"},
      {{"check", "missing.off", "--eye", "1,2,nan"}, "--eye"},
      {{"check", "missing.off", "--method", "bsp,sorted"}, "--method"},
      {{"check", "missing.lbsp"}, ".lbsp"},
      {{"order", "missing.lbsp", "--ortho", "0,0,0"}, "--ortho"},
      {{"export", "missing.lbsp", "-o", "out.stl"}, "out.stl"},
  };
  for (const auto& [args, mentions] : cases) {
    RunResult r = lucent(args);
    EXPECT_EQ(r.code, 1) << args[0] << " " << mentions << ": " << r.err;
    expect_error_line(r, mentions);
    EXPECT_TRUE(files_except({}).empty()) << args[0] << " " << mentions << " left " << files_except({})[0];
  }
}

TEST_F(Cli, MissingInputNamesTheFileAndWritesNothing) {
  struct Case {
    std::vector<std::string> args;
  } cases[] = {
      {{"build", "missing.off", "-o", "out.lbsp"}},
      {{"info", "missing.lbsp"}},
      {{"order", "missing.lbsp", "--eye", "0,0,5", "-o", "out.ply"}},
      {{"check", "missing.off", "--eye", "0,0,5"}},
      {{"export", "missing.lbsp", "-o", "out.ply"}},
  };
  for (const auto& c : cases) {
    RunResult r = lucent(c.args);
    EXPECT_EQ(r.code, 2) << c.args[0] << ": " << r.err;
    expect_error_line(r, "missing.");
    EXPECT_TRUE(files_except({}).empty()) << c.args[0] << " left " << files_except({})[0];
  }
}

TEST_F(Cli, MalformedMeshIsAnInputError) {
  const std::pair<const char*, const char*> bad[] = {
      {"garbage.off", "this is not a mesh\n"},
      {"short.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n"},
      {"range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"},
      {"nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"},
      {"empty.ply", ""},
  };
  for (const auto& [name, text] : bad) {
    write_text(dir_ / name, text);
    RunResult r = lucent({"build", name, "-o", "out.lbsp"});
    EXPECT_NE(r.code, 0) << name;
    EXPECT_EQ(r.code, 2) << name << ": " << r.err;
    expect_error_line(r, name);
    EXPECT_FALSE(fs::exists(dir_ / "out.lbsp")) << name;
    EXPECT_TRUE(files_except({name}).empty()) << name;
    fs::remove(dir_ / name);
  }
}

TEST_F(Cli, OutputFolderMissingIsAnIoError) {
  write_text(dir_ / "x.off", kCrossingOff);
  RunResult r = lucent({"build", "x.off", "-o", "no/such/folder/out.lbsp"});
  EXPECT_EQ(r.code, 4) << r.err;
  expect_error_line(r, "no/such/folder");
}

TEST_F(Cli, BuildTwiceIsByteIdentical) {
  nlohmann::json a = build("a.lbsp");
  nlohmann::json b = build("b.lbsp");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a["fragments"], b["fragments"]);
  EXPECT_GE(a["fragments"].get<long>(), a["input_triangles"].get<long>());
  std::string x = read_bytes(dir_ / "a.lbsp"), y = read_bytes(dir_ / "b.lbsp");
  EXPECT_FALSE(x.empty());
  EXPECT_TRUE(x == y) << "builds differ";
  EXPECT_TRUE(files_except({"a.lbsp", "b.lbsp"}).empty());
}

TEST_F(Cli, BuildPrintsItsStatistics) {
  RunResult r = lucent({"build", pinwheel(), "-o", "p.lbsp"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* key : {"input_triangles:", "dropped_degenerate:", "opaque_triangles:", "fragments:",
                          "growth:", "inherited_free_cuts:", "scoring_checked:", "depth:", "nodes:",
                          "build_seconds:", "phase_seconds: input "})
    EXPECT_NE(r.out.find(key), std::string::npos) << key << " missing in\n" << r.out;
}

TEST_F(Cli, OwnMeshFileBuildsAndOrders) {
  write_text(dir_ / "crossing.off", kCrossingOff);
  nlohmann::json s = build("c.lbsp", "crossing.off");
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s["input_triangles"], 2);
  EXPECT_GT(s["fragments"].get<long>(), 2) << "intersecting triangles must be split";
  RunResult r = lucent({"check", "crossing.off", "--eye", "0.3,0.2,5", "--eye", "3,1,-2", "--expect-zero"});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("violations: 0"), std::string::npos) << r.out;
}

TEST_F(Cli, TruncatedOrCorruptedLbspIsRejected) {
  ASSERT_FALSE(build("full.lbsp").empty());
  const std::string bytes = read_bytes(dir_ / "full.lbsp");
  ASSERT_GT(bytes.size(), 16u);
  std::vector<std::size_t> lengths = {0, 3, 4, 8, 16, bytes.size() / 3, bytes.size() / 2, bytes.size() - 1};
  for (std::size_t n : lengths) {
    write_text(dir_ / "cut.lbsp", bytes.substr(0, n));
    RunResult info = lucent({"info", "cut.lbsp"});
    EXPECT_EQ(info.code, 2) << "length " << n << ": " << info.out;
    expect_error_line(info, "cut.lbsp");
    RunResult order = lucent({"order", "cut.lbsp", "--eye", "0,0,5", "-o", "o.ply"});
    EXPECT_EQ(order.code, 2) << "length " << n;
    expect_error_line(order, "cut.lbsp");
    EXPECT_FALSE(fs::exists(dir_ / "o.ply"));
  }
  std::string flipped = bytes;
  flipped[flipped.size() / 2] = char(flipped[flipped.size() / 2] ^ 0x5a);
  write_text(dir_ / "flip.lbsp", flipped);
  RunResult r = lucent({"info", "flip.lbsp"});
  EXPECT_EQ(r.code, 2) << r.out;
  expect_error_line(r, "flip.lbsp");
  EXPECT_TRUE(files_except({"full.lbsp", "cut.lbsp", "flip.lbsp"}).empty());
}

// libOSMesa, and the LLVM it brings, is opened only when something is drawn (render/src/gl_context.cpp):
// `build` and `info` never load it, `render` does. The dynamic loader's own log (LD_DEBUG=files) names
// every library a run loads, linked or opened.
TEST_F(Cli, OnlyDrawingLoadsOSMesa) {
  ASSERT_FALSE(build("p.lbsp").empty());
  auto loads_osmesa = [&](const std::string& args) {
    const fs::path log = dir_ / ".loader";
    const std::string cmd = "cd " + quote(dir_.string()) + " && LD_DEBUG=files " + quote(exe_) + " " + args +
                            " >/dev/null 2>" + quote(log.string());
    EXPECT_EQ(std::system(cmd.c_str()), 0) << args;
    const std::string text = read_bytes(log);
    EXPECT_NE(text.find("file=libstdc++"), std::string::npos) << "no loader log for " << args;
    return text.find("libOSMesa") != std::string::npos;
  };
  EXPECT_FALSE(loads_osmesa("info p.lbsp"));
  EXPECT_FALSE(loads_osmesa("build " + quote(pinwheel()) + " -o q.lbsp"));
  EXPECT_TRUE(loads_osmesa("render p.lbsp --method bsp --size 16x16 -o p.png"));
}

// The phases follow one another: their times are the build's, split up.
TEST_F(Cli, BuildJsonReportsPhaseTimes) {
  nlohmann::json s = build("p.lbsp");
  ASSERT_FALSE(s.empty());
  double sum = 0;
  for (const char* phase : {"input", "planes", "tree", "tjunctions", "output"}) {
    ASSERT_TRUE(s["phase_seconds"][phase].is_number()) << phase << " missing in " << s.dump();
    const double t = s["phase_seconds"][phase].get<double>();
    EXPECT_GE(t, 0.0) << phase;
    sum += t;
  }
  EXPECT_GT(s["phase_seconds"]["tree"].get<double>(), 0.0);
  EXPECT_LE(sum, s["build_seconds"].get<double>() * (1 + 1e-9));
  EXPECT_GE(s["inherited_free_cuts_tried"].get<long>(), s["inherited_free_cuts"].get<long>());
  EXPECT_EQ(s["scoring_mismatches"].get<long>(), 0);
}

// --tries: the trial builds are a phase of their own, counted in build_seconds; the soup (100
// triangles) is one tried subtree, and one of its other two ways makes fewer vertices than the first
// (13 fewer: `lucent build gen:soup --json --tries 3`). Out of range is a usage error.
TEST_F(Cli, BuildTriesReportsTheTrials) {
  RunResult r = lucent({"build", "gen:soup", "-o", "s.lbsp", "--json", "--tries", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json s = nlohmann::json::parse(r.out);
  EXPECT_EQ(s["tries"].get<long>(), 3);
  EXPECT_EQ(s["tried_subtrees"].get<long>(), 1);
  EXPECT_GT(s["tried_vertices_saved"].get<long>(), 0);
  const double tries = s["phase_seconds"]["tries"].get<double>();
  EXPECT_GT(tries, 0.0);
  EXPECT_GT(s["build_seconds"].get<double>(), tries + s["phase_seconds"]["tree"].get<double>());
  RunResult bad = lucent({"build", "gen:soup", "-o", "t.lbsp", "--tries", "0"});
  EXPECT_EQ(bad.code, 1);
  expect_error_line(bad, "--tries");
  EXPECT_FALSE(fs::exists(dir_ / "t.lbsp"));
}

// The splitter options of `o`, spelt out as `lucent build` arguments.
std::vector<std::string> splitter_args(const lucent::BuildOptions& o) {
  auto text = [](double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
  };
  return {"--candidates",
          std::to_string(o.candidates),
          "--score-sample",
          std::to_string(o.score_sample),
          "--point-candidates",
          std::to_string(o.point_candidates),
          "--split-weight",
          text(o.split_weight),
          "--free-cut",
          text(o.free_cut),
          "--free-cut-inherit",
          std::to_string(o.free_cut_inherit),
          "--free-search",
          std::to_string(o.free_search),
          "--free-search-budget",
          std::to_string(o.free_search_budget),
          "--tries",
          std::to_string(o.tries)};
}

// --quality X builds what the library's preset, spelt out option by option, builds; `default` is the
// build without the option; a splitter option given with a preset wins wherever it stands.
TEST_F(Cli, QualityPresetsAreTheLibrarysAndGivenOptionsOverride) {
  const std::string input = "gen:soup:{\"n\":200,\"seed\":3}";
  auto built = [&](const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> args = {"build", input, "-o", name};
    args.insert(args.end(), extra.begin(), extra.end());
    RunResult r = lucent(args);
    EXPECT_EQ(r.code, 0) << r.err;
    return read_bytes(dir_ / name);
  };
  const std::string plain = built("plain.lbsp", {});
  ASSERT_FALSE(plain.empty());
  EXPECT_TRUE(built("default.lbsp", {"--quality", "default"}) == plain);
  for (lucent::Quality q : {lucent::Quality::Fast, lucent::Quality::Best}) {
    const std::string name = lucent::quality_name(q);
    const std::string preset = built(name + ".lbsp", {"--quality", name});
    EXPECT_FALSE(preset == plain) << name << " builds what default builds: the preset changed nothing";
    EXPECT_TRUE(built(name + "-spelt.lbsp", splitter_args(lucent::quality_preset(q))) == preset) << name;
  }
  // fast with best's point planes and tries, given before and after --quality.
  const lucent::BuildOptions best = lucent::quality_preset(lucent::Quality::Best);
  lucent::BuildOptions mixed = lucent::quality_preset(lucent::Quality::Fast);
  mixed.point_candidates = best.point_candidates;
  mixed.tries = best.tries;
  ASSERT_NE(splitter_args(mixed), splitter_args(lucent::quality_preset(lucent::Quality::Fast)));
  const std::vector<std::string> own = {"--point-candidates", std::to_string(mixed.point_candidates),
                                        "--tries", std::to_string(mixed.tries)};
  std::vector<std::string> before = own, after = {"--quality", "fast"};
  before.insert(before.end(), after.begin(), after.end());
  after.insert(after.end(), own.begin(), own.end());
  const std::string spelt = built("mixed-spelt.lbsp", splitter_args(mixed));
  EXPECT_TRUE(built("mixed-before.lbsp", before) == spelt);
  EXPECT_TRUE(built("mixed-after.lbsp", after) == spelt);

  RunResult bad = lucent({"build", input, "-o", "bad.lbsp", "--quality", "slow"});
  EXPECT_EQ(bad.code, 1);
  expect_error_line(bad, "--quality");
  EXPECT_FALSE(fs::exists(dir_ / "bad.lbsp"));
}

TEST_F(Cli, InfoShowsCountsAndJson) {
  nlohmann::json s = build("p.lbsp");
  ASSERT_FALSE(s.empty());
  RunResult r = lucent({"info", "p.lbsp", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["fragments"], s["fragments"]);
  EXPECT_EQ(j["build"]["input_triangles"], s["input_triangles"]);
  RunResult text = lucent({"info", "p.lbsp"});
  ASSERT_EQ(text.code, 0);
  for (const char* key : {"fragments:", "nodes:", "bounds_min:", "origin:", "build:", "objects:"})
    EXPECT_NE(text.out.find(key), std::string::npos) << key;
}

namespace {

struct Ply {
  std::size_t vertices = 0, faces = 0;
  std::vector<std::vector<std::string>> vertex_rows;
  std::vector<std::vector<long>> face_rows;
};

Ply parse_ascii_ply(const std::string& text) {
  Ply ply;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "ply");
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream words(line);
    std::string w, kind;
    std::size_t n = 0;
    words >> w;
    if (w == "format") {
      words >> kind;
      EXPECT_EQ(kind, "ascii");
    }
    if (w == "element" && (words >> kind >> n)) (kind == "vertex" ? ply.vertices : ply.faces) = n;
  }
  for (std::size_t v = 0; v < ply.vertices && std::getline(in, line); ++v) {
    std::istringstream words(line);
    std::vector<std::string> row;
    for (std::string w; words >> w;) row.push_back(w);
    ply.vertex_rows.push_back(row);
  }
  for (std::size_t f = 0; f < ply.faces && std::getline(in, line); ++f) {
    std::istringstream words(line);
    std::vector<long> row;
    for (long x; words >> x;) row.push_back(x);
    ply.face_rows.push_back(row);
  }
  return ply;
}

}  // namespace

TEST_F(Cli, OrderWritesEveryFragmentAtDoublePrecision) {
  nlohmann::json s = build("p.lbsp");
  ASSERT_FALSE(s.empty());
  RunResult info = lucent({"info", "p.lbsp", "--json"});
  ASSERT_EQ(info.code, 0);
  nlohmann::json j = nlohmann::json::parse(info.out);

  for (const char* method : {"bsp", "unsorted", "object", "triangle"}) {
    RunResult r = lucent({"order", "p.lbsp", "--eye", "0.25,7,0.5", "--method", method, "-o", "o.ply"});
    ASSERT_EQ(r.code, 0) << method << ": " << r.err;
    Ply ply = parse_ascii_ply(read_bytes(dir_ / "o.ply"));
    EXPECT_EQ(ply.faces, s["fragments"].get<std::size_t>()) << method;
    ASSERT_EQ(ply.face_rows.size(), ply.faces);
    ASSERT_EQ(ply.vertex_rows.size(), ply.vertices);
    for (const auto& row : ply.vertex_rows) {
      ASSERT_GE(row.size(), 3u);
      for (int k = 0; k < 3; ++k) {
        char* end = nullptr;
        double x = std::strtod(row[k].c_str(), &end);
        EXPECT_EQ(*end, '\0') << row[k];
        EXPECT_TRUE(std::isfinite(x));
        EXPECT_GE(x, j["bounds_min"][k].get<double>() - 1e-6);
        EXPECT_LE(x, j["bounds_max"][k].get<double>() + 1e-6);
        char again[64];
        std::snprintf(again, sizeof again, "%.17g", x);
        EXPECT_EQ(std::strtod(again, nullptr), x) << "does not round-trip: " << row[k];
      }
    }
    for (const auto& f : ply.face_rows) {
      ASSERT_GE(f.size(), 4u);
      EXPECT_EQ(f[0], 3);
      for (int k = 1; k <= 3; ++k) EXPECT_LT(std::size_t(f[k]), ply.vertices);
    }
  }
  for (const char* out : {"o.off", "o.obj"}) {
    RunResult r = lucent({"order", "p.lbsp", "--ortho", "0,-1,0", "-o", out});
    EXPECT_EQ(r.code, 0) << out << ": " << r.err;
    EXPECT_TRUE(fs::exists(dir_ / out));
  }
  RunResult timed = lucent({"order", "p.lbsp", "--eye", "0,7,0", "--repeat", "5"});
  EXPECT_EQ(timed.code, 0) << timed.err;
  EXPECT_NE(timed.out.find("order_ms_median: "), std::string::npos) << timed.out;
  EXPECT_EQ(lucent({"order", "p.lbsp", "--eye", "0,7,0", "-o", "o.stl"}).code, 1);
}

TEST_F(Cli, ExportWritesAllTriangles) {
  nlohmann::json s = build("p.lbsp");
  ASSERT_FALSE(s.empty());
  RunResult r = lucent({"export", "p.lbsp", "-o", "split.ply"});
  ASSERT_EQ(r.code, 0) << r.err;
  Ply ply = parse_ascii_ply(read_bytes(dir_ / "split.ply"));
  EXPECT_EQ(ply.faces, s["fragments"].get<std::size_t>() + s["opaque_triangles"].get<std::size_t>());
}

namespace {
long violations_in(const std::string& out) {
  auto at = out.rfind("violations: ");
  if (at == std::string::npos) return -1;
  return std::atol(out.c_str() + at + 12);
}
}  // namespace

TEST_F(Cli, CheckPinwheelBspIsExactTriangleSortIsNot) {
  // From above along either axis a pinwheel's plane may face: the cyclic overlap defeats any sort.
  const std::vector<std::string> eyes = {"--eye",        "0.01,0.02,10", "--eye",
                                         "0.02,10,0.01", "--eye",        "-0.1,-0.2,8"};
  std::vector<std::string> bsp = {"check", pinwheel(), "--method", "bsp", "--expect-zero"};
  bsp.insert(bsp.end(), eyes.begin(), eyes.end());
  RunResult r = lucent(bsp);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(violations_in(r.out), 0) << r.out;

  std::vector<std::string> tri = {"check", pinwheel(), "--method", "triangle"};
  tri.insert(tri.end(), eyes.begin(), eyes.end());
  RunResult t = lucent(tri);
  EXPECT_EQ(t.code, 0) << t.err;
  EXPECT_GT(violations_in(t.out), 0) << t.out;

  tri.push_back("--expect-zero");
  RunResult z = lucent(tri);
  EXPECT_EQ(z.code, 5) << z.out;
  expect_error_line(z, "violations");
}

TEST_F(Cli, KernelOptionIsRecordedAndChecked) {
  for (const char* kernel : {"exact", "filtered", "double"}) {
    RunResult r =
        lucent({"build", pinwheel(), "-o", std::string(kernel) + ".lbsp", "--kernel", kernel, "--json"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["kernel"], kernel);
    RunResult info = lucent({"info", std::string(kernel) + ".lbsp", "--json"});
    ASSERT_EQ(info.code, 0) << info.err;
    EXPECT_EQ(nlohmann::json::parse(info.out)["build"]["kernel"], kernel) << info.out;
  }
  // An absolute epsilon is recorded as given; the relative default is scaled by the bounds.
  RunResult abs = lucent({"build", pinwheel(), "-o", "abs.lbsp", "--kernel", "double", "--epsilon", "0.125",
                          "--epsilon-absolute"});
  ASSERT_EQ(abs.code, 0) << abs.err;
  RunResult info = lucent({"info", "abs.lbsp", "--json"});
  EXPECT_EQ(nlohmann::json::parse(info.out)["build"]["epsilon"], 0.125) << info.out;

  RunResult bad = lucent({"build", pinwheel(), "-o", "x.lbsp", "--kernel", "float"});
  EXPECT_EQ(bad.code, 1) << bad.err;
  EXPECT_NE(bad.err.find("--kernel"), std::string::npos) << bad.err;
  RunResult neg = lucent({"build", pinwheel(), "-o", "x.lbsp", "--kernel", "double", "--epsilon", "-1"});
  EXPECT_EQ(neg.code, 1) << neg.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "x.lbsp"));

  RunResult check = lucent({"check", pinwheel(), "--kernel", "filtered", "--eye", "0.01,0.02,10"});
  EXPECT_EQ(check.code, 0) << check.err;
  EXPECT_EQ(violations_in(check.out), 0) << check.out;
}

// An option the chosen kernel would ignore is a usage error naming it, and nothing is written; the
// same options with the kernel that reads them build.
TEST_F(Cli, OptionsTheKernelIgnoresAreRefused) {
  // The extra arguments, and the option the error must name.
  const std::vector<std::pair<std::vector<std::string>, std::string>> refused = {
      {{"--kernel", "double", "--tries", "4"}, "--tries"},
      {{"--kernel", "filtered", "--free-cut", "800"}, "--free-cut"},
      {{"--kernel", "double", "--point-candidates", "8"}, "--point-candidates"},
      {{"--epsilon", "1e-6"}, "--epsilon"},
      {{"--kernel", "filtered", "--epsilon-absolute"}, "--epsilon-absolute"}};
  for (const auto& [extra, option] : refused) {
    std::vector<std::string> args = {"build", pinwheel(), "-o", "ignored.lbsp"};
    args.insert(args.end(), extra.begin(), extra.end());
    RunResult r = lucent(args);
    EXPECT_EQ(r.code, 1) << r.err;
    expect_error_line(r, option);
    EXPECT_FALSE(std::filesystem::exists(dir_ / "ignored.lbsp"));
  }
  RunResult check = lucent({"check", pinwheel(), "--kernel", "filtered", "--free-search", "2"});
  EXPECT_EQ(check.code, 1) << check.err;
  expect_error_line(check, "--free-search");
  EXPECT_EQ(lucent({"build", pinwheel(), "-o", "t.lbsp", "--tries", "2", "--free-cut", "800"}).code, 0);
  EXPECT_EQ(lucent({"build", pinwheel(), "-o", "d.lbsp", "--kernel", "double", "--epsilon", "1e-6"}).code, 0);
}

TEST_F(Cli, CompareWritesPicturesAndMetrics) {
  RunResult r = lucent({"compare", pinwheel(), "--methods", "bsp,triangle", "--size", "64x64", "-o", "cmp"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"peel.png", "bsp.png", "triangle.png", "diff-bsp.png", "sheet.png", "metrics.json"})
    EXPECT_TRUE(fs::exists(dir_ / "cmp" / f)) << f;
  nlohmann::json m = nlohmann::json::parse(read_bytes(dir_ / "cmp/metrics.json"));
  EXPECT_EQ(m["reference"], "peel");
  EXPECT_EQ(m["size"][0], 64);
  bool saw_bsp = false;
  for (const auto& row : m["methods"]) {
    if (row["name"] != "bsp") continue;
    saw_bsp = true;
    EXPECT_LE(row["max_abs"].get<int>(), 2);
  }
  EXPECT_TRUE(saw_bsp);

  RunResult one = lucent({"render", pinwheel(), "--method", "bsp", "--size", "32x32", "-o", "one.png"});
  EXPECT_EQ(one.code, 0) << one.err;
  EXPECT_TRUE(fs::exists(dir_ / "one.png"));
  EXPECT_EQ(lucent({"render", pinwheel(), "--method", "nope", "-o", "x.png"}).code, 1);
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
}

TEST_F(Cli, CompareReportsTheSplitBudget) {
  // The build's own statistics against what compare reads back from the model's unresolved nodes.
  const nlohmann::json built = [&] {
    RunResult b = lucent({"build", pinwheel(), "-o", "budget.lbsp", "--max-growth", "1", "--json"});
    EXPECT_EQ(b.code, 0) << b.err;
    return nlohmann::json::parse(b.code == 0 ? b.out : "{}");
  }();
  ASSERT_GT(built.value("unresolved_triangles", 0), 0);
  for (const std::vector<std::string>& input :
       {std::vector<std::string>{pinwheel(), "--max-growth", "1"}, std::vector<std::string>{"budget.lbsp"}}) {
    std::vector<std::string> args{"compare"};
    args.insert(args.end(), input.begin(), input.end());
    for (const char* a : {"--methods", "bsp", "--size", "32x32", "-o", "cmp"}) args.push_back(a);
    RunResult r = lucent(args);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("bsp: growth"), std::string::npos) << r.out;
    nlohmann::json m = nlohmann::json::parse(read_bytes(dir_ / "cmp/metrics.json"));
    const nlohmann::json& bsp = m["methods"][1];
    ASSERT_EQ(bsp["name"], "bsp");
    EXPECT_EQ(bsp["unresolved_triangles"], built["unresolved_triangles"]);
    EXPECT_EQ(bsp["unresolved_nodes"], built["unresolved_nodes"]);
    EXPECT_NEAR(bsp["growth"].get<double>(), built["growth"].get<double>(), 1e-9);
  }
  // Without a budget the row has no such keys.
  RunResult plain = lucent({"compare", pinwheel(), "--methods", "bsp", "--size", "32x32", "-o", "plain"});
  ASSERT_EQ(plain.code, 0) << plain.err;
  nlohmann::json m = nlohmann::json::parse(read_bytes(dir_ / "plain/metrics.json"));
  EXPECT_FALSE(m["methods"][1].contains("growth"));
}

TEST_F(Cli, FarFromOriginKeepsPrecision) {
  // The crossing triangles moved to about 1e6: floats alone would be off by about 0.03 there.
  const double offset[3] = {1e6 + 0.1, -2e6 + 0.3, 3e6 + 0.7};
  const double local[6][3] = {{-1, 0, -1}, {1, 0, -1}, {0, 0, 1}, {-1, -1, 0}, {1, -1, 0}, {0, 1, 0}};
  std::string off = "OFF\n6 2 0\n";
  char line[128];
  for (const auto& p : local) {
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", p[0] + offset[0], p[1] + offset[1],
                  p[2] + offset[2]);
    off += line;
  }
  off += "3 0 1 2\n3 3 4 5\n";
  write_text(dir_ / "far.off", off);
  ASSERT_FALSE(build("far.lbsp", "far.off").empty());
  RunResult r = lucent({"order", "far.lbsp", "--eye", "1000000.3,-1999999.5,3000005", "-o", "far.ply"});
  ASSERT_EQ(r.code, 0) << r.err;
  Ply ply = parse_ascii_ply(read_bytes(dir_ / "far.ply"));
  for (const auto& p : local) {
    double best = 1e30;
    for (const auto& row : ply.vertex_rows) {
      double d = 0;
      for (int k = 0; k < 3; ++k)
        d = std::max(d, std::fabs(std::strtod(row[k].c_str(), nullptr) - (p[k] + offset[k])));
      best = std::min(best, d);
    }
    EXPECT_LT(best, 1e-6) << "input vertex lost precision";
  }
}
