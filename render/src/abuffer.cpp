// Multiple depths per pixel: per-pixel linked lists on the GPU, after J. C. Yang, J. Hensley, H. Gruen and
// N. Thibieroz, "Real-time concurrent linked list construction on the GPU", EGSR 2010 (an A-buffer in the
// sense of L. Carpenter, "The A-buffer, an antialiased hidden surface method", SIGGRAPH 1984).
//
// One geometry pass appends every translucent fragment in front of the opaque depth to a node pool: an
// atomic counter hands out node indices, and an atomic exchange on the pixel's head pointer links the
// node in front of the pixel's list (GL 4.3 shader storage buffers). Each node keeps the fragment's
// front-to-back values (premultiplied contribution P, transmittance t, coverage, alpha transmittance, as
// peel_front_to_back uses them) and its depth. A full-screen resolve pass walks each pixel's list into
// a local array, sorts it by depth (insertion sort; equal depths keep an arbitrary order) and composites
// it with the "under" operator; the sums then go over the opaque image exactly as in
// front-to-back peeling. The pool holds layers_per_pixel x pixels nodes, or, with layers_per_pixel 0,
// exactly as many as a counting pass (the same geometry pass, storing nothing) finds. Fragments past the
// pool's end and past 64 in one pixel are dropped and counted (stats.overflow), never silently.
#include <cmath>
#include <stdexcept>

#include "renderer_impl.hpp"

namespace lucent {

namespace glsl {

// The list storage both programs see: the node pool and the head image.
#define LUCENT_ABUFFER_STORAGE                                                  \
  "struct ABufferNode { vec4 value; vec2 alpha; float depth; uint next; };\n"   \
  "layout(std430, binding = 1) buffer ABufferNodes { ABufferNode nodes[]; };\n" \
  "layout(binding = 0, r32ui) uniform coherent uimage2D u_abuffer_heads;\n"

const char* const kABufferAppend = LUCENT_ABUFFER_STORAGE R"(
layout(binding = 0, offset = 0) uniform atomic_uint u_abuffer_count;
uniform uint u_abuffer_capacity;
uniform int u_abuffer_store;
uniform int u_width;
void abuffer_append(ivec2 px, float z, vec4 f0, vec4 f1) {
  // Helper invocations (the rest of a 2x2 quad outside the triangle) must not append: llvmpipe runs
  // their atomics.
  if (gl_HelperInvocation || gl_SampleMaskIn[0] == 0) return;
  uint i = atomicCounterIncrement(u_abuffer_count);
  if (u_abuffer_store == 0 || i >= u_abuffer_capacity) return;
  nodes[i].value = f0;
  nodes[i].alpha = vec2(f1.r, f1.a);
  nodes[i].depth = z;
  nodes[i].next = imageAtomicExchange(u_abuffer_heads, px, i);
}
)";

const char* const kABufferResolve = LUCENT_ABUFFER_STORAGE R"(
layout(binding = 0, offset = 4) uniform atomic_uint u_abuffer_dropped;
uniform int u_width;
const int kMaxFragments = 64;
void abuffer_resolve(ivec2 px) {
  // Helper invocations write nothing, so they skip the walk. They must: llvmpipe (Mesa 22.3) clips the
  // full-screen triangle to the viewport and draws it as two, and where helpers of the 2x2 quads along
  // that diagonal walked their lists too, the covered pixels beside them composited wrong sums (0.6% of
  // the pixels of spot.obj at 256 x 256, all on the diagonal; peel and the ray cast agree there).
  if (gl_HelperInvocation) {
    o_color = vec4(0.0, 0.0, 0.0, 1.0);
    o_extra = vec4(0.0, 0.0, 0.0, 1.0);
    return;
  }
  vec4 value[kMaxFragments];
  vec2 alpha[kMaxFragments];
  float depth[kMaxFragments];
  int n = 0;
  for (uint i = imageLoad(u_abuffer_heads, px).r; i != 0xffffffffu; i = nodes[i].next) {
    if (n == kMaxFragments) { atomicCounterIncrement(u_abuffer_dropped); continue; }
    value[n] = nodes[i].value;
    alpha[n] = nodes[i].alpha;
    depth[n] = nodes[i].depth;
    ++n;
  }
  for (int k = 1; k < n; ++k) {
    vec4 v = value[k];
    vec2 a = alpha[k];
    float d = depth[k];
    int j = k - 1;
    while (j >= 0 && depth[j] > d) {
      value[j + 1] = value[j];
      alpha[j + 1] = alpha[j];
      depth[j + 1] = depth[j];
      --j;
    }
    value[j + 1] = v;
    alpha[j + 1] = a;
    depth[j + 1] = d;
  }
  vec3 c = vec3(0.0);
  float t = 1.0, coverage = 0.0, t_alpha = 1.0;
  for (int k = 0; k < n; ++k) {
    c += t * value[k].rgb;
    t *= value[k].a;
    coverage += t_alpha * alpha[k].x;
    t_alpha *= alpha[k].y;
  }
  o_color = vec4(c, t);
  o_extra = vec4(coverage, 0.0, 0.0, t_alpha);
}
)";

#undef LUCENT_ABUFFER_STORAGE

}  // namespace glsl

namespace {

constexpr std::size_t kNodeBytes = 32;  // vec4 value, vec2 alpha, float depth, uint next (std430)

}  // namespace

void Renderer::Impl::ensure_abuffer(std::size_t capacity) {
  const std::size_t pixels = std::size_t(width) * std::size_t(height);
  if (!abuffer_counter) {
    gl::GenBuffers(1, &abuffer_nodes);
    gl::GenBuffers(1, &abuffer_counter);
    gl::BindBuffer(GL_ATOMIC_COUNTER_BUFFER, abuffer_counter);
    gl::BufferData(GL_ATOMIC_COUNTER_BUFFER, 8, nullptr, GL_DYNAMIC_DRAW);
  }
  if (pixels != abuffer_pixels) {
    if (abuffer_heads) gl::DeleteTextures(1, &abuffer_heads);
    abuffer_heads = make_texture(GL_R32UI, width, height, GL_RED_INTEGER, GL_UNSIGNED_INT);
    abuffer_pixels = pixels;
  }
  if (capacity > abuffer_capacity) {
    gl::BindBuffer(GL_SHADER_STORAGE_BUFFER, abuffer_nodes);
    gl::BufferData(GL_SHADER_STORAGE_BUFFER, GLsizeiptr(capacity * kNodeBytes), nullptr, GL_DYNAMIC_COPY);
    abuffer_capacity = capacity;
  }
}

void Renderer::Impl::release_abuffer() {
  if (!abuffer_counter) return;
  if (abuffer_heads) gl::DeleteTextures(1, &abuffer_heads);
  gl::DeleteBuffers(1, &abuffer_nodes);
  gl::DeleteBuffers(1, &abuffer_counter);
  abuffer_heads = abuffer_nodes = abuffer_counter = 0;
  abuffer_pixels = abuffer_capacity = 0;
}

RenderResult Renderer::abuffer(const BspModel& model, const Camera& camera, const RenderSettings& settings,
                               double layers_per_pixel) {
  if (!(layers_per_pixel >= 0.0) || layers_per_pixel > 4096.0)
    throw std::invalid_argument("abuffer: layers per pixel must be in 0..4096");
  Impl& r = *impl_;
  gl::ensure_context();
  r.resize(settings.width, settings.height);
  const std::size_t pixels = std::size_t(settings.width) * std::size_t(settings.height);
  std::size_t capacity = std::size_t(std::ceil(layers_per_pixel * double(pixels)));
  r.ensure_abuffer(std::max<std::size_t>(capacity, 1));
  const Impl::TimedFrame frame = r.begin_timed_frame(model, camera, settings);
  const Impl::GpuModel& gpu = frame.gpu;
  RenderResult result;
  result.stats.triangles = frame.opaque_triangles;

  gl::BindImageTexture(0, r.abuffer_heads, 0, GL_FALSE, 0, GL_READ_WRITE, GL_R32UI);
  gl::BindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, r.abuffer_nodes);
  gl::BindBufferBase(GL_ATOMIC_COUNTER_BUFFER, 0, r.abuffer_counter);
  uint32_t counters[2] = {0, 0};  // fragments appended (stored or not), fragments past 64 in a pixel
  auto geometry_pass = [&](bool store) {
    gl::BufferSubData(GL_ATOMIC_COUNTER_BUFFER, 0, sizeof counters, counters);
    gl::BindFramebuffer(GL_FRAMEBUFFER, r.layer_fbo);
    gl::Disable(GL_DEPTH_TEST);
    gl::DepthMask(GL_FALSE);
    gl::ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    gl::UseProgram(r.program);
    gl::Uniform1i(r.uniform(false, "u_pass"), kPassABuffer);
    gl::Uniform1i(r.uniform(false, "u_abuffer_store"), store ? 1 : 0);
    gl::Uniform1ui(r.uniform(false, "u_abuffer_capacity"),
                   GLuint(std::min<std::size_t>(capacity, 0xffffffffu)));
    gl::Uniform1i(r.uniform(false, "u_width"), settings.width);
    gl::ActiveTexture(GL_TEXTURE2);
    gl::BindTexture(GL_TEXTURE_2D, r.main_depth);
    gl::BindVertexArray(gpu.vao);
    r.draw_model_range(gpu, 0, gpu.translucent, settings, false);
    gl::ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl::DepthMask(GL_TRUE);
    gl::MemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_ATOMIC_COUNTER_BARRIER_BIT |
                      GL_BUFFER_UPDATE_BARRIER_BIT);
    result.stats.passes += 1;
    result.stats.triangles += gpu.translucent;
    uint32_t appended = 0;
    gl::GetBufferSubData(GL_ATOMIC_COUNTER_BUFFER, 0, 4, &appended);
    return std::size_t(appended);
  };

  std::size_t appended = 0;
  if (gpu.translucent > 0) {
    if (layers_per_pixel == 0.0) {
      // Sized from the scene: count first, then grow the pool to fit (allocation is part of this variant).
      capacity = geometry_pass(false);
      r.ensure_abuffer(std::max<std::size_t>(capacity, 1));
      gl::BindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, r.abuffer_nodes);
    }
    const GLuint none = 0xffffffffu;
    gl::ClearTexImage(r.abuffer_heads, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &none);
    gl::MemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    appended = geometry_pass(true);
  } else {
    const GLuint none = 0xffffffffu;
    gl::ClearTexImage(r.abuffer_heads, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &none);
    gl::BufferSubData(GL_ATOMIC_COUNTER_BUFFER, 0, sizeof counters, counters);
    gl::MemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  }

  // Resolve into the front-to-back sums, then over the opaque image. Units 3 and 4 must not hold the
  // accumulation targets while they are drawn into.
  gl::BindFramebuffer(GL_FRAMEBUFFER, r.accum_fbo);
  gl::Disable(GL_DEPTH_TEST);
  gl::Disable(GL_BLEND);
  for (GLenum unit : {GL_TEXTURE3, GL_TEXTURE4}) {
    gl::ActiveTexture(unit);
    gl::BindTexture(GL_TEXTURE_2D, 0);
  }
  gl::UseProgram(r.composite_program);
  gl::Uniform1i(r.uniform(true, "u_width"), settings.width);
  r.draw_full_screen(kCompositeABuffer, 0);
  gl::MemoryBarrier(GL_ATOMIC_COUNTER_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
  r.composite_under_opaque();
  gl::GetBufferSubData(GL_ATOMIC_COUNTER_BUFFER, 0, sizeof counters, counters);
  const std::size_t stored = std::min(appended, capacity);
  result.stats.fragments = stored - std::min<std::size_t>(stored, counters[1]);
  result.stats.overflow = (appended - stored) + counters[1];
  result.stats.gpu_bytes = pixels * 4 + capacity * kNodeBytes + 8;
  r.end_timed_frame(result, frame.start, "abuffer");
  return result;
}

}  // namespace lucent
