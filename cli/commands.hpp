// cli/commands.hpp — the `lucent` commands, one function per command, free of CLI11.
//
// options.cpp parses the command line (CLI11 lives there only, it is slow to compile) into one of the
// argument structs below, complete and checked: every option is already converted into the library's
// own option structs (BuildOptions, LoadOptions, RenderSettings, CompareOptions) or into vectors and
// enums. main.cpp runs the command. Commands throw; main maps the exception type to one line on stderr
// and an exit code (see ExitCode).
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <glm/glm.hpp>

#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/render.hpp"
#include "lucent/runtime.hpp"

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

/// An INPUT argument that may be a scene or mesh: the path (or gen:NAME[:JSON]) and how to load it.
struct InputArgs {
  std::string path;
  LoadOptions load;  ///< --color-by (render, compare); build and check load with the defaults
};

struct BuildCommand {
  InputArgs input;
  std::string output;
  BuildOptions options;  ///< splitter, kernel, --threads, --max-fragments, --max-memory-mb
  bool json = false;
};

struct InfoCommand {
  std::string input;
  bool json = false;
};

struct OrderCommand {
  std::string input;
  std::string output;      ///< may be empty: order (and time) only
  View view;               ///< --eye (perspective) or --ortho (orthographic)
  std::string view_label;  ///< "eye X,Y,Z" or "ortho DX,DY,DZ" as given, for the output's header
  OrderMethod method = OrderMethod::Bsp;
  uint32_t repeat = 0;
};

struct CheckCommand {
  InputArgs input;
  std::vector<glm::dvec3> eyes;  ///< empty: the scene's cameras, or default_cameras(bounds)
  std::vector<OrderMethod> methods{OrderMethod::Bsp};
  BuildOptions options;  ///< splitter and kernel
  bool expect_zero = false;
};

struct ExportCommand {
  std::string input;
  std::string output;
};

/// The camera of `render` and `compare`: one of the scene's, with the options given replacing its parts.
struct CameraArgs {
  int camera = 0;                 ///< index into the scene's cameras (or the default cameras)
  std::optional<glm::dvec3> eye;  ///< replaces the camera (target: --target, or the bounds' centre)
  std::optional<glm::dvec3> target;
  std::optional<glm::dvec3> up;  ///< none: the camera's (+Y for --eye)
  std::optional<double> fov;     ///< vertical degrees; none: the camera's (45 for --eye)
  bool ortho = false;
};

struct RenderCommand {
  InputArgs input;
  std::string output;
  std::string method = "bsp";  ///< a name check_method_name accepts
  CameraArgs camera;
  RenderSettings settings;
  BuildOptions build;                            ///< the splitter of the in-memory build (exact kernel)
  int max_layers = CompareOptions{}.max_layers;  ///< cap of "peel"
};

struct CompareCommand {
  InputArgs input;
  CameraArgs camera;
  CompareOptions options;  ///< methods, reference, settings, max_layers, timed_runs, out_dir; not camera
  BuildOptions build;      ///< the splitter of the in-memory build (exact kernel)
};

/// `lucent study`: every method from every camera of every scene against the ray-cast reference, the
/// BSP-based methods once per split budget.
struct StudyCommand {
  std::vector<std::string> scenes;  ///< scenes, meshes or gen:NAME; not .lbsp (the study builds)
  LoadOptions load;                 ///< --color-by, --strict (mirrors are never drawn: most methods cannot)
  std::string out_dir;
  std::vector<std::string> methods{"bsp",          "unsorted",  "object",  "triangle", "peel",
                                   "peel-front:4", "peel-dual", "abuffer", "wboit"};
  std::vector<double> budgets{0.0, 4.0, 2.0, 1.5, 1.25, 1.0};  ///< BuildOptions::max_growth each; 0: none
  int orbit = 4;              ///< cameras on a circle around the bounds, besides the scene's own
  int reference_samples = 1;  ///< raycast:N, N x N samples per pixel
  int runs = 3;               ///< timed draws per method after a warm-up; the fastest is reported
  RenderSettings settings;    ///< size (128x128 by default, set where the option is declared), shading
  BuildOptions build;         ///< the splitter of the in-memory builds (exact kernel)
  int max_layers = CompareOptions{}.max_layers;  ///< cap of "peel"
};

using Command = std::variant<BuildCommand, InfoCommand, OrderCommand, CheckCommand, ExportCommand,
                             RenderCommand, CompareCommand, StudyCommand>;

int run(const BuildCommand& command);
int run(const InfoCommand& command);
int run(const OrderCommand& command);
int run(const CheckCommand& command);
int run(const ExportCommand& command);
int run(const RenderCommand& command);
int run(const CompareCommand& command);
int run(const StudyCommand& command);

}  // namespace lucent::cli
