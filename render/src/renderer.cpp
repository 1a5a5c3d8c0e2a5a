// Renderer set-up shared by every pass: shaders, framebuffers, model and texture uploads, the opaque
// pass, per-run state changes and readback. The passes themselves live in draw_passes.cpp,
// depth_peel.cpp (Mammen 1989), front_to_back_peel.cpp (Everitt 2001), dual_depth_peel.cpp (Bavoil and
// Myers 2008), abuffer.cpp (Yang et al. 2010) and weighted_blended_oit.cpp (McGuire and Bavoil 2013);
// the shader functions of the last three are theirs, linked into the programs here.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "renderer_impl.hpp"

namespace lucent {

namespace {

const char* kVertexShader = R"(#version 450 core
layout(location = 0) in vec3 a_position;  // relative to the model origin
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_color;     // vertex colour x material base colour
layout(location = 3) in vec2 a_uv;
layout(location = 4) in vec3 a_face_normal;
uniform mat4 u_mvp;
uniform vec4 u_clip_plane;  // (0, 0, 0, 1) but in a mirror's reflected pass: nothing is clipped
out vec3 v_position;
out vec3 v_normal;
out vec4 v_color;
out vec2 v_uv;
flat out vec3 v_face_normal;
void main() {
  v_position = a_position;
  v_normal = a_normal;
  v_face_normal = a_face_normal;
  v_color = a_color;
  v_uv = a_uv;
  gl_Position = u_mvp * vec4(a_position, 1.0);
  gl_ClipDistance[0] = dot(u_clip_plane, vec4(a_position, 1.0));
}
)";

// The vertex shader always writes gl_ClipDistance[0] (on this Mesa, glDisable(GL_CLIP_DISTANCE0) is
// ignored once a shader writes it), so u_clip_plane is (0, 0, 0, 1) except in a mirror's pass.
const char* kFragmentShader = R"(#version 450 core
in vec3 v_position;
in vec3 v_normal;
in vec4 v_color;
in vec2 v_uv;
flat in vec3 v_face_normal;
uniform int u_pass;          // PassKind
uniform int u_mode;          // BlendMode
uniform int u_shading;       // 0 flat, 1 lit
uniform int u_textured;
uniform int u_orthographic;
uniform int u_has_prev;
uniform vec3 u_eye;          // relative to the model origin
uniform vec3 u_forward;
uniform vec3 u_light;
uniform float u_ambient;
uniform float u_alpha_cutoff;  // > 0: alpha test of opaque (MASK) triangles
uniform sampler2D u_texture;
uniform sampler2D u_prev_depth;
uniform sampler2D u_opaque_depth;
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_extra;
layout(location = 2) out vec4 o_extra2;
layout(location = 3) out vec4 o_extra3;
)";

// After the methods' functions (abuffer_append, wboit_accumulate, dual_peel; see link()).
const char* kFragmentMain = R"(
void main() {
  float z = gl_FragCoord.z;
  ivec2 px = ivec2(gl_FragCoord.xy);
  if (u_pass == 3 && z >= texelFetch(u_prev_depth, px, 0).r) discard;
  if (u_pass == 4) {
    if (z >= texelFetch(u_opaque_depth, px, 0).r) discard;
    if (u_has_prev != 0 && z <= texelFetch(u_prev_depth, px, 0).r) discard;
  }
  vec4 base = v_color;
  // Explicit level 0: no mipmaps, and implicit derivatives are undefined after a discard.
  if (u_textured != 0) base *= textureLod(u_texture, v_uv, 0.0);
  vec3 n = normalize(v_normal);
  vec3 to_eye = u_orthographic != 0 ? -u_forward : normalize(u_eye - v_position);
  vec3 c = base.rgb;
  if (u_shading == 1) c *= u_ambient + (1.0 - u_ambient) * abs(dot(n, u_light));
  float a = base.a;
  if (u_pass == 0 && u_alpha_cutoff > 0.0 && a < u_alpha_cutoff) discard;
  if (u_pass == 0) { o_color = vec4(c, 1.0); return; }
  vec4 m;  // what the blend unit receives in this mode
  if (u_mode == 1) m = vec4(c * a, a);
  // Transmit uses the face normal: the factor then does not depend on how the builder interpolated
  // vertex normals at split points, so split fragments transmit exactly like the triangle they cut.
  else if (u_mode == 2) m = vec4(c, a * abs(dot(v_face_normal, to_eye)));
  else m = vec4(c, a);
  if (u_pass == 1) { o_color = m; return; }
  if (u_pass == 2) { o_color = vec4(m.rgb, 1.0); return; }
  if (u_pass == 3) { o_color = m; o_extra = vec4(float(u_mode + 1), 0.0, 0.0, 0.0); return; }
  // Front to back: premultiplied contribution P, colour transmittance t (f0), coverage and alpha
  // transmittance (f1.r, f1.a).
  vec4 f0 = vec4(c * a, 1.0 - a), f1 = vec4(a, 0.0, 0.0, 1.0 - a);
  if (u_mode == 2) { f0 = vec4(c, m.a); f1 = vec4(0.0, 0.0, 0.0, 1.0); }
  if (u_mode == 3) { f0 = vec4(c * a, 1.0); f1 = vec4(0.0, 0.0, 0.0, 1.0); }
  if (u_pass == 4) { o_color = f0; o_extra = f1; return; }
  if (z >= texelFetch(u_opaque_depth, px, 0).r) discard;
  if (u_pass == 5) { abuffer_append(px, z, f0, f1); discard; }
  if (u_pass == 6) { wboit_accumulate(f0, u_mode == 3); return; }
  if (u_pass == 7) { o_color = vec4(-z, z, 0.0, 0.0); return; }
  dual_peel(px, z, m, f0, f1);
}
)";

const char* kCompositeVertexShader = R"(#version 450 core
void main() {
  // One triangle covering the viewport.
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
)";

const char* kCompositeFragmentShader = R"(#version 450 core
uniform int u_composite;  // CompositeKind
uniform int u_mode;
uniform sampler2D u_layer0;
uniform sampler2D u_layer1;
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_extra;
)";

// After abuffer_resolve.
const char* kCompositeFragmentMain = R"(
void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec4 l0 = texelFetch(u_layer0, px, 0);
  vec4 l1 = texelFetch(u_layer1, px, 0);
  if (u_composite == 5) {
    abuffer_resolve(px);
  } else if (u_composite == 6) {
    // Weighted blended resolve: the weighted average colour, scaled to the total coverage, plus the
    // additive sum; (C, T) like a front-to-back sum.
    float t = l1.a;
    vec3 average = l0.a > 0.0 ? l0.rgb / l0.a : vec3(0.0);
    o_color = vec4(average * (1.0 - t) + l1.rgb, t);
    o_extra = vec4(1.0 - t, 0.0, 0.0, t);
  } else if (u_composite == 7) {
    if (int(l1.g + 0.5) != u_mode + 1) discard;
    o_color = l0;
  } else if (u_composite == 0) {
    if (int(l1.r + 0.5) != u_mode + 1) discard;
    o_color = l0;
  } else if (u_composite == 1) {
    o_color = l0;
    o_extra = l1;
  } else if (u_composite == 2) {
    o_color = l0;
  } else if (u_composite == 3) {
    o_color = vec4(0.0, 0.0, 0.0, l1.a);
  } else {
    o_color = vec4(0.0, 0.0, 0.0, l1.r);
  }
}
)";

// Throws RenderError with the info log, deleting `object`, when a shader did not compile or a program
// did not link (their status, log and delete calls have the same signatures).
void require_status(GLuint object, GLenum status, PFNGLGETSHADERIVPROC get_status,
                    PFNGLGETSHADERINFOLOGPROC get_log, PFNGLDELETESHADERPROC destroy, const char* what,
                    const char* failed) {
  GLint ok = 0;
  get_status(object, status, &ok);
  if (ok) return;
  char log[2048] = {};
  get_log(object, sizeof log, nullptr, log);
  destroy(object);
  throw RenderError(std::string("shader ") + what + " does not " + failed + ": " + log);
}

GLuint compile(GLenum type, const std::vector<const char*>& sources, const char* what) {
  const GLuint shader = gl::CreateShader(type);
  gl::ShaderSource(shader, GLsizei(sources.size()), sources.data(), nullptr);
  gl::CompileShader(shader);
  require_status(shader, GL_COMPILE_STATUS, gl::GetShaderiv, gl::GetShaderInfoLog, gl::DeleteShader, what,
                 "compile");
  return shader;
}

GLuint link(const char* vs, const std::vector<const char*>& fs, const char* what) {
  const GLuint v = compile(GL_VERTEX_SHADER, {vs}, what);
  const GLuint f = compile(GL_FRAGMENT_SHADER, fs, what);
  const GLuint program = gl::CreateProgram();
  gl::AttachShader(program, v);
  gl::AttachShader(program, f);
  gl::LinkProgram(program);
  gl::DeleteShader(v);
  gl::DeleteShader(f);
  require_status(program, GL_LINK_STATUS, gl::GetProgramiv, gl::GetProgramInfoLog, gl::DeleteProgram, what,
                 "link");
  return program;
}

// 64-bit content hash (multiply-xorshift over 8-byte words), enough to tell models apart in the cache.
struct Hasher {
  uint64_t h = 0x9e3779b97f4a7c15ull;
  void bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    std::size_t i = 0;
    for (; i + 8 <= size; i += 8) {
      uint64_t w;
      std::memcpy(&w, p + i, 8);
      word(w);
    }
    uint64_t tail = 0;
    std::memcpy(&tail, p + i, size - i);
    word(tail ^ (uint64_t(size) << 56));
  }
  void word(uint64_t w) {
    h ^= w + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 32;
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    word(v.size());
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
};

uint64_t model_hash(const BspModel& m) {
  Hasher h;
  h.bytes(m.origin, sizeof m.origin);
  h.vec(m.positions);
  h.vec(m.normals);
  h.vec(m.colors);
  h.vec(m.uvs);
  h.vec(m.indices);
  h.vec(m.triangle_object);
  h.word(m.translucent_triangles);
  for (const BspObject& o : m.objects) {
    h.bytes(o.base_rgba, sizeof o.base_rgba);
    h.word(uint64_t(o.blend) | (uint64_t(o.translucent) << 8));
    h.bytes(o.texture.data(), o.texture.size());
  }
  return h.h;
}

constexpr std::size_t kCachedModels = 4;
constexpr int kVertexFloats = 15;  // position 3, normal 3, colour 4, uv 2, face normal 3

}  // namespace

std::size_t model_gpu_bytes(const BspModel& model) {
  return model.triangle_count() * 3 * kVertexFloats * sizeof(float) +
         std::size_t(model.translucent_triangles) * 3 * sizeof(uint32_t);
}

GLuint Renderer::Impl::make_texture(GLenum internal, int w, int h, GLenum format, GLenum type) {
  GLuint t = 0;
  gl::GenTextures(1, &t);
  gl::BindTexture(GL_TEXTURE_2D, t);
  gl::TexImage2D(GL_TEXTURE_2D, 0, GLint(internal), w, h, 0, format, type, nullptr);
  gl::TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl::TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl::TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl::TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

void Renderer::Impl::check_framebuffer(const char* what) {
  const GLenum status = gl::CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", unsigned(status));
    throw RenderError(std::string("framebuffer ") + what + " incomplete: " + code);
  }
}

// ---- public odds and ends -------------------------------------------------------------------------

const char* shading_name(Shading shading) {
  return shading == Shading::Lit ? "lit" : "flat";
}

Shading parse_shading(const std::string& name) {
  if (name == "flat") return Shading::Flat;
  if (name == "lit") return Shading::Lit;
  throw std::invalid_argument("unknown shading '" + name + "' (expected flat or lit)");
}

const char* blend_name(BlendMode mode) {
  switch (mode) {
    case BlendMode::Over:
      return "over";
    case BlendMode::Premultiplied:
      return "premultiplied";
    case BlendMode::Transmit:
      return "transmit";
    case BlendMode::Additive:
      return "additive";
  }
  return "over";
}

BlendMode parse_blend_name(const std::string& name) {
  if (name == "over") return BlendMode::Over;
  if (name == "premultiplied") return BlendMode::Premultiplied;
  if (name == "transmit") return BlendMode::Transmit;
  if (name == "additive") return BlendMode::Additive;
  throw std::invalid_argument("unknown blend mode '" + name +
                              "' (expected over, premultiplied, transmit or additive)");
}

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

std::string Renderer::gl_version() const {
  gl::ensure_context();
  return reinterpret_cast<const char*>(gl::GetString(GL_VERSION));
}

std::string Renderer::gl_renderer() const {
  gl::ensure_context();
  return reinterpret_cast<const char*>(gl::GetString(GL_RENDERER));
}

void Renderer::forget_models() {
  gl::ensure_context();
  for (auto& m : impl_->models) {
    gl::DeleteBuffers(1, &m.vbo);
    gl::DeleteVertexArrays(1, &m.vao);
  }
  impl_->models.clear();
  for (auto& t : impl_->textures) gl::DeleteTextures(1, &t.second);
  impl_->textures.clear();
  for (auto& row : impl_->samplers)
    for (GLuint& s : row)
      if (s) gl::DeleteSamplers(1, &s), s = 0;
}

// ---- Impl -------------------------------------------------------------------------------------------

Renderer::Impl::Impl() {
  gl::ensure_context();
  program =
      link(kVertexShader,
           {kFragmentShader, glsl::kABufferAppend, glsl::kWboitAccumulate, glsl::kDualPeel, kFragmentMain},
           "draw");
  composite_program =
      link(kCompositeVertexShader, {kCompositeFragmentShader, glsl::kABufferResolve, kCompositeFragmentMain},
           "composite");
  gl::GenVertexArrays(1, &empty_vao);
  gl::GenBuffers(1, &index_buffer);
  gl::GenQueries(1, &query);
  gl::UseProgram(program);
  gl::Uniform1i(uniform(false, "u_texture"), 0);
  gl::Uniform1i(uniform(false, "u_prev_depth"), 1);
  gl::Uniform1i(uniform(false, "u_opaque_depth"), 2);
  gl::UseProgram(composite_program);
  gl::Uniform1i(uniform(true, "u_layer0"), 3);
  gl::Uniform1i(uniform(true, "u_layer1"), 4);
  gl::check("renderer set-up");
}

Renderer::Impl::~Impl() {
  // The context outlives every Renderer; free what this one made so many Renderers do not leak.
  try {
    gl::ensure_context();
  } catch (...) {
    return;
  }
  for (auto& m : models) {
    gl::DeleteBuffers(1, &m.vbo);
    gl::DeleteVertexArrays(1, &m.vao);
  }
  for (auto& t : textures) gl::DeleteTextures(1, &t.second);
  for (auto& row : samplers)
    for (GLuint& s : row)
      if (s) gl::DeleteSamplers(1, &s);
  resize(0, 0);
  release_abuffer();
  release_dual_targets();
  gl::DeleteProgram(program);
  gl::DeleteProgram(composite_program);
  gl::DeleteVertexArrays(1, &empty_vao);
  gl::DeleteBuffers(1, &index_buffer);
  gl::DeleteVertexArrays(1, &mirror_vao);
  gl::DeleteBuffers(1, &mirror_vbo);
  gl::DeleteQueries(1, &query);
}

GLint Renderer::Impl::uniform(bool composite, const char* name) {
  const std::string key = std::string(composite ? "c:" : "p:") + name;
  auto it = uniforms.find(key);
  if (it != uniforms.end()) return it->second;
  const GLint location = gl::GetUniformLocation(composite ? composite_program : program, name);
  uniforms.emplace(key, location);
  return location;
}

void Renderer::Impl::resize(int w, int h) {
  if (w < 0 || h < 0 || w > 16384 || h > 16384)
    throw std::invalid_argument("render: image size " + std::to_string(w) + "x" + std::to_string(h) +
                                " is outside 1..16384");
  if (w == width && h == height) return;
  if (main_fbo) {
    gl::DeleteFramebuffers(1, &main_fbo);
    gl::DeleteFramebuffers(1, &layer_fbo);
    gl::DeleteFramebuffers(1, &accum_fbo);
    gl::DeleteTextures(1, &main_color);
    gl::DeleteTextures(1, &main_depth);
    gl::DeleteTextures(2, layer_color);
    gl::DeleteTextures(2, layer_depth);
    gl::DeleteTextures(2, accum_color);
    main_fbo = layer_fbo = accum_fbo = 0;
  }
  width = w;
  height = h;
  if (w == 0 || h == 0) return;

  main_color = make_texture(GL_RGBA8, w, h, GL_RGBA, GL_UNSIGNED_BYTE);
  main_depth = make_texture(GL_DEPTH32F_STENCIL8, w, h, GL_DEPTH_STENCIL, GL_FLOAT_32_UNSIGNED_INT_24_8_REV);
  for (int i = 0; i < 2; ++i) {
    layer_color[i] = make_texture(GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT);
    layer_depth[i] = make_texture(GL_DEPTH_COMPONENT32F, w, h, GL_DEPTH_COMPONENT, GL_FLOAT);
    accum_color[i] = make_texture(GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT);
  }
  const GLenum two[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};

  gl::GenFramebuffers(1, &main_fbo);
  gl::BindFramebuffer(GL_FRAMEBUFFER, main_fbo);
  gl::FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, main_color, 0);
  gl::FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_TEXTURE_2D, main_depth, 0);
  gl::DrawBuffers(1, two);
  check_framebuffer("main");

  gl::GenFramebuffers(1, &layer_fbo);
  gl::BindFramebuffer(GL_FRAMEBUFFER, layer_fbo);
  gl::FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, layer_color[0], 0);
  gl::FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, layer_color[1], 0);
  gl::FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, layer_depth[0], 0);
  gl::DrawBuffers(2, two);
  check_framebuffer("layer");

  gl::GenFramebuffers(1, &accum_fbo);
  gl::BindFramebuffer(GL_FRAMEBUFFER, accum_fbo);
  gl::FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, accum_color[0], 0);
  gl::FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, accum_color[1], 0);
  gl::DrawBuffers(2, two);
  check_framebuffer("accumulation");
  gl::check("framebuffer set-up");
}

GLuint Renderer::Impl::texture(const std::string& path) {
  auto it = textures.find(path);
  if (it != textures.end()) return it->second;
  Image image;
  try {
    image = read_png(path);
  } catch (const std::exception& e) {
    throw RenderError(std::string("texture: ") + e.what());
  }
  // Row 0 of an Image is the top; GL's t = 0 is the first row uploaded. Flip so that v = 0 is the
  // bottom of the picture, the usual UV convention (OBJ, glTF after its own flip).
  std::vector<uint8_t> flipped(image.rgba.size());
  const std::size_t row = std::size_t(image.width) * 4;
  for (int y = 0; y < image.height; ++y)
    std::memcpy(flipped.data() + std::size_t(image.height - 1 - y) * row,
                image.rgba.data() + std::size_t(y) * row, row);
  GLuint t = 0;
  gl::GenTextures(1, &t);
  gl::BindTexture(GL_TEXTURE_2D, t);
  gl::PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl::TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 flipped.data());
  gl::TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl::TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl::TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  gl::TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  gl::check("texture upload");
  textures.emplace(path, t);
  return t;
}

const Renderer::Impl::GpuModel& Renderer::Impl::upload(const BspModel& model) {
  const uint64_t hash = model_hash(model);
  ++use_counter;
  for (GpuModel& m : models)
    if (m.hash == hash) {
      m.last_use = use_counter;
      return m;
    }

  const std::size_t vertices = model.vertex_count();
  const std::size_t triangles = model.triangle_count();
  if (model.indices.size() != triangles * 3 || model.translucent_triangles > triangles ||
      model.triangle_object.size() != triangles)
    throw std::invalid_argument("render: model has inconsistent triangle arrays");
  const bool has_normals = model.normals.size() == vertices * 3;
  const bool has_colors = model.colors.size() == vertices * 4;
  const bool has_uvs = model.uvs.size() == vertices * 2;

  GpuModel gpu;
  gpu.hash = hash;
  gpu.last_use = use_counter;
  gpu.triangles = uint32_t(triangles);
  gpu.translucent = model.translucent_triangles;
  gpu.triangle_mode.resize(triangles);
  gpu.triangle_texture.resize(triangles);
  gpu.triangle_object = model.triangle_object;

  // One vertex per triangle corner: the material is per object, and an order is then a list of
  // triangle ids whose corners are 3t, 3t+1, 3t+2.
  std::vector<float> data(triangles * 3 * kVertexFloats);
  for (std::size_t t = 0; t < triangles; ++t) {
    const uint32_t object = model.triangle_object[t];
    if (object >= model.objects.size()) throw std::invalid_argument("render: triangle object out of range");
    const BspObject& o = model.objects[object];
    gpu.triangle_mode[t] = o.blend;
    gpu.triangle_texture[t] = o.texture.empty() ? 0 : texture(o.texture);
    uint32_t v[3];
    for (int k = 0; k < 3; ++k) {
      v[k] = model.indices[3 * t + k];
      if (v[k] >= vertices) throw std::invalid_argument("render: vertex index out of range");
    }
    // Face normal, for vertices without one (computed in double from the float positions).
    glm::dvec3 p[3];
    for (int k = 0; k < 3; ++k)
      p[k] =
          glm::dvec3(model.positions[3 * v[k]], model.positions[3 * v[k] + 1], model.positions[3 * v[k] + 2]);
    glm::dvec3 face = glm::cross(p[1] - p[0], p[2] - p[0]);
    const double fl = glm::length(face);
    face = fl > 0.0 ? face / fl : glm::dvec3(0.0, 0.0, 1.0);
    for (int k = 0; k < 3; ++k) {
      float* out = &data[(3 * t + k) * kVertexFloats];
      for (int j = 0; j < 3; ++j) out[j] = model.positions[3 * v[k] + j];
      float n[3] = {float(face.x), float(face.y), float(face.z)};
      if (has_normals) {
        const float* vn = &model.normals[3 * v[k]];
        if (vn[0] * vn[0] + vn[1] * vn[1] + vn[2] * vn[2] > 1e-12f) std::memcpy(n, vn, sizeof n);
      }
      std::memcpy(out + 3, n, sizeof n);
      for (int j = 0; j < 4; ++j) {
        const float vc = has_colors ? float(model.colors[4 * v[k] + j]) / 255.0f : 1.0f;
        out[6 + j] = vc * o.base_rgba[j];
      }
      out[10] = has_uvs ? model.uvs[2 * v[k]] : 0.0f;
      out[11] = has_uvs ? model.uvs[2 * v[k] + 1] : 0.0f;
      out[12] = float(face.x);
      out[13] = float(face.y);
      out[14] = float(face.z);
    }
  }

  gl::GenVertexArrays(1, &gpu.vao);
  gl::GenBuffers(1, &gpu.vbo);
  gl::BindVertexArray(gpu.vao);
  gl::BindBuffer(GL_ARRAY_BUFFER, gpu.vbo);
  gl::BufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
  const GLsizei stride = kVertexFloats * sizeof(float);
  const int sizes[5] = {3, 3, 4, 2, 3}, offsets[5] = {0, 3, 6, 10, 12};
  for (GLuint a = 0; a < 5; ++a) {
    gl::EnableVertexAttribArray(a);
    gl::VertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, stride,
                            reinterpret_cast<const void*>(std::size_t(offsets[a]) * sizeof(float)));
  }
  gl::BindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_buffer);
  gl::BindVertexArray(0);
  gl::check("model upload");

  if (models.size() >= kCachedModels) {
    auto oldest = std::min_element(models.begin(), models.end(), [](const GpuModel& a, const GpuModel& b) {
      return a.last_use < b.last_use;
    });
    gl::DeleteBuffers(1, &oldest->vbo);
    gl::DeleteVertexArrays(1, &oldest->vao);
    models.erase(oldest);
  }
  models.push_back(std::move(gpu));
  return models.back();
}

int Renderer::Impl::effective_mode(const GpuModel& gpu, uint32_t triangle,
                                   const RenderSettings& settings) const {
  const int mode = settings.blend >= 0 ? settings.blend : gpu.triangle_mode[triangle];
  return mode >= 0 && mode <= 3 ? mode : 0;
}

Renderer::Impl::TimedFrame Renderer::Impl::begin_timed_frame(const BspModel& model, const Camera& camera,
                                                             const RenderSettings& settings,
                                                             MirrorPass* mirrors) {
  gl::ensure_context();
  const GpuModel& gpu = upload(model);
  resize(settings.width, settings.height);
  gl::Finish();
  const auto start = Clock::now();
  const std::size_t opaque = begin_frame(model, gpu, camera, settings, mirrors);
  return {gpu, start, opaque};
}

void Renderer::Impl::end_timed_frame(RenderResult& result, Clock::time_point start, const char* step) {
  gl::Finish();
  result.stats.draw_ms = ms_since(start);
  gl::check(step);
  result.image = read_back();
}

std::size_t Renderer::Impl::begin_frame(const BspModel& model, const GpuModel& gpu, const Camera& camera,
                                        const RenderSettings& settings, MirrorPass* mirrors) {
  if (settings.blend < -1 || settings.blend > 3) throw std::invalid_argument("render: blend must be -1..3");
  if (!settings.mirrors.empty() && !mirrors)
    throw std::invalid_argument(
        "render: this method does not draw mirrors (the sorted methods and raycast do)");
  const detail::FrameTransform frame =
      detail::frame_transform(model, camera, settings.width, settings.height, settings.mirrors);
  resize(settings.width, settings.height);

  gl::BindFramebuffer(GL_FRAMEBUFFER, main_fbo);
  gl::Viewport(0, 0, width, height);
  gl::ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl::DepthMask(GL_TRUE);
  gl::Disable(GL_BLEND);
  gl::Disable(GL_CULL_FACE);
  gl::Disable(GL_SCISSOR_TEST);
  gl::Disable(GL_STENCIL_TEST);
  gl::ClearBufferfv(GL_COLOR, 0, settings.background);
  gl::ClearBufferfi(GL_DEPTH_STENCIL, 0, 1.0f, 0);

  gl::UseProgram(program);
  set_view(frame.view_projection, frame.eye, frame.forward, glm::dvec4(0.0, 0.0, 0.0, 1.0));
  glm::dvec3 light(settings.light_direction[0], settings.light_direction[1], settings.light_direction[2]);
  light = glm::length(light) > 0.0 ? glm::normalize(light) : glm::dvec3(0.0, 0.0, 1.0);
  const float light_f[3] = {float(light.x), float(light.y), float(light.z)};
  gl::Uniform3fv(uniform(false, "u_light"), 1, light_f);
  gl::Uniform1f(uniform(false, "u_ambient"), settings.ambient);
  gl::Uniform1i(uniform(false, "u_orthographic"), frame.orthographic ? 1 : 0);
  gl::Uniform1i(uniform(false, "u_shading"), settings.shading == Shading::Lit ? 1 : 0);
  gl::Uniform1i(uniform(false, "u_has_prev"), 0);

  gl::BindVertexArray(gpu.vao);
  gl::Enable(GL_DEPTH_TEST);
  gl::DepthFunc(GL_LESS);
  if (mirrors) draw_mirrors(model, gpu, camera, frame, settings, *mirrors);
  gl::Uniform1i(uniform(false, "u_pass"), kPassOpaque);
  const uint32_t opaque = gpu.triangles - gpu.translucent;
  draw_opaque(gpu, settings, false);
  return opaque;
}

void Renderer::Impl::set_view(const glm::dmat4& view_projection, const glm::dvec3& eye,
                              const glm::dvec3& forward, const glm::dvec4& clip_plane) {
  float mvp[16];
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) mvp[4 * c + r] = float(view_projection[c][r]);
  gl::UniformMatrix4fv(uniform(false, "u_mvp"), 1, GL_FALSE, mvp);
  const float eye_f[3] = {float(eye.x), float(eye.y), float(eye.z)};
  const float forward_f[3] = {float(forward.x), float(forward.y), float(forward.z)};
  const float plane_f[4] = {float(clip_plane.x), float(clip_plane.y), float(clip_plane.z),
                            float(clip_plane.w)};
  gl::Uniform3fv(uniform(false, "u_eye"), 1, eye_f);
  gl::Uniform3fv(uniform(false, "u_forward"), 1, forward_f);
  gl::Uniform4fv(uniform(false, "u_clip_plane"), 1, plane_f);
}

void Renderer::Impl::draw_opaque(const GpuModel& gpu, const RenderSettings& settings, bool clockwise_front) {
  gl::CullFace(GL_BACK);
  gl::FrontFace(clockwise_front ? GL_CW : GL_CCW);
  draw_model_range(gpu, gpu.translucent, gpu.triangles - gpu.translucent, settings, false);
  gl::Disable(GL_CULL_FACE);
  gl::FrontFace(GL_CCW);
}

void Renderer::Impl::set_blend(int mode) {
  switch (mode) {
    case 1:
      gl::BlendFuncSeparate(GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
      break;
    case 2:
      gl::BlendFuncSeparate(GL_ONE, GL_SRC_ALPHA, GL_ZERO, GL_ONE);
      break;
    case 3:
      gl::BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE, GL_ZERO, GL_ONE);
      break;
    default:
      gl::BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
      break;
  }
}

void Renderer::Impl::draw_model_range(const GpuModel& gpu, uint32_t first, uint32_t count,
                                      const RenderSettings& settings, bool blend_per_run) {
  uint32_t i = first;
  const uint32_t end = first + count;
  while (i < end) {
    const int mode = effective_mode(gpu, i, settings);
    const GLuint tex = gpu.triangle_texture[i];
    const float cutoff = alpha_cutoff(gpu, i, settings);
    const bool cull = culled(gpu, i, settings);
    const std::array<TextureWrap, 2> wrap = texture_wrap(gpu, i, settings);
    uint32_t j = i + 1;
    while (j < end && gpu.triangle_texture[j] == tex && alpha_cutoff(gpu, j, settings) == cutoff &&
           culled(gpu, j, settings) == cull && texture_wrap(gpu, j, settings) == wrap &&
           (!blend_per_run || effective_mode(gpu, j, settings) == mode))
      ++j;
    use_run(mode, tex, blend_per_run, cutoff, wrap);
    if (cull)
      gl::Enable(GL_CULL_FACE);
    else
      gl::Disable(GL_CULL_FACE);
    gl::DrawArrays(GL_TRIANGLES, GLint(3 * i), GLsizei(3 * (j - i)));
    i = j;
  }
  gl::BindSampler(0, 0);  // the other passes sample unit 0 with their textures' own state
}

void Renderer::Impl::draw_order(const GpuModel& gpu, const std::vector<uint32_t>& order,
                                const RenderSettings& settings, bool blend_per_run) {
  if (order.empty()) return;
  index_scratch.resize(order.size() * 3);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const uint32_t t = order[k];
    if (t >= gpu.translucent)
      throw std::invalid_argument("render: order names triangle " + std::to_string(t) + " of " +
                                  std::to_string(gpu.translucent) + " translucent ones");
    index_scratch[3 * k] = 3 * t;
    index_scratch[3 * k + 1] = 3 * t + 1;
    index_scratch[3 * k + 2] = 3 * t + 2;
  }
  gl::BindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_buffer);
  gl::BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(index_scratch.size() * sizeof(uint32_t)),
                 index_scratch.data(), GL_STREAM_DRAW);
  std::size_t i = 0;
  while (i < order.size()) {
    const int mode = effective_mode(gpu, order[i], settings);
    const GLuint tex = gpu.triangle_texture[order[i]];
    const std::array<TextureWrap, 2> wrap = texture_wrap(gpu, order[i], settings);
    std::size_t j = i + 1;
    while (j < order.size() && gpu.triangle_texture[order[j]] == tex &&
           texture_wrap(gpu, order[j], settings) == wrap &&
           (!blend_per_run || effective_mode(gpu, order[j], settings) == mode))
      ++j;
    use_run(mode, tex, blend_per_run, 0.0f, wrap);
    gl::DrawElements(GL_TRIANGLES, GLsizei(3 * (j - i)), GL_UNSIGNED_INT,
                     reinterpret_cast<const void*>(3 * i * sizeof(uint32_t)));
    i = j;
  }
  gl::BindSampler(0, 0);
}

float Renderer::Impl::alpha_cutoff(const GpuModel& gpu, uint32_t triangle, const RenderSettings& settings) {
  const uint32_t object = gpu.triangle_object[triangle];
  return object < settings.alpha_cutoff.size() ? settings.alpha_cutoff[object] : 0.0f;
}

bool Renderer::Impl::culled(const GpuModel& gpu, uint32_t triangle, const RenderSettings& settings) {
  if (triangle < gpu.translucent) return false;  // translucent triangles are drawn from both sides
  if (settings.cull_back_faces) return true;
  const uint32_t object = gpu.triangle_object[triangle];
  return object < settings.cull_back_objects.size() && settings.cull_back_objects[object] != 0;
}

std::array<TextureWrap, 2> Renderer::Impl::texture_wrap(const GpuModel& gpu, uint32_t triangle,
                                                        const RenderSettings& settings) {
  const uint32_t object = gpu.triangle_object[triangle];
  if (object < settings.texture_wrap.size()) return settings.texture_wrap[object];
  return {TextureWrap::Repeat, TextureWrap::Repeat};
}

GLuint Renderer::Impl::sampler(std::array<TextureWrap, 2> wrap) {
  GLuint& s = samplers[int(wrap[0])][int(wrap[1])];
  if (s) return s;
  auto gl_wrap = [](TextureWrap w) -> GLint {
    switch (w) {
      case TextureWrap::ClampToEdge:
        return GL_CLAMP_TO_EDGE;
      case TextureWrap::MirroredRepeat:
        return GL_MIRRORED_REPEAT;
      default:
        return GL_REPEAT;
    }
  };
  gl::GenSamplers(1, &s);
  gl::SamplerParameteri(s, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl::SamplerParameteri(s, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl::SamplerParameteri(s, GL_TEXTURE_WRAP_S, gl_wrap(wrap[0]));
  gl::SamplerParameteri(s, GL_TEXTURE_WRAP_T, gl_wrap(wrap[1]));
  return s;
}

void Renderer::Impl::use_run(int mode, GLuint tex, bool blend_per_run, float alpha_cutoff,
                             std::array<TextureWrap, 2> wrap) {
  gl::Uniform1i(uniform(false, "u_mode"), mode);
  gl::Uniform1f(uniform(false, "u_alpha_cutoff"), alpha_cutoff);
  gl::Uniform1i(uniform(false, "u_textured"), tex ? 1 : 0);
  gl::ActiveTexture(GL_TEXTURE0);
  gl::BindTexture(GL_TEXTURE_2D, tex);
  gl::BindSampler(0, tex ? sampler(wrap) : 0);  // unbound again when the runs end
  if (blend_per_run) set_blend(mode);
}

void Renderer::Impl::draw_full_screen(int composite, int mode) {
  gl::UseProgram(composite_program);
  gl::Uniform1i(uniform(true, "u_composite"), composite);
  gl::Uniform1i(uniform(true, "u_mode"), mode);
  gl::BindVertexArray(empty_vao);
  gl::DrawArrays(GL_TRIANGLES, 0, 3);
}

void Renderer::Impl::begin_peel_layer(GLuint depth, PassKind pass) {
  gl::BindFramebuffer(GL_FRAMEBUFFER, layer_fbo);
  gl::FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth, 0);
  gl::DepthMask(GL_TRUE);
  gl::UseProgram(program);
  gl::Uniform1i(uniform(false, "u_pass"), pass);
}

bool Renderer::Impl::peel_layer(const GpuModel& gpu, const RenderSettings& settings, GLenum depth_func,
                                GLuint previous, DrawStats& stats) {
  gl::Enable(GL_DEPTH_TEST);
  gl::DepthFunc(depth_func);
  gl::Disable(GL_BLEND);
  gl::ActiveTexture(GL_TEXTURE1);
  gl::BindTexture(GL_TEXTURE_2D, previous);
  gl::BindVertexArray(gpu.vao);
  gl::BeginQuery(GL_ANY_SAMPLES_PASSED, query);
  draw_model_range(gpu, 0, gpu.translucent, settings, false);
  gl::EndQuery(GL_ANY_SAMPLES_PASSED);
  stats.passes += 1;
  stats.triangles += gpu.translucent;
  GLuint any = 0;
  gl::GetQueryObjectuiv(query, GL_QUERY_RESULT, &any);
  return any != 0;
}

void Renderer::Impl::begin_composite(GLuint fbo, GLuint source0, GLuint source1) {
  gl::BindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl::Disable(GL_DEPTH_TEST);
  gl::Enable(GL_BLEND);
  gl::BlendEquation(GL_FUNC_ADD);
  gl::ActiveTexture(GL_TEXTURE3);
  gl::BindTexture(GL_TEXTURE_2D, source0);
  gl::ActiveTexture(GL_TEXTURE4);
  gl::BindTexture(GL_TEXTURE_2D, source1);
}

Image Renderer::Impl::read_back() {
  Image image(width, height);
  gl::BindFramebuffer(GL_FRAMEBUFFER, main_fbo);
  gl::ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl::PixelStorei(GL_PACK_ALIGNMENT, 1);
  std::vector<uint8_t> bottom_up(image.rgba.size());
  gl::ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
  gl::check("readback");
  const std::size_t row = std::size_t(width) * 4;
  for (int y = 0; y < height; ++y)
    std::memcpy(image.rgba.data() + std::size_t(y) * row,
                bottom_up.data() + std::size_t(height - 1 - y) * row, row);
  return image;
}

}  // namespace lucent
