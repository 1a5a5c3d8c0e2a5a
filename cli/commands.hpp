// cli/commands.hpp — the `lucent` commands, one function per command, free of CLI11.
//
// main.cpp parses the command line (CLI11 lives there only, it is slow to compile) into the option
// structs below and calls the command. Commands throw; main maps the exception type to one line on
// stderr and an exit code (see ExitCode).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "lucent/build.hpp"

namespace lucent::cli {

/// Exit codes of `lucent`, documented in README "CLI".
enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 1,       ///< bad command line
  kExitInput = 2,       ///< unreadable or invalid input file (scene, mesh, .lbsp)
  kExitBuild = 3,       ///< the build or render could not finish
  kExitIo = 4,          ///< an output could not be written
  kExitViolations = 5,  ///< `check --expect-zero` found order violations
};

/// An error the CLI reports with a given exit code. Library errors are mapped in main.cpp.
class CliError : public std::runtime_error {
 public:
  CliError(int code, const std::string& message) : std::runtime_error(message), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

/// "X,Y,Z" -> vector; throws CliError(kExitUsage) naming `what` on anything else.
glm::dvec3 parse_vec3(const std::string& text, const std::string& what);

/// The builder's arithmetic (`--kernel`, `--epsilon`, `--epsilon-absolute`), shared by build and check.
struct KernelArgs {
  std::string kernel = "exact";
  double epsilon = 1e-5;
  bool epsilon_absolute = false;
};

/// The splitter's sampling and score (`--candidates`, `--point-candidates`, `--score-sample`,
/// `--split-weight`, `--free-cut`, `--free-cut-inherit`, `--free-search`, `--free-search-budget`, `--tries`,
/// `--seed`),
/// shared by every command that builds.
struct SplitterArgs {
  uint32_t candidates = lucent::BuildOptions{}.candidates;
  uint32_t point_candidates = lucent::BuildOptions{}.point_candidates;
  uint32_t score_sample = lucent::BuildOptions{}.score_sample;
  double split_weight = lucent::BuildOptions{}.split_weight;
  double free_cut = lucent::BuildOptions{}.free_cut;
  uint32_t free_cut_inherit = lucent::BuildOptions{}.free_cut_inherit;
  uint32_t free_search = lucent::BuildOptions{}.free_search;
  uint32_t free_search_budget = lucent::BuildOptions{}.free_search_budget;
  uint32_t tries = lucent::BuildOptions{}.tries;
  uint64_t seed = lucent::BuildOptions{}.seed;
};

struct BuildCommand {
  std::string input;
  std::string output;
  SplitterArgs splitter;
  uint32_t threads = 0;
  uint64_t max_fragments = 0;
  uint64_t max_memory_mb = 0;
  KernelArgs arithmetic;
  bool json = false;
};

struct InfoCommand {
  std::string input;
  bool json = false;
};

struct OrderCommand {
  std::string input;
  std::string output;  ///< may be empty: order (and time) only
  std::string eye;     ///< "X,Y,Z", or empty when ortho is given
  std::string ortho;   ///< "DX,DY,DZ"
  std::string method = "bsp";
  uint32_t repeat = 0;
};

struct CheckCommand {
  std::string input;
  std::vector<std::string> eyes;  ///< empty: the scene's cameras, or default_cameras(bounds)
  std::string method = "bsp";
  SplitterArgs splitter;
  KernelArgs arithmetic;
  bool expect_zero = false;
};

struct ExportCommand {
  std::string input;
  std::string output;
};

/// Camera and picture options shared by `render` and `compare`.
struct ViewOptions {
  int camera = 0;      ///< index into the scene's cameras (or the default cameras)
  std::string eye;     ///< "X,Y,Z": replaces the camera's eye (and target, default the bounds' centre)
  std::string target;  ///< "X,Y,Z"
  std::string up;      ///< "X,Y,Z"; empty = the camera's (+Y for --eye)
  double fov = 0.0;    ///< vertical degrees; 0 = the camera's (45 for --eye)
  bool ortho = false;
  std::string size = "256x256";
  std::string shading = "flat";
  std::string blend;  ///< empty = each object's own mode
  std::string background = "0,0,0,1";
  std::string color_by = "part";
  SplitterArgs splitter;
  int max_layers = 64;  ///< cap of "peel"
};

struct RenderCommand {
  std::string input;
  std::string output;
  std::string method = "bsp";
  ViewOptions view;
};

struct CompareCommand {
  std::string input;
  std::string output_dir;
  std::string methods;  ///< comma list; empty = every method
  std::string reference = "peel";
  int runs = 3;  ///< timed draws per method; the fastest is reported
  ViewOptions view;
};

/// Copies the splitter's sampling into the build options.
void apply_splitter(const SplitterArgs& args, lucent::BuildOptions& options);

int run_build(const BuildCommand& command);
int run_info(const InfoCommand& command);
int run_order(const OrderCommand& command);
int run_check(const CheckCommand& command);
int run_export(const ExportCommand& command);
int run_render(const RenderCommand& command);
int run_compare(const CompareCommand& command);

}  // namespace lucent::cli
