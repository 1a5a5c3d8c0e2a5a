// lucent/render.hpp — the headless renderer: sorted blending, depth peeling, image metrics, comparisons.
//
// Everything drawn is a BspModel (runtime.hpp): the BSP output from build_bsp(), or the "original" scene
// from flat_model() (translucent triangles in submission order, no tree). The renderer uses OSMesa
// (llvmpipe, OpenGL 4.5 core profile) with one context per process, created on first use and reused by
// every Renderer; it draws into an offscreen framebuffer (RGBA8 colour, 32-bit float depth, 8-bit
// stencil) and reads the pixels back. Output is deterministic: llvmpipe gives the same bits for any
// thread count, so golden-image tests are stable.
//
// Passes (all draw opaque triangles first, depth test and depth writes on, no blending):
//   draw_sorted         translucent triangles in the caller's order; depth test on, writes off, blending.
//   peel_back_to_front  Mammen 1989: one geometry pass per layer, farthest first, each layer blended over
//                       the layers behind it with the same operator as draw_sorted; the exact reference.
//   peel_front_to_back  Everitt 2001: k nearest layers with the "under" operator; approximate for k <
//                       depth complexity, improves with k.
//   draw_depth_buffered every triangle as if opaque (depth writes on, no blending): the alpha = 1 control.
//
// Blend modes (BlendMode, geometry.hpp), with c the shaded colour and a its alpha:
//   over           writes (c, a),          colour (SRC_ALPHA, ONE_MINUS_SRC_ALPHA), alpha (ONE,
//   ONE_MINUS_SRC_ALPHA) premultiplied  writes (a*c, a),        colour (ONE, ONE_MINUS_SRC_ALPHA), alpha
//   (ONE, ONE_MINUS_SRC_ALPHA) transmit       writes (c, a*|n.v|),    colour (ONE, SRC_ALPHA) — the a + t(b)
//   model; alpha channel kept additive       writes (c, a),          colour (SRC_ALPHA, ONE) — order
//   independent; alpha channel kept
// so with an opaque background (alpha 1, the default) every image is opaque. In transmit, n is the
// triangle's face normal (so a split fragment transmits exactly like the triangle it came from) and v
// points to the eye. Lit shading uses the vertex normals (interpolated, normalised; the face normal
// where the model has none).
//
// Shading: Flat (colour = vertex colour x object base RGBA x texel, unlit: use it for reference
// comparisons) or Lit (the same times ambient + (1 - ambient) * |n.l| for one directional light).
// Alpha textures: objects whose BspObject::texture names an RGBA PNG are sampled through the per-vertex
// UVs (bilinear, repeat, no mipmaps); alpha = texel alpha x vertex alpha x material alpha.
//
// Far-from-origin scenes: positions are float offsets from BspModel::origin; the camera is made relative
// to the origin in double before anything becomes float, so precision depends on the scene's extent,
// not on its distance from (0,0,0).
//
// Errors: a context that cannot be created, a GL error, a shader that does not compile, or an
// unreadable texture throw RenderError with a message naming the step; bad arguments (unknown method
// names, mismatched image sizes) throw std::invalid_argument.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "lucent/geometry.hpp"
#include "lucent/runtime.hpp"

namespace lucent {

/// The renderer could not do its job (no context, GL error, shader error, unreadable texture).
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An RGBA8 image, row 0 at the top, 4 bytes per pixel, rows packed.
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  ///< width * height * 4 bytes

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(std::size_t(w) * std::size_t(h) * 4, 0) {}
  bool empty() const { return width <= 0 || height <= 0; }
  uint8_t* pixel(int x, int y) {
    return rgba.data() + (std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4;
  }
  const uint8_t* pixel(int x, int y) const {
    return rgba.data() + (std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4;
  }
};

enum class Shading : uint8_t {
  Flat = 0,  ///< unlit: vertex colour x material (x texel); the mode for reference comparisons
  Lit = 1,   ///< one directional light, two-sided Lambert plus ambient
};
const char* shading_name(Shading shading);
/// Parses "flat" or "lit". Throws std::invalid_argument.
Shading parse_shading(const std::string& name);
/// "over", "premultiplied", "transmit", "additive".
const char* blend_name(BlendMode mode);
/// Parses the names blend_name() returns. Throws std::invalid_argument.
BlendMode parse_blend_name(const std::string& name);

struct RenderSettings {
  int width = 256, height = 256;       ///< image size in pixels
  Shading shading = Shading::Flat;     ///< flat for comparisons
  int blend = -1;                      ///< -1: each object's own mode; else a BlendMode value for all
  float background[4] = {0, 0, 0, 1};  ///< clear colour, RGBA in [0,1]
  float light_direction[3] = {0.3f, 0.5f, 0.8f};  ///< world space, towards the light (Lit); normalised
  float ambient = 0.25f;                          ///< Lit: share of the colour that the light does not scale
  /// Per object of the drawn model (BspModel::objects; Material::alpha_cutoff of the scene it was built
  /// from, since .lbsp files do not carry it): above 0, that opaque object's fragments whose alpha is
  /// below it are not drawn (glTF MASK). Empty or shorter: no alpha test.
  std::vector<float> alpha_cutoff;
  /// Opaque triangles facing away from the eye (clockwise on screen) are not drawn (GL_CULL_FACE).
  bool cull_back_faces = false;
  /// Per object of the drawn model (BspModel::objects): nonzero culls that opaque object's back faces
  /// (glTF `doubleSided` false: Material::double_sided of the scene it was built from, since .lbsp files
  /// do not carry it). Translucent triangles are never culled.
  std::vector<uint8_t> cull_back_objects;
  /// Per object of the drawn model: its texture's wrap modes along u and v (Material::wrap_s and
  /// wrap_t of the scene it was built from; .lbsp files do not carry them). Missing: repeat.
  std::vector<std::array<TextureWrap, 2>> texture_wrap;
  /// Planar mirrors (planar_mirror.cpp), one bounce: drawn by the sorted methods (draw_sorted_mirrored,
  /// and render_method's bsp, unsorted, object, triangle) and by ray_cast; every other method throws
  /// std::invalid_argument when this is not empty.
  std::vector<Mirror> mirrors;
};

/// Near and far distances along the view axis, fitted to the model's bounds.
struct ClipPlanes {
  double near_plane = 0.1;
  double far_plane = 100.0;
};

/// Fits near/far to the model's bounds (bounds_min/max) seen from `camera`, with a small margin so no
/// vertex of the model is clipped. Perspective: near is at least far * 1e-5 (the eye may be inside the
/// bounds). Orthographic: near may be negative (the eye point is only a hint there).
ClipPlanes fit_clip_planes(const BspModel& model, const Camera& camera);

/// The runtime View (eye point, or direction for orthographic cameras) of a camera.
View view_of(const Camera& camera);

/// The mirror's plane reflection in world space: p -> p - 2 (n.p + offset) n.
glm::dmat4 reflection_matrix(const Mirror& mirror);
/// The camera reflected through the mirror's plane (eye, target and up reflected; the image it gives
/// is mirrored, so it is for orders, not for drawing).
Camera mirrored_camera(const Camera& camera, const Mirror& mirror);
/// Whether the viewer is in front of the mirror (perspective: the eye; orthographic: the view direction
/// points against the normal). A mirror seen from behind reflects nothing and is not drawn.
bool sees_front(const Camera& camera, const Mirror& mirror);

/// Orthographic cameras show a view of height 2 * |target - eye| * tan(fov/2) (the same framing the
/// perspective camera has at the target), width scaled by the aspect ratio.

struct DrawStats {
  int passes = 0;             ///< geometry passes (a sorted draw is 1; peeling counts every layer pass)
  double draw_ms = 0.0;       ///< wall time of the GL work, glFinish to glFinish; excludes upload, readback
  std::size_t triangles = 0;  ///< triangles submitted, summed over passes (opaque ones included)
  std::size_t fragments = 0;  ///< translucent fragments stored per pixel (abuffer; 0 for the others)
  std::size_t overflow = 0;   ///< fragments dropped for want of room (abuffer; never dropped silently)
  std::size_t gpu_bytes = 0;  ///< GPU memory of the method's own buffers and targets beyond the frame's
};

struct RenderResult {
  Image image;
  DrawStats stats;
};

/// Draws BspModels. Every Renderer shares the process's one OSMesa context (created by the first
/// Renderer, never destroyed before exit); use them from one thread. Uploaded models are cached by
/// content (a hash of the vertex and index arrays), the last four kept, so drawing the same model with
/// several methods uploads it once. Textures are cached by path.
class Renderer {
 public:
  /// Creates (first time) or reuses the context. Throws RenderError when OSMesa cannot give 4.5 core.
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// "4.5 (Core Profile) Mesa 22.3.6" and "llvmpipe (LLVM ...)" on the reference machine.
  std::string gl_version() const;
  std::string gl_renderer() const;

  /// Opaque triangles, then the translucent triangles listed in `order` (ids in [0,
  /// model.translucent_triangles), drawn first to last; normally far to near). Ids may repeat or be
  /// missing (it is the caller's order); an id out of range throws std::invalid_argument.
  RenderResult draw_sorted(const BspModel& model, const Camera& camera, const std::vector<uint32_t>& order,
                           const RenderSettings& settings);

  /// The steps of the planar-mirror passes (planar_mirror.cpp); tests turn one off to show what it is for.
  struct MirrorSteps {
    bool eye_side_check = true;   ///< (1) skip a mirror the eye is behind
    bool stencil = true;          ///< (2) the reflection only inside the mirror's outline
    bool clip_plane = true;       ///< (3) gl_ClipDistance[0] against the mirror plane
    bool flip_front_face = true;  ///< (3) glFrontFace(GL_CW) while the reflection matrix is on
    bool mirror_depth = true;     ///< (4) the mirror writes its depth before the rest of the scene
  };

  /// draw_sorted with the mirrors of settings.mirrors: for each mirror the eye is in front of, its
  /// outline into the stencil, the reflected scene (opaque, then `mirror_orders[i]`: the translucent
  /// order for the mirrored eye, normally back_to_front_triangles at view_of(mirrored_camera())), the
  /// mirror's depth and colour; then the scene as draw_sorted draws it with `order`. One bounce: a
  /// mirror is not drawn in another's reflection. Throws std::invalid_argument unless mirror_orders
  /// has one order per mirror.
  RenderResult draw_sorted_mirrored(const BspModel& model, const Camera& camera,
                                    const std::vector<uint32_t>& order,
                                    const std::vector<std::vector<uint32_t>>& mirror_orders,
                                    const RenderSettings& settings, const MirrorSteps& steps);
  RenderResult draw_sorted_mirrored(const BspModel& model, const Camera& camera,
                                    const std::vector<uint32_t>& order,
                                    const std::vector<std::vector<uint32_t>>& mirror_orders,
                                    const RenderSettings& settings) {
    return draw_sorted_mirrored(model, camera, order, mirror_orders, settings, MirrorSteps{});
  }

  /// Every triangle, translucent ones included, as opaque: depth test and writes on, no blending,
  /// each fragment writing its shaded colour (premultiplied where the mode is) with alpha 1.
  RenderResult draw_depth_buffered(const BspModel& model, const Camera& camera,
                                   const RenderSettings& settings);

  /// Exact back-to-front depth peeling (Mammen 1989). Passes = layers + 1 (the last one finds nothing),
  /// unless `max_layers` stops it first (then passes = max_layers and the nearest layers are missing).
  /// Known limit: fragments at exactly equal depth in one pixel (coplanar overlapping triangles) peel
  /// as one layer, so only one of them is composited.
  RenderResult peel_back_to_front(const BspModel& model, const Camera& camera, const RenderSettings& settings,
                                  int max_layers = 64);

  /// Front-to-back peeling of at most `layers` layers (Everitt 2001), composited with the "under"
  /// operator, then over the opaque image; the layers behind the k-th are dropped. Stops early (passes
  /// = layers found + 1) when a pass finds nothing. Composites in float, rounding once at the end.
  RenderResult peel_front_to_back(const BspModel& model, const Camera& camera, const RenderSettings& settings,
                                  int layers);

  /// Multiple depths per pixel: per-pixel linked lists (an A-buffer after L. Carpenter, "The A-buffer,
  /// an antialiased hidden surface method", SIGGRAPH 1984, built on the GPU as in J. C. Yang, J. Hensley,
  /// H. Gruen, N. Thibieroz, "Real-time concurrent linked list construction on the GPU", EGSR 2010).
  /// One geometry pass appends every translucent fragment in front of the opaque depth to a node pool
  /// (a shader storage buffer and an atomic counter); a resolve pass sorts each pixel's list by depth
  /// and composites it. `layers_per_pixel` > 0 sizes the pool to that many nodes per pixel on average
  /// (one pass); 0 sizes it from the scene with a counting pass first (two passes). Fragments that do
  /// not fit the pool, or beyond 64 in one pixel, are dropped and counted in stats.overflow.
  RenderResult abuffer(const BspModel& model, const Camera& camera, const RenderSettings& settings,
                       double layers_per_pixel = 0.0);

  /// Weighted blended order-independent transparency (McGuire and Bavoil 2013): one geometry pass sums
  /// weighted premultiplied colour and the product of transmittances, one composite pass normalises.
  /// Approximate wherever layers overlap (the weight only approximates the order); see
  /// weighted_blended_oit.cpp for the weight and its dependence on the scene's scale.
  RenderResult weighted_blended(const BspModel& model, const Camera& camera, const RenderSettings& settings);

  /// Dual depth peeling (Bavoil and Myers 2008): each pass peels the nearest and the farthest remaining
  /// layer. Exact like peel_back_to_front (the same equal-depth limit), in about half the passes: an
  /// initial depth pass, then ceil(layers / 2) passes, then one that finds nothing (occlusion query),
  /// unless `max_passes` stops it first.
  RenderResult peel_dual(const BspModel& model, const Camera& camera, const RenderSettings& settings,
                         int max_passes = 64);

  /// Drops every cached upload and texture.
  void forget_models();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Translucent fragments per pixel, counted on the CPU: the model is projected with the renderer's
/// matrices and each translucent triangle is rasterised at pixel centres (top-left fill rule) in front
/// of the opaque triangles' depth. Returns the maximum over pixels; `per_pixel` (optional) receives
/// width*height counts, row 0 at the top. For N parallel quads, peel_back_to_front makes
/// depth_complexity + 1 passes (unless some overlap at equal depth, see peel_back_to_front).
int depth_complexity(const BspModel& model, const Camera& camera, const RenderSettings& settings,
                     std::vector<uint32_t>* per_pixel = nullptr);

/// The exact CPU reference (ray_cast.cpp): a ray through each of `samples` x `samples` points of every
/// pixel (1: the pixel centre), all hits found with CGAL's AABB tree, depths and attributes in double,
/// the nearest opaque hit ending the ray, translucent hits in front of it composited far to near with
/// exactly the blend equations above (each step clamped to [0, 1] like the RGBA8 target), alpha textures
/// sampled as GL samples them, rounded to 8 bits once. A sample on an edge shared by two triangles
/// belongs to one of them (the rasteriser's top-left rule). Multi-threaded (TBB); needs no GL context.
/// stats.draw_ms is its wall time. Throws std::invalid_argument for samples outside 1..16.
/// settings.mirrors are followed exactly, one bounce (planar_mirror.cpp's rules): a sample in the
/// nearest mirror the eye sees the front of takes the scene reflected through that mirror's plane
/// (clipped to its front, front faces clockwise), the mirror's colour over it, then the scene's hits in
/// front of the mirror.
RenderResult ray_cast(const BspModel& model, const Camera& camera, const RenderSettings& settings,
                      int samples = 1);

// ---- coverage -----------------------------------------------------------------------------------

/// Translucent layers per pixel: how many translucent triangles cover each pixel centre, as the GL
/// rasteriser decides (each drawn flat with additive blending of 1/255, the red channel read back, in
/// front of the opaque triangles' depth). width*height counts, row 0 at the top; exact up to 254,
/// saturated at 255. Only settings.width and height are used.
std::vector<uint8_t> coverage_counts(Renderer& renderer, const BspModel& model, const Camera& camera,
                                     const RenderSettings& settings);

/// Pixels whose layer count differs between `model` (e.g. build_bsp's output) and `reference` (the
/// unsplit input, flat_model()): a crack where the model covers fewer times, double coverage where it
/// covers more. Counted twice:
/// - by the ideal rasteriser (depth_complexity(): double precision, pixel centres, top-left rule, no
///   snapping): fragments that tile their input triangles with matching edges give none, since a
///   shared edge counts once; a missing or overlapping fragment, an unrepaired T-junction or a split
///   point off its edge gives some wherever a pixel centre falls into the gap or the overlap;
/// - by the GPU (coverage_counts(), OSMesa), which snaps vertices to its sub-pixel grid (1/256 pixel on
///   llvmpipe) and so moves every edge through a new vertex by up to that much: it also differs from
///   the ideal count on the unsplit input at a few pixels (gpu_reference_noise), so a GPU count of a
///   few pixels is no sign of a defect.
struct CoverageDefects {
  std::size_t pixels_differing = 0;      ///< ideal rasteriser: pixels whose count differs (fewer + more)
  std::size_t pixels_fewer = 0;          ///< the model covers them fewer times: cracks
  std::size_t pixels_more = 0;           ///< more times: overlaps, double coverage
  std::size_t pixels_covered = 0;        ///< pixels either covers at least once (ideal rasteriser)
  std::size_t gpu_pixels_differing = 0;  ///< the GPU's counts differ
  std::size_t gpu_reference_noise = 0;   ///< the GPU's count of the reference differs from the ideal one
  std::size_t pixels_saturated = 0;      ///< pixels at 255 in a GPU image (those GPU counts are not exact)
  int max_layers = 0;                    ///< the largest ideal count
};
/// `difference` (optional) receives width*height values, model minus reference, ideal counts.
CoverageDefects coverage_defects(Renderer& renderer, const BspModel& reference, const BspModel& model,
                                 const Camera& camera, const RenderSettings& settings,
                                 std::vector<int>* difference = nullptr);

// ---- images -------------------------------------------------------------------------------------

/// Differences between two images of equal size (std::invalid_argument otherwise), over all four
/// channels, in 0-255 units. psnr = 20 log10(255 / rmse), +infinity for identical images.
struct ImageMetrics {
  int max_abs = 0;    ///< largest channel difference
  double rmse = 0.0;  ///< root mean square channel difference
  double psnr = std::numeric_limits<double>::infinity();
  double frac_gt1 = 0.0;  ///< share of pixels whose largest channel difference is > 1
  double frac_gt2 = 0.0;  ///< ... > 2
  double frac_gt8 = 0.0;  ///< ... > 8
};
ImageMetrics compare_images(const Image& a, const Image& b);

/// Per pixel, the largest channel difference d as a colour: black for 0, dark blue for 1-2, then a ramp
/// green (3) -> yellow -> red -> white (255, via d scaled logarithmically). Opaque.
Image diff_heat_map(const Image& a, const Image& b);

/// Images side by side, `columns` per row (0: all in one row), each with its label printed above it in a
/// built-in 5x7 font (letters, drawn as capitals, digits and ":-._ "). Cells are as large as the largest
/// image.
Image contact_sheet(const std::vector<Image>& images, const std::vector<std::string>& labels,
                    int columns = 0);

/// Writes an 8-bit RGBA PNG atomically (a temporary file in the same folder, renamed when complete).
/// Throws std::runtime_error naming the path.
void write_png(const std::string& path, const Image& image);
/// Reads any PNG libpng understands, converted to RGBA8. Throws std::runtime_error naming the path.
Image read_png(const std::string& path);

// ---- methods and comparisons --------------------------------------------------------------------

/// Method names: "bsp", "unsorted", "object", "triangle" (runtime orders; bsp draws the BSP model, the
/// others the original), "peel" (peel_back_to_front on the original), "peel-front:K" (K >= 1 layers),
/// "peel-dual" (peel_dual), "abuffer" or "abuffer:K" (abuffer sized from the scene, or K nodes per pixel
/// on average, K a positive number), "wboit" (weighted_blended), "raycast" or "raycast:N" (ray_cast
/// with N x N samples per pixel, 1..16). Every method but bsp draws the original. Throws
/// std::invalid_argument for anything else. Every method is called by name through render_method(),
/// which returns its image, time and counters, so a study can put any of them against any reference.
void check_method_name(const std::string& method);
/// True for "bsp": the only method that needs the BSP model.
bool method_needs_bsp(const std::string& method);

struct MethodResult {
  Image image;
  double order_ms = 0.0;  ///< CPU time of back_to_front_triangles (0 for peeling)
  DrawStats stats;
};

/// All method names, parameterised ones with a typical parameter: what --help and studies list.
std::vector<std::string> method_names();

/// Renders one method. `bsp` may be null unless method_needs_bsp(method). `max_layers` caps "peel".
MethodResult render_method(Renderer& renderer, const std::string& method, const BspModel& original,
                           const BspModel* bsp, const Camera& camera, const RenderSettings& settings,
                           int max_layers = 64);

/// render_method once untimed when `warm_up` (llvmpipe compiles shaders on first use, and the model is
/// uploaded), then `runs` times (at least once): the last image, with the fastest order_ms and draw_ms
/// (every run draws the same pixels; the fastest is the least disturbed by other work on the machine).
MethodResult measure_method(Renderer& renderer, const std::string& method, const BspModel& original,
                            const BspModel* bsp, const Camera& camera, const RenderSettings& settings,
                            int max_layers, bool warm_up, int runs);

/// GPU memory of `model` as the renderer uploads it: one vertex of 15 floats per triangle corner, and an
/// index buffer of the translucent triangles (what a sorted draw refills each frame). Add
/// DrawStats::gpu_bytes for the method's own targets.
std::size_t model_gpu_bytes(const BspModel& model);

struct CompareOptions {
  std::vector<std::string> methods{"bsp", "unsorted", "object", "triangle", "peel-front:4"};
  std::string reference = "peel";  ///< any method name; its row comes first in the result
  Camera camera;
  RenderSettings settings;
  std::string out_dir;  ///< where the pictures and metrics.json go; empty: write nothing
  int max_layers = 64;  ///< cap of "peel"
  bool warm_up = true;  ///< draw each method once untimed first: llvmpipe compiles shaders on first use
  int timed_runs = 3;   ///< timed draws per method (>= 1); the fastest order_ms and draw_ms are reported
};

struct CompareRow {
  std::string name;
  double order_ms = 0.0;
  double draw_ms = 0.0;
  int passes = 0;
  std::size_t triangles = 0;
  ImageMetrics metrics;                     ///< against the reference (zero for the reference itself)
  std::size_t fragments = 0, overflow = 0;  ///< DrawStats' (abuffer)
  /// The bsp row's model under a split budget (budget_stats): unresolved nodes > 0 only then.
  std::size_t unresolved_nodes = 0, unresolved_triangles = 0;
  double growth = 0.0;
};

/// What a split budget (BuildOptions::max_growth) left in a BSP model: its unresolved leaves
/// (BspNode::unresolved), the triangles in them, and the growth (translucent triangles over the
/// translucent input triangles of BuildInfo; 0 when the model does not record them).
struct BudgetStats {
  std::size_t unresolved_nodes = 0, unresolved_triangles = 0;
  double growth = 0.0;
};
BudgetStats budget_stats(const BspModel& model);

/// The row of method `name`: the counters of `r`, and its image compared with `reference`.
CompareRow compare_row(const std::string& name, const MethodResult& r, const Image& reference);

/// Renders the reference and every method (the reference once, first, even when it is also listed),
/// compares each with the reference, and when out_dir is set writes (creating the folder):
///   <method>.png, diff-<method>.png (heat map against the reference), sheet.png (two rows: the
///   images left to right in row order, labelled, then their diff maps), metrics.json:
///   {"reference": "peel", "size": [W, H], "methods": [{"name", "order_ms", "draw_ms", "passes",
///    "triangles", "max_abs", "rmse", "psnr", "frac_gt1", "frac_gt2", "frac_gt8"}]}
///   (psnr is null when infinite; abuffer rows add "fragments" and "overflow"; the bsp row of a model
///   with unresolved nodes adds "growth", "unresolved_nodes" and "unresolved_triangles"). File names use
///   the method
///   name as given ("peel-front:4.png").
std::vector<CompareRow> compare_methods(const BspModel& original, const BspModel& bsp,
                                        const CompareOptions& options);

/// The metrics.json text for rows produced with `options` (what compare_methods writes).
std::string compare_json(const std::vector<CompareRow>& rows, const CompareOptions& options);

/// A fixed-width table, one line per row: method, order ms, draw ms, passes, triangles, max error,
/// RMSE, % of pixels off by > 2. Ends with a newline.
std::string format_compare_table(const std::vector<CompareRow>& rows);

}  // namespace lucent
