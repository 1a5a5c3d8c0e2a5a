// cli/options.cpp — every option of every `lucent` command, declared once, parsed with CLI11.
//
// The groups several commands share are declared by one function each and bound straight to the
// library's option structs: the BSP splitter (build, check, render, compare) and the arithmetic kernel
// (build, check) to BuildOptions, the picture (render, compare) to RenderSettings, the camera (render,
// compare) to CameraArgs, the input to InputArgs and LoadOptions. Text that needs converting (X,Y,Z
// vectors, WxH sizes, colours, method names) is checked by a validator made from the same parse
// function that then converts it, so the error and the value cannot disagree.
#include "options.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <list>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "gltf_writer.hpp"
#include "input.hpp"
#include "mesh_writer.hpp"

#ifndef LUCENT_VERSION
#define LUCENT_VERSION "unknown"
#endif

namespace lucent::cli {

namespace {

// ---- parsers: text -> value, throwing std::invalid_argument that says what is wrong with the text

/// "a,b,,c" -> {"a", "b", "c"}.
std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    if (end > start) out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

std::string join_commas(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ",") + item;
  return out;
}

/// "X,Y,Z": three finite numbers.
glm::dvec3 parse_vec3(const std::string& text) {
  glm::dvec3 v(0.0);
  std::size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    std::size_t end = text.find(',', start);
    if ((k < 2) != (end != std::string::npos)) break;
    std::string token = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    char* stop = nullptr;
    v[k] = std::strtod(token.c_str(), &stop);
    if (token.empty() || *stop != '\0' || !std::isfinite(v[k])) break;
    if (k == 2) return v;
    start = end + 1;
  }
  throw std::invalid_argument("must be three finite numbers X,Y,Z, got '" + text + "'");
}

/// "DX,DY,DZ", not zero.
glm::dvec3 parse_direction(const std::string& text) {
  const glm::dvec3 d = parse_vec3(text);
  if (d == glm::dvec3(0.0)) throw std::invalid_argument("direction must not be zero");
  return d;
}

constexpr int kMaxImageSide = 16384;

/// "WxH", 1..kMaxImageSide pixels each.
std::array<int, 2> parse_size(const std::string& text) {
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0 || w > kMaxImageSide ||
      h > kMaxImageSide)
    throw std::invalid_argument("must be WxH with 1.." + std::to_string(kMaxImageSide) +
                                " pixels each, got '" + text + "'");
  return {w, h};
}

/// "R,G,B,A", each in [0,1].
std::array<float, 4> parse_rgba(const std::string& text) {
  const std::vector<std::string> parts = split_commas(text);
  std::array<float, 4> rgba{};
  bool ok = parts.size() == 4;
  for (std::size_t k = 0; ok && k < 4; ++k) {
    char* stop = nullptr;
    const double c = std::strtod(parts[k].c_str(), &stop);
    ok = *stop == '\0' && c >= 0.0 && c <= 1.0;
    rgba[k] = float(c);
  }
  if (!ok) throw std::invalid_argument("must be R,G,B,A in [0,1], got '" + text + "'");
  return rgba;
}

/// Vertical field of view, degrees in (0, 180).
double parse_fov(const std::string& text) {
  char* stop = nullptr;
  const double fov = std::strtod(text.c_str(), &stop);
  if (text.empty() || *stop != '\0' || !(fov > 0.0 && fov < 180.0))
    throw std::invalid_argument("must be in (0, 180) degrees, got '" + text + "'");
  return fov;
}

/// A method of render.hpp (check_method_name lists them).
std::string parse_render_method(const std::string& text) {
  check_method_name(text);
  return text;
}

std::vector<std::string> parse_render_methods(const std::string& text) {
  std::vector<std::string> methods = split_commas(text);
  if (methods.empty()) throw std::invalid_argument("must name at least one method");
  for (const std::string& m : methods) check_method_name(m);
  return methods;
}

/// "none,2,1.5": split budgets (BuildOptions::max_growth), "none" (0) or a number of at least 1.
std::vector<double> parse_budgets(const std::string& text) {
  std::vector<double> budgets;
  for (const std::string& b : split_commas(text)) {
    if (b == "none") {
      budgets.push_back(0.0);
      continue;
    }
    char* stop = nullptr;
    const double g = std::strtod(b.c_str(), &stop);
    if (*stop != '\0' || !std::isfinite(g) || !(g >= 1.0))
      throw std::invalid_argument("budget '" + b + "' is neither none nor a number of at least 1");
    budgets.push_back(g);
  }
  if (budgets.empty()) throw std::invalid_argument("must name at least one budget (none or G >= 1)");
  return budgets;
}

std::vector<OrderMethod> parse_order_methods(const std::string& text) {
  std::vector<OrderMethod> methods;
  for (const std::string& m : split_commas(text)) methods.push_back(parse_order_method(m));
  if (methods.empty()) throw std::invalid_argument("must name at least one method");
  return methods;
}

/// An output mesh path: its extension names a format mesh_writer writes.
std::string parse_mesh_output(const std::string& path) {
  try {
    mesh_format_for(path);
  } catch (const CliError& e) {
    throw std::invalid_argument(e.what());
  }
  return path;
}

const char* color_by_name(ColorBy c) {
  switch (c) {
    case ColorBy::Part:
      return "part";
    case ColorBy::Face:
      return "face";
    case ColorBy::None:
      return "none";
  }
  return "unknown";
}

// ---- option kinds built on the parsers

/// A validator that accepts the text `parse` accepts, with its message otherwise.
template <class Parse>
CLI::Validator accepted_by(Parse parse) {
  return CLI::Validator(
      [parse](std::string& text) -> std::string {
        try {
          parse(text);
          return {};
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
      },
      "");
}

/// An option whose text `parse` checks (as a validator, before anything is stored) and converts; the
/// value goes to `store`. `type` is the text form shown by --help.
template <class Parse, class Store>
CLI::Option* add_parsed(CLI::App* app, const std::string& name, const std::string& type, Parse parse,
                        Store store, const std::string& help) {
  CLI::Option* opt = app->add_option_function<std::string>(
      name, [parse, store](const std::string& text) { store(parse(text)); }, help);
  return opt->check(accepted_by(parse))->type_name(type);
}

/// An option that takes one of `values` by its library name (`name_of`); the value goes to `store`.
template <class E, class Store>
CLI::Option* add_choice(CLI::App* app, const std::string& name, std::initializer_list<E> values,
                        const char* (*name_of)(E), Store store, const std::string& help) {
  std::vector<std::string> names;
  for (E v : values) names.push_back(name_of(v));
  const std::vector<E> choices(values);
  CLI::Option* opt = app->add_option_function<std::string>(
      name,
      [choices, name_of, store](const std::string& text) {
        for (E v : choices)
          if (text == name_of(v)) store(v);
      },
      help);
  return opt->check(CLI::IsMember(names));
}

// ---- the groups several commands share

const char* kInputHelp =
    "scene (.json), mesh (.obj .ply .off .stl; all translucent) or gen:NAME[:JSON] "
    "(pinwheel, crossing, nested-shells, soup, stack, knot)";

/// --strict: what loading would warn about (a missing glTF image) is an error.
void add_strict_option(CLI::App* sub, LoadOptions& load) {
  sub->add_flag("--strict", load.strict,
                "input warnings are errors (a glTF image that is missing or not PNG; without it, a warning "
                "and the material's factors)");
}

/// INPUT, a scene, mesh or generated scene; with `lbsp` also a .lbsp, which `command` otherwise refuses.
void add_input_options(CLI::App* sub, InputArgs& in, bool lbsp) {
  if (lbsp) {
    sub->add_option("INPUT", in.path, std::string(kInputHelp) + ", or .lbsp")->required();
    add_strict_option(sub, in.load);
    return;
  }
  const std::string command = sub->get_name();
  add_parsed(
      sub, "INPUT", "TEXT",
      [command](const std::string& path) {
        if (is_lbsp_path(path))
          throw std::invalid_argument(command + " takes a scene or mesh, not a .lbsp (" + path + ")");
        return path;
      },
      [&in](const std::string& path) { in.path = path; }, kInputHelp)
      ->required();
  add_strict_option(sub, in.load);
}

/// How a scene or mesh is loaded: --color-by.
void add_load_options(CLI::App* sub, LoadOptions& load) {
  add_choice(
      sub, "--color-by", {ColorBy::Part, ColorBy::Face, ColorBy::None}, color_by_name,
      [&load](ColorBy c) { load.color_by = c; }, "colours of a bare mesh without its own: part, face or none")
      ->default_str(color_by_name(load.color_by));
}

/// A .lbsp FILE.
void add_lbsp_input(CLI::App* sub, std::string& path) {
  sub->add_option("FILE", path, ".lbsp file")->required();
}

/// The options that only one kernel reads, each with that kernel: the rounded kernels' splitter
/// (builder/src/build_common.hpp) reads only --candidates, --score-sample, --split-weight and --seed,
/// and only the double kernel has a tolerance. Given under another --kernel they are refused
/// (add_kernel_options), not dropped in silence.
using KernelOnly = std::vector<std::pair<const CLI::Option*, ArithmeticKernel>>;

/// Marks `opt` as read by `kernel` only: its help says so and, with `only`, add_kernel_options refuses it
/// under another kernel (render and compare have no --kernel: they build with the exact one).
CLI::Option* only_for(ArithmeticKernel kernel, CLI::Option* opt, KernelOnly* only) {
  opt->description(std::string(kernel_name(kernel)) + " kernel: " + opt->get_description());
  if (only) only->emplace_back(opt, kernel);
  return opt;
}

/// The splitter's sampling and score, into `o`.
void add_splitter_options(CLI::App* sub, BuildOptions& o, KernelOnly* only) {
  CLI::App* g = sub->add_option_group("BSP splitter", "how the BSP chooses each node's splitting plane");
  const auto exact = [only](CLI::Option* opt) { return only_for(ArithmeticKernel::Exact, opt, only); };
  // Applied while the command line is read (trigger_on_parse), before any other option's value is
  // stored: an option of the group given as well overrides the preset, wherever it stands.
  add_choice(
      g, "--quality", {Quality::Fast, Quality::Default, Quality::Best}, quality_name,
      [&o](Quality q) { o = quality_preset(q, o); },
      "preset of the options below: fast, default or best (docs/performance.md measures them); an "
      "option below given as well overrides the preset's value")
      ->default_str(quality_name(Quality::Default))
      ->trigger_on_parse();
  g->add_option("--candidates", o.candidates, "support planes sampled per node")->capture_default_str();
  exact(g->add_option("--point-candidates", o.point_candidates,
                      "planes through a fragment's edge or diagonal and another input point, drawn per node"))
      ->capture_default_str();
  g->add_option("--score-sample", o.score_sample, "fragments each candidate is scored on")
      ->capture_default_str();
  g->add_option("--split-weight", o.split_weight,
                "score = weight x spanning + |front - back| (- 4 x on the plane, exact kernel)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  exact(g->add_option("--free-cut", o.free_cut,
                      "score bonus of a plane that splits no sampled fragment (lower growth, deeper tree, "
                      "slower build; 0: off)"))
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  exact(g->add_option("--free-cut-inherit", o.free_cut_inherit,
                      "a node's other free cuts handed to its children, which take the first still free "
                      "without scoring (faster build; 0: every node scores)"))
      ->capture_default_str();
  exact(g->add_option("--free-search", o.free_search,
                      "up to this many support planes that split no fragment of the node (every fragment "
                      "tested) join the candidates (lower growth; 0: off)"))
      ->capture_default_str();
  exact(g->add_option("--free-search-budget", o.free_search_budget,
                      "the free-plane search's fragment tests per fragment of a node"))
      ->capture_default_str();
  exact(g->add_option("--tries", o.tries,
                      "build each subtree of fewer than 256 fragments this many ways and keep the one that "
                      "makes the fewest vertices (lower growth; each way costs a third to a half of a "
                      "build; 1: one way)"))
      ->check(CLI::Range(1u, 64u))
      ->capture_default_str();
  g->add_option("--seed", o.seed, "seed of the deterministic sampling")->capture_default_str();
}

/// The builder's arithmetic, into `o`. `only` holds the options declared so far that one kernel alone
/// reads; the kernel's own are added, and once the command line is parsed, one given under another
/// --kernel is refused with a usage error.
void add_kernel_options(CLI::App* sub, BuildOptions& o, const std::shared_ptr<KernelOnly>& only) {
  CLI::App* g = sub->add_option_group("arithmetic", "how the builder computes (see docs/robustness.md)");
  add_choice(
      g, "--kernel", {ArithmeticKernel::Exact, ArithmeticKernel::Filtered, ArithmeticKernel::Double},
      kernel_name, [&o](ArithmeticKernel k) { o.kernel = k; },
      "exact (plane-defined vertices, always correct), filtered (exact predicates on rounded split "
      "points) or double (tolerance --epsilon)")
      ->default_str(kernel_name(o.kernel));
  only_for(ArithmeticKernel::Double,
           g->add_option("--epsilon", o.epsilon,
                         "on-plane tolerance, relative to the input's bounding-box "
                         "diagonal")
               ->check(CLI::PositiveNumber)
               ->capture_default_str(),
           only.get());
  only_for(ArithmeticKernel::Double,
           g->add_flag("--epsilon-absolute", o.epsilon_absolute, "--epsilon is in scene units"), only.get());
  sub->final_callback([sub, &o, only] {
    for (const auto& [opt, reader] : *only) {
      if (opt->count() == 0 || reader == o.kernel) continue;
      const std::string applies = reader == ArithmeticKernel::Exact
                                      ? std::string("the exact kernel only")
                                      : "--kernel " + std::string(kernel_name(reader)) + " only";
      throw CliError(kExitUsage, opt->get_name() + " applies to " + applies + ", not --kernel " +
                                     kernel_name(o.kernel) + " (see lucent " + sub->get_name() + " --help)");
    }
  });
}

/// The camera of render and compare.
void add_camera_options(CLI::App* sub, CameraArgs& c) {
  CLI::App* g = sub->add_option_group(
      "camera",
      "one of the scene's cameras (its default cameras when it has none), or --eye; the other "
      "options replace parts of it");
  g->add_option("--camera", c.camera, "camera index in the scene (its default cameras when it has none)")
      ->capture_default_str();
  CLI::Option* eye = add_parsed(
      g, "--eye", "X,Y,Z", parse_vec3, [&c](const glm::dvec3& v) { c.eye = v; },
      "eye point (instead of --camera)");
  add_parsed(
      g, "--target", "X,Y,Z", parse_vec3, [&c](const glm::dvec3& v) { c.target = v; },
      "look-at point (default: centre of the bounds)")
      ->needs(eye);
  add_parsed(
      g, "--up", "X,Y,Z", parse_vec3, [&c](const glm::dvec3& v) { c.up = v; },
      "up vector (default: the camera's, +Y)");
  add_parsed(
      g, "--fov", "FLOAT", parse_fov, [&c](double fov) { c.fov = fov; },
      "vertical field of view in degrees, in (0, 180) (default: the camera's, 45)");
  g->add_flag("--ortho", c.ortho, "orthographic projection along target - eye");
}

/// The picture of render and compare, into `s`.
void add_picture_options(CLI::App* sub, RenderSettings& s) {
  CLI::App* g = sub->add_option_group("picture", "the image and how it is shaded");
  add_parsed(
      g, "--size", "WxH", parse_size,
      [&s](const std::array<int, 2>& wh) {
        s.width = wh[0];
        s.height = wh[1];
      },
      "image size in pixels")
      ->default_str(std::to_string(s.width) + "x" + std::to_string(s.height));
  add_choice(
      g, "--shading", {Shading::Flat, Shading::Lit}, shading_name, [&s](Shading v) { s.shading = v; },
      "flat (material colour, unlit) or lit")
      ->default_str(shading_name(s.shading));
  add_choice(
      g, "--blend", {BlendMode::Over, BlendMode::Premultiplied, BlendMode::Transmit, BlendMode::Additive},
      blend_name, [&s](BlendMode b) { s.blend = int(b); },
      "over, premultiplied, transmit or additive (default: each object's own)");
  char background[96];
  std::snprintf(background, sizeof background, "%g,%g,%g,%g", s.background[0], s.background[1],
                s.background[2], s.background[3]);
  add_parsed(
      g, "--background", "R,G,B,A", parse_rgba,
      [&s](const std::array<float, 4>& rgba) {
        for (int k = 0; k < 4; ++k) s.background[k] = rgba[std::size_t(k)];
      },
      "background colour, each in [0,1]")
      ->default_str(background);
}

/// The split budget (exact kernel, one try), into `o`; after add_splitter_options (--tries).
void add_max_growth(CLI::App* sub, BuildOptions& o, KernelOnly* only) {
  only_for(ArithmeticKernel::Exact,
           sub->add_option_function<double>(
                  "--max-growth",
                  [&o](double g) {
                    if (!(g >= 1.0) || !std::isfinite(g))
                      throw CLI::ValidationError("--max-growth", "must be a number of at least 1");
                    o.max_growth = g;
                  },
                  "split budget: stop splitting before fragments pass G x input triangles; nodes left "
                  "unresolved are ordered by centroid depth per view (default: no budget, exact order)")
               ->excludes(sub->get_option("--tries")),
           only);
}

// ---- the commands

void add_build(CLI::App* sub, BuildCommand& c) {
  const auto only = std::make_shared<KernelOnly>();
  add_input_options(sub, c.input, false);
  sub->add_option("-o,--output", c.output, "output .lbsp")->required();
  add_splitter_options(sub, c.options, only.get());
  sub->add_option("--threads", c.options.threads,
                  "worker threads of the exact build (0: one per core); the output is the same for any")
      ->capture_default_str();
  sub->add_option("--max-fragments", c.options.max_fragments,
                  "fail past this many fragments (0: 16 x input + 10^6)")
      ->capture_default_str();
  sub->add_option_function<uint64_t>(
         "--max-memory-mb", [&c](uint64_t mb) { c.options.max_memory_bytes = std::size_t(mb) << 20; },
         "fail before the build's arrays pass this many MB (0: 3/4 of physical memory)")
      ->default_str(std::to_string(c.options.max_memory_bytes >> 20));
  add_max_growth(sub, c.options, only.get());
  add_kernel_options(sub, c.options, only);
  sub->add_flag("--json", c.json, "print the statistics as one JSON object");
}

void add_info(CLI::App* sub, InfoCommand& c) {
  add_lbsp_input(sub, c.input);
  sub->add_flag("--json", c.json, "print as one JSON object");
}

void add_order(CLI::App* sub, OrderCommand& c) {
  add_lbsp_input(sub, c.input);
  CLI::App* view = sub->add_option_group("view", "where the triangles are seen from")->require_option(1);
  // --eye or --ortho: the point or direction goes to `field`, the text as given to the output's label.
  const auto add_view = [view, &c](const char* name, const char* type,
                                   glm::dvec3 (*parse)(const std::string&), double(View::*field)[3],
                                   bool orthographic, const char* help) {
    view->add_option_function<std::string>(
            name,
            [&c, name, parse, field, orthographic](const std::string& text) {
              const glm::dvec3 v = parse(text);
              for (int k = 0; k < 3; ++k) (c.view.*field)[k] = v[k];
              c.view.orthographic = orthographic;
              c.view_label = std::string(name + 2) + " " + text;  // "eye 0,0,5"
            },
            help)
        ->check(accepted_by(parse))
        ->type_name(type);
  };
  add_view("--eye", "X,Y,Z", parse_vec3, &View::eye, false, "eye point (perspective)");
  add_view("--ortho", "DX,DY,DZ", parse_direction, &View::direction, true, "view direction (orthographic)");
  add_choice(
      sub, "--method", {OrderMethod::Bsp, OrderMethod::Unsorted, OrderMethod::Object, OrderMethod::Triangle},
      order_method_name, [&c](OrderMethod m) { c.method = m; }, "bsp, unsorted, object or triangle")
      ->default_str(order_method_name(c.method));
  add_parsed(
      sub, "-o,--output", "TEXT", parse_mesh_output, [&c](const std::string& path) { c.output = path; },
      "mesh in draw order, first face drawn first: .ply/.off (RGBA) or .obj (geometry)");
  sub->add_option("--repeat", c.repeat, "time the order N times and print order_ms_median");
}

void add_check(CLI::App* sub, CheckCommand& c) {
  const auto only = std::make_shared<KernelOnly>();
  add_input_options(sub, c.input, false);
  sub->add_option_function<std::vector<std::string>>(
         "--eye",
         [&c](const std::vector<std::string>& texts) {
           for (const std::string& text : texts) c.eyes.push_back(parse_vec3(text));
         },
         "eye point; repeat for several (default: the scene's cameras)")
      ->check(accepted_by(parse_vec3))
      ->type_name("X,Y,Z")
      ->allow_extra_args(false);
  std::vector<std::string> methods;
  for (OrderMethod m : c.methods) methods.push_back(order_method_name(m));
  add_parsed(
      sub, "--method", "TEXT", parse_order_methods,
      [&c](const std::vector<OrderMethod>& m) { c.methods = m; },
      "bsp, unsorted, object, triangle, or a comma list")
      ->default_str(join_commas(methods));
  add_splitter_options(sub, c.options, only.get());
  add_max_growth(sub, c.options, only.get());
  add_kernel_options(sub, c.options, only);
  sub->add_flag("--expect-zero", c.expect_zero, "exit 5 when any violation is found");
}

void add_export(CLI::App* sub, ExportCommand& c) {
  add_lbsp_input(sub, c.input);
  add_parsed(
      sub, "-o,--output", "TEXT",
      [](const std::string& path) { return is_gltf_path(path) ? path : parse_mesh_output(path); },
      [&c](const std::string& path) { c.output = path; },
      "output .ply/.off (RGBA), .obj, or .glb/.gltf (glTF 2.0: objects, materials, textures referenced; "
      "fragments in the .lbsp's node order)")
      ->required();
}

/// What render and compare share: the camera, the picture, how a mesh is coloured, the splitter of the
/// in-memory build and the layer cap of peel.
void add_drawing_options(CLI::App* sub, CameraArgs& camera, RenderSettings& settings, LoadOptions& load,
                         BuildOptions& build, int& max_layers) {
  add_camera_options(sub, camera);
  add_picture_options(sub, settings);
  add_load_options(sub, load);
  add_splitter_options(sub, build, nullptr);
  sub->add_option("--max-layers", max_layers, "layer cap of peel")->capture_default_str();
  sub->add_flag_callback(
      "--no-mirrors", [&load] { load.mirrors = false; }, "draw no mirrors (the scene's mirrors are ignored)");
}

void add_render(CLI::App* sub, RenderCommand& c) {
  add_input_options(sub, c.input, true);
  add_parsed(
      sub, "--method", "TEXT", parse_render_method, [&c](const std::string& m) { c.method = m; },
      "bsp, unsorted, object, triangle, peel, peel-front:K, peel-dual, abuffer[:K], wboit or raycast[:N]")
      ->default_str(c.method);
  sub->add_option("-o,--output", c.output, "output .png")->required();
  add_drawing_options(sub, c.camera, c.settings, c.input.load, c.build, c.max_layers);
}

void add_compare(CLI::App* sub, CompareCommand& c) {
  CompareOptions& o = c.options;
  add_input_options(sub, c.input, true);
  add_parsed(
      sub, "--methods", "TEXT", parse_render_methods,
      [&o](const std::vector<std::string>& m) { o.methods = m; },
      "comma list (default: " + join_commas(o.methods) + ")");
  add_parsed(
      sub, "--reference", "TEXT", parse_render_method, [&o](const std::string& m) { o.reference = m; },
      "reference method")
      ->default_str(o.reference);
  sub->add_option("--runs", o.timed_runs, "timed draws per method after a warm-up; the fastest is reported")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sub->add_option("-o,--output", o.out_dir, "output folder (created)")->required();
  add_drawing_options(sub, c.camera, o.settings, c.input.load, c.build, o.max_layers);
  add_max_growth(sub, c.build, nullptr);
}

void add_study(CLI::App* sub, StudyCommand& c) {
  sub->add_option_function<std::vector<std::string>>(
         "SCENE", [&c](const std::vector<std::string>& scenes) { c.scenes = scenes; },
         std::string(kInputHelp) + "; one or more")
      ->check(accepted_by([](const std::string& path) {
        if (is_lbsp_path(path))
          throw std::invalid_argument("study takes scenes or meshes, not a .lbsp (" + path +
                                      "): it builds the BSP once per budget");
        return path;
      }))
      ->type_name("TEXT")
      ->required();
  add_strict_option(sub, c.load);
  sub->add_option("-o,--output", c.out_dir,
                  "output folder (created): study.csv, study.md, pareto.csv, budget.csv")
      ->required();
  std::vector<std::string> budgets;
  for (double b : c.budgets) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", b);
    budgets.push_back(b > 0.0 ? text : "none");
  }
  add_parsed(
      sub, "--methods", "TEXT", parse_render_methods,
      [&c](const std::vector<std::string>& m) { c.methods = m; }, "comma list (as for render --method)")
      ->default_str(join_commas(c.methods));
  add_parsed(
      sub, "--budgets", "LIST", parse_budgets, [&c](const std::vector<double>& b) { c.budgets = b; },
      "split budgets of the BSP-based methods: none or --max-growth G (>= 1), a comma list; one build each")
      ->default_str(join_commas(budgets));
  sub->add_option("--orbit", c.orbit, "cameras on a circle around the bounds, besides the scene's own")
      ->check(CLI::Range(0, 360))
      ->capture_default_str();
  sub->add_option("--reference-samples", c.reference_samples,
                  "the ray-cast reference's N x N samples per pixel (raycast:N)")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  sub->add_option("--runs", c.runs, "timed draws per method after a warm-up; the fastest is reported")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  c.settings.width = c.settings.height = 128;
  add_picture_options(sub, c.settings);
  add_load_options(sub, c.load);
  add_splitter_options(sub, c.build, nullptr);
  sub->add_option("--max-layers", c.max_layers, "layer cap of peel")->capture_default_str();
}

/// One command: its subcommand and the argument struct its options are bound to (in place: CLI11
/// keeps references into it, so a Slot never moves).
struct Slot {
  CLI::App* sub = nullptr;
  Command args;
};

template <class C>
void add_command(CLI::App& app, std::list<Slot>& slots, const char* name, const char* description,
                 void (*declare)(CLI::App*, C&)) {
  Slot& slot = slots.emplace_back();
  slot.sub = app.add_subcommand(name, description);
  declare(slot.sub, slot.args.emplace<C>());
}

}  // namespace

std::optional<Command> parse_command_line(int argc, char** argv) {
  CLI::App app{"lucent: translucent geometry drawn in a correct back-to-front order (exact BSP)", "lucent"};
  app.set_version_flag("--version", std::string("lucent ") + LUCENT_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);

  std::list<Slot> slots;
  add_command(app, slots, "build", "build the exact BSP of a scene and write a .lbsp", add_build);
  add_command(app, slots, "info", "show the header, counts, bounds, build options and objects of a .lbsp",
              add_info);
  add_command(app, slots, "order", "write the translucent triangles of a .lbsp in draw order", add_order);
  add_command(app, slots, "check",
              "build in memory and count pairs drawn in the wrong order, exactly (baselines sort the "
              "unsplit input)",
              add_check);
  add_command(app, slots, "export", "write the split mesh of a .lbsp (all triangles, colours)", add_export);
  add_command(app, slots, "render", "render a scene, mesh or .lbsp with one method to a PNG", add_render);
  add_command(app, slots, "compare",
              "render every method, compare each with the reference, write PNGs, diffs, sheet, "
              "metrics.json",
              add_compare);
  add_command(app, slots, "study",
              "every method from every camera of every scene against the ray cast, the BSP at several split "
              "budgets: study.csv, study.md, pareto.csv, budget.csv",
              add_study);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {  // --help, --version
      app.exit(e);
      return std::nullopt;
    }
    std::string help = "lucent --help";
    for (const Slot& slot : slots)
      if (slot.sub->parsed()) help = "lucent " + slot.sub->get_name() + " --help";
    throw CliError(kExitUsage, std::string(e.what()) + " (see " + help + ")");
  }
  for (Slot& slot : slots)
    if (slot.sub->parsed()) return std::move(slot.args);
  throw CliError(kExitUsage, "no command given (see lucent --help)");
}

}  // namespace lucent::cli
