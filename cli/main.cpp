// cli/main.cpp — the `lucent` command line. The only file that includes CLI11 (slow to compile):
// it parses arguments into the option structs of commands.hpp, runs the command, and maps every error
// to one line `lucent: <message>` on stderr and an exit code (1 usage, 2 input, 3 build or render,
// 4 output, 5 `check --expect-zero` found violations).
#include <cstdio>
#include <exception>
#include <functional>
#include <new>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/render.hpp"
#include "lucent/runtime.hpp"

#ifndef LUCENT_VERSION
#define LUCENT_VERSION "unknown"
#endif

namespace {

using namespace lucent::cli;

int fail(int code, std::string message) {
  for (char& ch : message)
    if (ch == '\n' || ch == '\r') ch = ' ';
  std::fflush(stdout);
  std::fprintf(stderr, "lucent: %s\n", message.c_str());
  return code;
}

const char* kInputHelp =
    "scene (.json), mesh (.obj .ply .off .stl; all translucent) or gen:NAME[:JSON] "
    "(pinwheel, crossing, nested-shells, soup, stack)";

void add_splitter_options(CLI::App* sub, SplitterArgs& s) {
  sub->add_option("--candidates", s.candidates, "BSP splitter: support planes sampled per node")
      ->capture_default_str();
  sub->add_option("--point-candidates", s.point_candidates,
                  "BSP splitter (exact kernel): planes through a fragment's edge or diagonal and another "
                  "input point, drawn per node")
      ->capture_default_str();
  sub->add_option("--score-sample", s.score_sample, "BSP splitter: fragments each candidate is scored on")
      ->capture_default_str();
  sub->add_option(
         "--split-weight", s.split_weight,
         "BSP splitter: score = weight x spanning + |front - back| (- 4 x on the plane, exact kernel)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--free-cut", s.free_cut,
                  "BSP splitter (exact kernel): score bonus of a plane that splits no sampled fragment "
                  "(lower growth, deeper tree, slower build; 0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--free-cut-inherit", s.free_cut_inherit,
                  "BSP splitter (exact kernel): a node's other free cuts handed to its children, which take "
                  "the first still free without scoring (faster build; 0: every node scores)")
      ->capture_default_str();
  sub->add_option("--free-search", s.free_search,
                  "BSP splitter (exact kernel): up to this many support planes that split no fragment of the "
                  "node (every fragment tested) join the candidates (lower growth; 0: off)")
      ->capture_default_str();
  sub->add_option(
         "--free-search-budget", s.free_search_budget,
         "BSP splitter (exact kernel): the free-plane search's fragment tests per fragment of a node")
      ->capture_default_str();
  sub->add_option(
         "--tries", s.tries,
         "BSP splitter (exact kernel): build each subtree of fewer than 256 fragments this many ways "
         "and keep the one that makes the fewest vertices (lower growth; each way costs a third to a "
         "half of a build; 1: one way)")
      ->check(CLI::Range(1u, 64u))
      ->capture_default_str();
  sub->add_option("--seed", s.seed, "BSP splitter: seed of the deterministic sampling")
      ->capture_default_str();
}

void add_kernel_options(CLI::App* sub, KernelArgs& k) {
  sub->add_option("--kernel", k.kernel,
                  "arithmetic: exact (plane-defined vertices, always correct), filtered (exact predicates on "
                  "rounded split points) or double (tolerance --epsilon); see docs/robustness.md")
      ->check(CLI::IsMember({"exact", "filtered", "double"}))
      ->capture_default_str();
  sub->add_option("--epsilon", k.epsilon,
                  "double kernel: on-plane tolerance, relative to the input's bounding-box diagonal")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_flag("--epsilon-absolute", k.epsilon_absolute, "double kernel: --epsilon is in scene units");
}

// An option that the chosen kernel would ignore is refused, not dropped in silence: the rounded
// kernels' splitter (builder/src/build_common.hpp) reads only --candidates, --score-sample,
// --split-weight and --seed, and only the double kernel has a tolerance.
std::string kernel_mismatch(const CLI::App* sub, const KernelArgs& k) {
  if (k.kernel != "exact")
    for (const char* o : {"--point-candidates", "--free-cut", "--free-cut-inherit", "--free-search",
                          "--free-search-budget", "--tries"})
      if (sub->count(o) > 0)
        return std::string(o) + " applies to the exact kernel only, not --kernel " + k.kernel;
  if (k.kernel != "double")
    for (const char* o : {"--epsilon", "--epsilon-absolute"})
      if (sub->count(o) > 0)
        return std::string(o) + " applies to --kernel double only, not --kernel " + k.kernel;
  return {};
}

void add_view_options(CLI::App* sub, ViewOptions& v) {
  sub->add_option("--camera", v.camera, "camera index in the scene (its default cameras when it has none)")
      ->capture_default_str();
  auto* eye = sub->add_option("--eye", v.eye, "eye point X,Y,Z (instead of --camera)");
  sub->add_option("--target", v.target, "look-at point X,Y,Z (default: centre of the bounds)")->needs(eye);
  sub->add_option("--up", v.up, "up vector X,Y,Z (default: the camera's, +Y)");
  sub->add_option("--fov", v.fov, "vertical field of view in degrees (default: the camera's, 45)");
  sub->add_flag("--ortho", v.ortho, "orthographic projection along target - eye");
  sub->add_option("--size", v.size, "image size WxH")->capture_default_str();
  sub->add_option("--shading", v.shading, "flat (material colour, unlit) or lit")
      ->check(CLI::IsMember({"flat", "lit"}))
      ->capture_default_str();
  sub->add_option("--blend", v.blend,
                  "over, premultiplied, transmit or additive (default: each object's own)")
      ->check(CLI::IsMember({"over", "premultiplied", "transmit", "additive"}));
  sub->add_option("--background", v.background, "background colour R,G,B,A in [0,1]")->capture_default_str();
  sub->add_option("--color-by", v.color_by, "colours of a bare mesh without its own: part, face or none")
      ->check(CLI::IsMember({"part", "face", "none"}))
      ->capture_default_str();
  add_splitter_options(sub, v.splitter);
  sub->add_option("--max-layers", v.max_layers, "layer cap of peel")->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lucent: translucent geometry drawn in a correct back-to-front order (exact BSP)", "lucent"};
  app.set_version_flag("--version", std::string("lucent ") + LUCENT_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);

  BuildCommand build;
  auto* build_cmd = app.add_subcommand("build", "build the exact BSP of a scene and write a .lbsp");
  build_cmd->add_option("INPUT", build.input, kInputHelp)->required();
  build_cmd->add_option("-o,--output", build.output, "output .lbsp")->required();
  add_splitter_options(build_cmd, build.splitter);
  build_cmd
      ->add_option("--threads", build.threads,
                   "worker threads of the exact build (0: one per core); the output is the same for any")
      ->capture_default_str();
  build_cmd
      ->add_option("--max-fragments", build.max_fragments,
                   "fail past this many fragments (0: 16 x input + 10^6)")
      ->capture_default_str();
  build_cmd
      ->add_option("--max-memory-mb", build.max_memory_mb,
                   "fail before the build's arrays pass this many MB (0: 3/4 of physical memory)")
      ->capture_default_str();
  add_kernel_options(build_cmd, build.arithmetic);
  build_cmd->add_flag("--json", build.json, "print the statistics as one JSON object");

  InfoCommand info;
  auto* info_cmd =
      app.add_subcommand("info", "show the header, counts, bounds, build options and objects of a .lbsp");
  info_cmd->add_option("FILE", info.input, ".lbsp file")->required();
  info_cmd->add_flag("--json", info.json, "print as one JSON object");

  OrderCommand order;
  auto* order_cmd = app.add_subcommand("order", "write the translucent triangles of a .lbsp in draw order");
  order_cmd->add_option("FILE", order.input, ".lbsp file")->required();
  auto* order_eye = order_cmd->add_option("--eye", order.eye, "eye point X,Y,Z (perspective)");
  auto* order_ortho = order_cmd->add_option("--ortho", order.ortho, "view direction DX,DY,DZ (orthographic)");
  order_eye->excludes(order_ortho);
  order_cmd->add_option("--method", order.method, "bsp, unsorted, object or triangle")->capture_default_str();
  order_cmd->add_option("-o,--output", order.output,
                        "mesh in draw order, first face drawn first: .ply/.off (RGBA) or .obj (geometry)");
  order_cmd->add_option("--repeat", order.repeat, "time the order N times and print order_ms_median");

  CheckCommand check;
  auto* check_cmd = app.add_subcommand(
      "check",
      "build in memory and count pairs drawn in the wrong order, exactly (baselines sort the unsplit input)");
  check_cmd->add_option("INPUT", check.input, kInputHelp)->required();
  check_cmd
      ->add_option("--eye", check.eyes, "eye point X,Y,Z; repeat for several (default: the scene's cameras)")
      ->allow_extra_args(false);
  check_cmd->add_option("--method", check.method, "bsp, unsorted, object, triangle, or a comma list")
      ->capture_default_str();
  add_splitter_options(check_cmd, check.splitter);
  add_kernel_options(check_cmd, check.arithmetic);
  check_cmd->add_flag("--expect-zero", check.expect_zero, "exit 5 when any violation is found");

  ExportCommand exp;
  auto* export_cmd = app.add_subcommand("export", "write the split mesh of a .lbsp (all triangles, colours)");
  export_cmd->add_option("FILE", exp.input, ".lbsp file")->required();
  export_cmd->add_option("-o,--output", exp.output, "output .ply/.off (RGBA) or .obj")->required();

  RenderCommand render;
  auto* render_cmd = app.add_subcommand("render", "render a scene, mesh or .lbsp with one method to a PNG");
  render_cmd->add_option("INPUT", render.input, std::string(kInputHelp) + ", or .lbsp")->required();
  render_cmd->add_option("--method", render.method, "bsp, unsorted, object, triangle, peel or peel-front:K")
      ->capture_default_str();
  render_cmd->add_option("-o,--output", render.output, "output .png")->required();
  add_view_options(render_cmd, render.view);

  CompareCommand compare;
  auto* compare_cmd = app.add_subcommand(
      "compare",
      "render every method, compare each with the reference, write PNGs, diffs, sheet, metrics.json");
  compare_cmd->add_option("INPUT", compare.input, std::string(kInputHelp) + ", or .lbsp")->required();
  compare_cmd->add_option("--methods", compare.methods,
                          "comma list (default: bsp,unsorted,object,triangle,peel-front:4)");
  compare_cmd->add_option("--reference", compare.reference, "reference method")->capture_default_str();
  compare_cmd
      ->add_option("--runs", compare.runs, "timed draws per method after a warm-up; the fastest is reported")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  compare_cmd->add_option("-o,--output", compare.output_dir, "output folder (created)")->required();
  add_view_options(compare_cmd, compare.view);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    return fail(kExitUsage, std::string(e.what()) + " (see lucent --help)");
  }

  for (const auto& [sub, kernel] :
       {std::pair<const CLI::App*, const KernelArgs*>{build_cmd, &build.arithmetic},
        {check_cmd, &check.arithmetic}})
    if (sub->parsed())
      if (const std::string why = kernel_mismatch(sub, *kernel); !why.empty())
        return fail(kExitUsage, why + " (see lucent " + sub->get_name() + " --help)");

  try {
    if (build_cmd->parsed()) return run_build(build);
    if (info_cmd->parsed()) return run_info(info);
    if (order_cmd->parsed()) return run_order(order);
    if (check_cmd->parsed()) return run_check(check);
    if (export_cmd->parsed()) return run_export(exp);
    if (render_cmd->parsed()) return run_render(render);
    if (compare_cmd->parsed()) return run_compare(compare);
    return fail(kExitUsage, "no command given (see lucent --help)");
  } catch (const CliError& e) {
    return fail(e.code(), e.what());
  } catch (const lucent::InputError& e) {
    return fail(kExitInput, e.what());
  } catch (const lucent::LbspError& e) {
    return fail(kExitInput, e.what());
  } catch (const lucent::BuildError& e) {
    return fail(kExitBuild, e.what());
  } catch (const lucent::RenderError& e) {
    return fail(kExitBuild, e.what());
  } catch (const std::bad_alloc&) {
    return fail(kExitBuild, "out of memory");
  } catch (const std::exception& e) {
    return fail(kExitBuild, e.what());
  }
}
