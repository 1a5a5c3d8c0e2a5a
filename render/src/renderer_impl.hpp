// Internal: the state one Renderer keeps on the GL side, shared by its passes (draw_passes.cpp,
// depth_peel.cpp, front_to_back_peel.cpp). renderer.cpp owns the set-up, uploads and readback.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "frame.hpp"
#include "gl_functions.hpp"
#include "lucent/render.hpp"

namespace lucent {

/// What the fragment shader writes (uniform u_pass).
enum PassKind : int {
  kPassOpaque = 0,         ///< (c, 1), no blending
  kPassBlend = 1,          ///< the mode's (colour, alpha) for the blend unit
  kPassDepthBuffered = 2,  ///< translucent drawn as opaque: (mode colour, 1)
  kPassPeelBack = 3,       ///< Mammen layer: discard z >= previous layer; mode colour + mode id
  kPassPeelFront = 4,      ///< Everitt layer: discard z <= previous layer or behind opaque; (P, t)
  // The passes below discard fragments behind the opaque depth (u_opaque_depth) first.
  kPassABuffer = 5,   ///< count (u_store 0) or append (u_store 1) the fragment to its pixel's list
  kPassWboit = 6,     ///< weighted sums: (w P, w (1 - t)) and (additive P, t)
  kPassDualInit = 7,  ///< (-z, z) for MAX blending: the nearest and farthest depth
  kPassDualPeel = 8,  ///< one dual-peel pass: next depths, front layer (P, t), back layer
};

/// What the full-screen shader does (uniform u_composite).
enum CompositeKind : int {
  kCompositeLayer = 0,        ///< copy the peeled layer where its mode is u_mode (blended by the caller)
  kCompositeAccumulate = 1,   ///< pass the front layer's (P, t) to both targets, blended "under"
  kCompositeFinalColor = 2,   ///< (C, T) of the front-to-back sum, blended (ONE, SRC_ALPHA)
  kCompositeFinalAlphaT = 3,  ///< alpha = T_alpha, blended (ZERO, SRC_ALPHA)
  kCompositeFinalAlphaC = 4,  ///< alpha = coverage, blended (ONE, ONE)
  kCompositeABuffer = 5,      ///< sort and composite each pixel's list into (C, T) and the alpha sums
  kCompositeWboit = 6,        ///< normalise the weighted sums into (C, T) and the alpha sums
  kCompositeDualBack = 7,     ///< copy the dual pass's back layer where its mode is u_mode
};

/// GLSL functions of the methods, linked into the draw and composite programs (renderer.cpp).
namespace glsl {
extern const char* const kABufferAppend;    ///< abuffer.cpp: abuffer_append()
extern const char* const kABufferResolve;   ///< abuffer.cpp: abuffer_resolve()
extern const char* const kWboitAccumulate;  ///< weighted_blended_oit.cpp: wboit_accumulate()
extern const char* const kDualPeel;         ///< dual_depth_peel.cpp: dual_peel()
}  // namespace glsl

/// A contiguous stretch of triangles that share the GL state (blend mode, texture).
struct DrawRun {
  uint32_t first = 0;  ///< first triangle position (in the order, or in the model)
  uint32_t count = 0;
  int mode = 0;        ///< BlendMode value
  GLuint texture = 0;  ///< 0: untextured
};

using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct Renderer::Impl {
  struct GpuModel {
    uint64_t hash = 0;
    uint64_t last_use = 0;
    GLuint vao = 0, vbo = 0;
    uint32_t triangles = 0, translucent = 0;
    std::vector<uint8_t> triangle_mode;     ///< object's blend mode, per triangle
    std::vector<GLuint> triangle_texture;   ///< object's texture (0: none), per triangle
    std::vector<uint32_t> triangle_object;  ///< BspModel::triangle_object (for per-object settings)
  };

  std::vector<GpuModel> models;
  uint64_t use_counter = 0;
  std::map<std::string, GLuint> textures;
  /// Sampler objects by wrap mode along u and v (TextureWrap), made on first use: an object's wrap
  /// modes come with the settings of a draw, not with the uploaded model.
  GLuint samplers[3][3] = {};

  GLuint program = 0, composite_program = 0, empty_vao = 0, index_buffer = 0, query = 0;
  std::map<std::string, GLint> uniforms;  ///< "p:name" for program, "c:name" for composite

  int width = 0, height = 0;
  GLuint main_fbo = 0, main_color = 0, main_depth = 0;                     ///< RGBA8 + DEPTH32F_STENCIL8
  GLuint layer_fbo = 0, layer_color[2] = {0, 0}, layer_depth[2] = {0, 0};  ///< RGBA32F x2, DEPTH32F x2
  GLuint accum_fbo = 0, accum_color[2] = {0, 0};  ///< RGBA32F x2 (front-to-back sums)

  GLuint dual_fbo = 0, dual_color[5] = {0, 0, 0, 0, 0};  ///< RGBA32F: depths x2, front x2, back
  int dual_width = 0, dual_height = 0;
  GLuint abuffer_heads = 0, abuffer_nodes = 0, abuffer_counter = 0;  ///< SSBOs and the atomic counters
  std::size_t abuffer_pixels = 0, abuffer_capacity = 0;

  std::vector<uint32_t> index_scratch;
  std::vector<DrawRun> run_scratch;

  Impl();
  ~Impl();

  const GpuModel& upload(const BspModel& model);
  GLuint texture(const std::string& path);
  void resize(int w, int h);

  GLint uniform(bool composite, const char* name);

  /// A frame whose clock is running: what begin_timed_frame set up.
  struct TimedFrame {
    const GpuModel& gpu;
    Clock::time_point start;       ///< draw_ms counts from here
    std::size_t opaque_triangles;  ///< drawn by begin_frame
  };
  /// Makes the context current, uploads the model and sizes the targets (outside the clock: allocation
  /// is not drawing), waits for the GPU, starts the clock, then runs begin_frame.
  /// What draw_sorted_mirrored asks begin_frame to draw before the scene (planar_mirror.cpp).
  struct MirrorPass {
    const std::vector<std::vector<uint32_t>>& orders;  ///< per mirror, the reflected translucent order
    const MirrorSteps& steps;
    std::size_t triangles = 0;  ///< what the reflections drew (written by draw_mirrors)
  };
  TimedFrame begin_timed_frame(const BspModel& model, const Camera& camera, const RenderSettings& settings,
                               MirrorPass* mirrors = nullptr);
  /// Waits for the GPU, stops the clock into result.stats.draw_ms, checks for GL errors (naming `step`)
  /// and reads the image back into result.image.
  void end_timed_frame(RenderResult& result, Clock::time_point start, const char* step);

  /// Binds the main FBO, clears it to the background, sets the camera and shading uniforms, and draws
  /// the opaque triangles. Returns the opaque triangle count.
  /// With `mirrors`, draws the reflections (draw_mirrors) before the opaque triangles; without, the
  /// settings must have no mirrors (std::invalid_argument).
  std::size_t begin_frame(const BspModel& model, const GpuModel& gpu, const Camera& camera,
                          const RenderSettings& settings, MirrorPass* mirrors = nullptr);
  /// u_mvp, u_eye, u_forward (relative to the model origin) and u_clip_plane.
  void set_view(const glm::dmat4& view_projection, const glm::dvec3& eye, const glm::dvec3& forward,
                const glm::dvec4& clip_plane);
  /// The opaque triangles, back faces culled when settings.cull_back_faces (front: clockwise on screen
  /// when `clockwise_front`, as in a reflection; else counter-clockwise).
  void draw_opaque(const GpuModel& gpu, const RenderSettings& settings, bool clockwise_front);
  /// The mirror passes, in the order of planar_mirror.cpp, for every mirror of settings.mirrors.
  void draw_mirrors(const BspModel& model, const GpuModel& gpu, const Camera& camera,
                    const detail::FrameTransform& frame, const RenderSettings& settings, MirrorPass& pass);
  GLuint mirror_vao = 0, mirror_vbo = 0;
  /// draw_sorted's frame (draw_passes.cpp): begin_frame (with the mirror passes when `mirrors`), then
  /// the translucent triangles of `order`, blended.
  RenderResult sorted_frame(const BspModel& model, const Camera& camera, const std::vector<uint32_t>& order,
                            const RenderSettings& settings, MirrorPass* mirrors);
  int effective_mode(const GpuModel& gpu, uint32_t triangle, const RenderSettings& settings) const;
  /// Runs over triangles [first, first + count) of the model, drawn with glDrawArrays.
  void draw_model_range(const GpuModel& gpu, uint32_t first, uint32_t count, const RenderSettings& settings,
                        bool set_blend);
  /// Runs over `order` (translucent triangle ids), drawn through the index buffer.
  void draw_order(const GpuModel& gpu, const std::vector<uint32_t>& order, const RenderSettings& settings,
                  bool set_blend);
  /// State of one run (triangles sharing texture, alpha cut-off and, with `blend_per_run`, mode): u_mode,
  /// u_textured, u_alpha_cutoff, `tex` on unit 0, and the mode's blend function when `blend_per_run`.
  void use_run(int mode, GLuint tex, bool blend_per_run, float alpha_cutoff = 0.0f,
               std::array<TextureWrap, 2> wrap = {TextureWrap::Repeat, TextureWrap::Repeat});
  GLuint sampler(std::array<TextureWrap, 2> wrap);
  static std::array<TextureWrap, 2> texture_wrap(const GpuModel& gpu, uint32_t triangle,
                                                 const RenderSettings& settings);
  static float alpha_cutoff(const GpuModel& gpu, uint32_t triangle, const RenderSettings& settings);
  /// Whether the triangle's back face is culled: opaque, and cull_back_faces or its object's
  /// cull_back_objects entry.
  static bool culled(const GpuModel& gpu, uint32_t triangle, const RenderSettings& settings);
  void draw_full_screen(int composite, int mode);

  /// Starts one peel layer: binds the layer FBO with `depth` as its depth target and depth writes on (the
  /// caller clears it next), and the draw program with u_pass = `pass`.
  void begin_peel_layer(GLuint depth, PassKind pass);
  /// Draws every translucent triangle into the layer target, depth test `depth_func`, blending off,
  /// `previous` (the depth to peel past) on unit 1, under an ANY_SAMPLES_PASSED query, and counts the
  /// pass and its triangles in `stats`. Returns whether any sample passed: false means peeling is done.
  bool peel_layer(const GpuModel& gpu, const RenderSettings& settings, GLenum depth_func, GLuint previous,
                  DrawStats& stats);
  /// Binds `fbo` for full-screen composites: depth test off, blending on with GL_FUNC_ADD (the caller
  /// sets the function), `source0` and `source1` on units 3 and 4 (u_layer0, u_layer1).
  void begin_composite(GLuint fbo, GLuint source0, GLuint source1);

  /// Over the opaque image in the main FBO, what accum_fbo holds: rgb = C + T * D (target 0: C, T) and
  /// alpha = coverage + T_alpha * A (target 1: coverage in r, T_alpha in a).
  void composite_under_opaque();
  /// Sizes the dual-peeling targets to the frame (dual_depth_peel.cpp).
  void ensure_dual_targets();
  void release_dual_targets();
  /// Sizes the abuffer's heads to the frame and its pool to `capacity` nodes (abuffer.cpp).
  void ensure_abuffer(std::size_t capacity);
  void release_abuffer();

  static GLuint make_texture(GLenum internal, int w, int h, GLenum format, GLenum type);
  /// Throws RenderError when the bound framebuffer is incomplete.
  static void check_framebuffer(const char* what);

  /// Sets the blend function of a mode for kPassBlend / kCompositeLayer.
  static void set_blend(int mode);
  Image read_back();
};

}  // namespace lucent
