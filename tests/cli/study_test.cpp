// End-to-end tests of `lucent study`: the rows it writes (one per scene x camera x method x budget, the
// cameras counted from the scene files), the exact BSP against the ray cast (no pixel off by more than
// 2) while the unsorted draw of the cyclic pinwheel is off, the per-scene tables, the Pareto front and
// the means recomputed here from study.csv, bad inputs (an error naming the problem, nothing written),
// and scripts/study-plot on the output.
#include <gtest/gtest.h>

#include "cli_fixture.hpp"
#include "support/data.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

using lucent::test::quote;
using lucent::test::read_bytes;

using Table = std::vector<std::map<std::string, std::string>>;

// A CSV without quoted fields (the test's scene names have no commas): rows by column name.
Table read_csv(const fs::path& path, std::string* header = nullptr) {
  std::istringstream in(read_bytes(path));
  std::string line;
  std::getline(in, line);
  if (header) *header = line;
  std::vector<std::string> names;
  std::stringstream h(line);
  for (std::string f; std::getline(h, f, ',');) names.push_back(f);
  Table rows;
  while (std::getline(in, line)) {
    std::map<std::string, std::string> row;
    std::vector<std::string> fields;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      fields.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    EXPECT_EQ(fields.size(), names.size()) << line;
    for (std::size_t i = 0; i < names.size() && i < fields.size(); ++i) row[names[i]] = fields[i];
    rows.push_back(row);
  }
  return rows;
}

double num(const std::map<std::string, std::string>& row, const std::string& key) {
  return std::strtod(row.at(key).c_str(), nullptr);
}

class Study : public lucent::test::LucentExeTest {
 protected:
  int run(const std::string& args, std::string* err = nullptr) {
    const std::string cmd = "cd " + quote(dir_.string()) + " && " + args + " >.stdout 2>.stderr";
    const int status = std::system(cmd.c_str());
    if (err) *err = read_bytes(dir_ / ".stderr");
    fs::remove(dir_ / ".stdout");
    fs::remove(dir_ / ".stderr");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  int lucent(const std::string& args, std::string* err = nullptr) {
    return run(quote(exe_) + " " + args, err);
  }

  static std::size_t scene_cameras(const std::string& path) {
    return nlohmann::json::parse(read_bytes(path))["cameras"].size();
  }
};

const char* kHeader =
    "scene,camera,method,parameter,precompute_s,order_ms,draw_ms,frame_ms,passes,fragments,gpu_bytes,"
    "max_error,rmse,off2_share,off8_share,growth,unresolved_triangles";

TEST_F(Study, RowsErrorsTablesAndFront) {
  const std::string pinwheel = lucent::test::data_path("scenes/pinwheel.json");
  const std::string crossing = lucent::test::data_path("scenes/crossing.json");
  std::string err;
  ASSERT_EQ(lucent("study " + quote(pinwheel) + " " + quote(crossing) +
                       " --methods bsp,unsorted --budgets none,1 --orbit 2 --size 48x48 --runs 1 -o out",
                   &err),
            0)
      << err;
  EXPECT_NE(err.find("study: scene 1/2 pinwheel.json camera 1/"), std::string::npos) << err;
  EXPECT_NE(err.find("study: scene 2/2 crossing.json"), std::string::npos) << err;

  std::string header;
  const Table rows = read_csv(dir_ / "out/study.csv", &header);
  EXPECT_EQ(header, kHeader);
  // bsp twice (none, 1) and unsorted once, from every camera of the file and the two on the orbit.
  const std::size_t cameras = scene_cameras(pinwheel) + 2 + scene_cameras(crossing) + 2;
  EXPECT_EQ(rows.size(), cameras * 3);

  double unsorted_pinwheel_worst = 0.0;
  std::map<std::string, std::set<std::string>> cameras_of;
  for (const auto& r : rows) {
    cameras_of[r.at("scene")].insert(r.at("camera"));
    if (r.at("method") == "bsp" && r.at("parameter") == "none") {
      EXPECT_LE(num(r, "off2_share"), 0.001) << r.at("scene") << " " << r.at("camera");
      EXPECT_EQ(num(r, "unresolved_triangles"), 0.0);
      EXPECT_GT(num(r, "precompute_s"), 0.0);
    }
    if (r.at("method") == "bsp" && r.at("parameter") == "1") {
      EXPECT_EQ(num(r, "growth"), 1.0);
    }
    if (r.at("method") == "unsorted" && r.at("scene") == "pinwheel.json")
      unsorted_pinwheel_worst = std::max(unsorted_pinwheel_worst, num(r, "off2_share"));
    EXPECT_NEAR(num(r, "frame_ms"), num(r, "order_ms") + num(r, "draw_ms"), 1e-3);
    EXPECT_GT(num(r, "gpu_bytes"), 0.0);
  }
  EXPECT_GT(unsorted_pinwheel_worst, 0.001) << "the unsorted pinwheel should be visibly wrong somewhere";
  EXPECT_EQ(cameras_of["pinwheel.json"].size(), scene_cameras(pinwheel) + 2);
  EXPECT_EQ(cameras_of["crossing.json"].size(), scene_cameras(crossing) + 2);

  // One table per scene.
  const std::string md = read_bytes(dir_ / "out/study.md");
  std::size_t sections = 0;
  for (std::size_t at = md.find("\n## "); at != std::string::npos; at = md.find("\n## ", at + 1)) ++sections;
  EXPECT_EQ(sections, 2u);
  EXPECT_NE(md.find("## pinwheel.json"), std::string::npos);
  EXPECT_NE(md.find("## crossing.json"), std::string::npos);

  // pareto.csv: the means of study.csv (geometric for frame ms), and on_front exactly for the points nothing
  // dominates.
  const Table pareto = read_csv(dir_ / "out/pareto.csv");
  ASSERT_EQ(pareto.size(), 3u);
  for (const auto& p : pareto) {
    double frame = 0.0, off2 = 0.0;
    int n = 0;
    for (const auto& r : rows)
      if (r.at("method") == p.at("method") && r.at("parameter") == p.at("parameter")) {
        frame += std::log(num(r, "frame_ms"));
        off2 += num(r, "off2_share");
        ++n;
      }
    ASSERT_GT(n, 0);
    EXPECT_NEAR(num(p, "frame_ms"), std::exp(frame / n), 1e-3 * (1.0 + std::exp(frame / n)));
    EXPECT_NEAR(num(p, "off2_share"), off2 / n, 1e-5);
    bool dominated = false;
    for (const auto& q : pareto) {
      const double qf = num(q, "frame_ms"), qe = num(q, "off2_share");
      const double pf = num(p, "frame_ms"), pe = num(p, "off2_share");
      dominated = dominated || (qf <= pf && qe <= pe && (qf < pf || qe < pe));
    }
    EXPECT_EQ(p.at("on_front"), dominated ? "0" : "1") << p.at("method") << " " << p.at("parameter");
  }
  EXPECT_EQ(read_csv(dir_ / "out/budget.csv").size(), 4u);  // two scenes x two budgets

  // The plots, when gnuplot is installed (scripts/setup installs it).
  if (run("command -v gnuplot") != 0) GTEST_SKIP() << "gnuplot not installed: scripts/study-plot not tested";
  const std::string plot = std::string(LUCENT_SOURCE_DIR) + "/scripts/study-plot";
  ASSERT_EQ(run(quote(plot) + " out/study.csv plots", &err), 0) << err;
  for (const char* png : {"pareto.png", "budget.png"}) {
    const std::string bytes = read_bytes(dir_ / "plots" / png);
    ASSERT_GT(bytes.size(), 8u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
  }
  EXPECT_NE(run(quote(plot) + " missing/study.csv plots2", &err), 0);
  EXPECT_NE(err.find("missing/study.csv"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "plots2"));
}

TEST_F(Study, BadInputsWriteNothing) {
  const std::string pinwheel = quote(lucent::test::data_path("scenes/pinwheel.json"));
  const std::string tiny = " --methods bsp,unsorted --orbit 1 --size 16x16 --runs 1 -o out";
  struct Case {
    std::string args;
    int code;
    std::string mentions;
  };
  std::ofstream(dir_ / "file") << "x";
  const std::vector<Case> cases = {
      {pinwheel + " missing.off" + tiny, 2, "missing.off"},
      {pinwheel + tiny + " --budgets none,0.5", 1, "--budgets"},
      {pinwheel + tiny + " --budgets ,", 1, "--budgets"},
      {pinwheel + tiny + " --budgets none,2x", 1, "2x"},
      {pinwheel + tiny + " --methods bsp,nope", 1, "nope"},
      {"model.lbsp" + tiny, 1, ".lbsp"},
      {pinwheel + tiny + " --tries 2 --budgets none,1.5", 1, "--tries"},
      {pinwheel + tiny + " --orbit -1", 1, "--orbit"},
  };
  for (const Case& c : cases) {
    std::string err;
    EXPECT_EQ(lucent("study " + c.args, &err), c.code) << c.args << ": " << err;
    EXPECT_EQ(err.rfind("lucent: ", 0), 0u) << err;
    EXPECT_NE(err.find(c.mentions), std::string::npos) << c.args << ": " << err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << c.args;
  }
  std::string err;
  EXPECT_EQ(lucent("study " + pinwheel + " --methods unsorted --orbit 1 --size 16x16 -o file", &err), 4)
      << err;
  EXPECT_NE(err.find("file"), std::string::npos) << err;
  EXPECT_EQ(read_bytes(dir_ / "file"), "x");
  // --orbit 0 keeps only the scene's cameras.
  ASSERT_EQ(lucent("study " + pinwheel + " --methods unsorted --orbit 0 --size 16x16 -o out", &err), 0)
      << err;
  EXPECT_EQ(read_csv(dir_ / "out/study.csv").size(),
            scene_cameras(lucent::test::data_path("scenes/pinwheel.json")));
}

}  // namespace
