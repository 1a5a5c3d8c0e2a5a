// lucent_gl: the GlModel of lucent/gl.hpp. GL entry points come from the caller's loader, into a table
// per GlModel (two contexts may resolve them differently); no GL library is linked.
#include <GL/glcorearb.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>

#include "lucent/gl.hpp"

namespace lucent {

namespace {

// The entry points lucent_gl calls, all in OpenGL 3.3 core and OpenGL ES 3.0.
struct Gl {
  PFNGLGETSTRINGPROC GetString = nullptr;
  PFNGLGETERRORPROC GetError = nullptr;
  PFNGLGETINTEGERVPROC GetIntegerv = nullptr;
  PFNGLGETBOOLEANVPROC GetBooleanv = nullptr;
  PFNGLISENABLEDPROC IsEnabled = nullptr;
  PFNGLENABLEPROC Enable = nullptr;
  PFNGLDISABLEPROC Disable = nullptr;
  PFNGLDEPTHFUNCPROC DepthFunc = nullptr;
  PFNGLDEPTHMASKPROC DepthMask = nullptr;
  PFNGLBLENDFUNCSEPARATEPROC BlendFuncSeparate = nullptr;
  PFNGLBLENDEQUATIONSEPARATEPROC BlendEquationSeparate = nullptr;
  PFNGLCREATESHADERPROC CreateShader = nullptr;
  PFNGLSHADERSOURCEPROC ShaderSource = nullptr;
  PFNGLCOMPILESHADERPROC CompileShader = nullptr;
  PFNGLGETSHADERIVPROC GetShaderiv = nullptr;
  PFNGLGETSHADERINFOLOGPROC GetShaderInfoLog = nullptr;
  PFNGLDELETESHADERPROC DeleteShader = nullptr;
  PFNGLCREATEPROGRAMPROC CreateProgram = nullptr;
  PFNGLATTACHSHADERPROC AttachShader = nullptr;
  PFNGLLINKPROGRAMPROC LinkProgram = nullptr;
  PFNGLGETPROGRAMIVPROC GetProgramiv = nullptr;
  PFNGLGETPROGRAMINFOLOGPROC GetProgramInfoLog = nullptr;
  PFNGLDELETEPROGRAMPROC DeleteProgram = nullptr;
  PFNGLUSEPROGRAMPROC UseProgram = nullptr;
  PFNGLGETUNIFORMLOCATIONPROC GetUniformLocation = nullptr;
  PFNGLUNIFORM1IPROC Uniform1i = nullptr;
  PFNGLUNIFORM1FPROC Uniform1f = nullptr;
  PFNGLUNIFORM3FVPROC Uniform3fv = nullptr;
  PFNGLUNIFORMMATRIX4FVPROC UniformMatrix4fv = nullptr;
  PFNGLGENVERTEXARRAYSPROC GenVertexArrays = nullptr;
  PFNGLDELETEVERTEXARRAYSPROC DeleteVertexArrays = nullptr;
  PFNGLBINDVERTEXARRAYPROC BindVertexArray = nullptr;
  PFNGLGENBUFFERSPROC GenBuffers = nullptr;
  PFNGLDELETEBUFFERSPROC DeleteBuffers = nullptr;
  PFNGLBINDBUFFERPROC BindBuffer = nullptr;
  PFNGLBUFFERDATAPROC BufferData = nullptr;
  PFNGLBUFFERSUBDATAPROC BufferSubData = nullptr;
  PFNGLENABLEVERTEXATTRIBARRAYPROC EnableVertexAttribArray = nullptr;
  PFNGLVERTEXATTRIBPOINTERPROC VertexAttribPointer = nullptr;
  PFNGLDRAWELEMENTSPROC DrawElements = nullptr;

  explicit Gl(GlLoader loader) {
    if (!loader) throw GlError("lucent_gl: no loader given");
    auto load = [&](auto& entry, const char* name) {
      void* address = loader(name);
      if (!address) throw GlError(std::string("lucent_gl: the loader has no ") + name);
      static_assert(sizeof entry == sizeof address);
      std::memcpy(&entry, &address, sizeof entry);  // object to function pointer, as POSIX allows
    };
    load(GetString, "glGetString");
    load(GetError, "glGetError");
    load(GetIntegerv, "glGetIntegerv");
    load(GetBooleanv, "glGetBooleanv");
    load(IsEnabled, "glIsEnabled");
    load(Enable, "glEnable");
    load(Disable, "glDisable");
    load(DepthFunc, "glDepthFunc");
    load(DepthMask, "glDepthMask");
    load(BlendFuncSeparate, "glBlendFuncSeparate");
    load(BlendEquationSeparate, "glBlendEquationSeparate");
    load(CreateShader, "glCreateShader");
    load(ShaderSource, "glShaderSource");
    load(CompileShader, "glCompileShader");
    load(GetShaderiv, "glGetShaderiv");
    load(GetShaderInfoLog, "glGetShaderInfoLog");
    load(DeleteShader, "glDeleteShader");
    load(CreateProgram, "glCreateProgram");
    load(AttachShader, "glAttachShader");
    load(LinkProgram, "glLinkProgram");
    load(GetProgramiv, "glGetProgramiv");
    load(GetProgramInfoLog, "glGetProgramInfoLog");
    load(DeleteProgram, "glDeleteProgram");
    load(UseProgram, "glUseProgram");
    load(GetUniformLocation, "glGetUniformLocation");
    load(Uniform1i, "glUniform1i");
    load(Uniform1f, "glUniform1f");
    load(Uniform3fv, "glUniform3fv");
    load(UniformMatrix4fv, "glUniformMatrix4fv");
    load(GenVertexArrays, "glGenVertexArrays");
    load(DeleteVertexArrays, "glDeleteVertexArrays");
    load(BindVertexArray, "glBindVertexArray");
    load(GenBuffers, "glGenBuffers");
    load(DeleteBuffers, "glDeleteBuffers");
    load(BindBuffer, "glBindBuffer");
    load(BufferData, "glBufferData");
    load(BufferSubData, "glBufferSubData");
    load(EnableVertexAttribArray, "glEnableVertexAttribArray");
    load(VertexAttribPointer, "glVertexAttribPointer");
    load(DrawElements, "glDrawElements");
  }

  void check(const char* step) const {
    const GLenum error = GetError();
    if (error != GL_NO_ERROR) {
      char code[16];
      std::snprintf(code, sizeof code, "0x%04x", unsigned(error));
      throw GlError(std::string("lucent_gl: OpenGL error ") + code + " in " + step);
    }
  }
};

// The version line and precision differ between desktop GL and ES; the rest is common GLSL.
const char* kVertexShader = R"(
layout(location = 0) in vec3 a_position;  // relative to the model origin
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_color;     // vertex colour x the object's base colour
uniform mat4 u_mvp;
out vec3 v_position;
out vec3 v_normal;
out vec4 v_color;
void main() {
  v_position = a_position;
  v_normal = a_normal;
  v_color = a_color;
  gl_Position = u_mvp * vec4(a_position, 1.0);
}
)";

const char* kFragmentShader = R"(
in vec3 v_position;
in vec3 v_normal;
in vec4 v_color;
uniform int u_mode;  // -1 opaque, else the blend mode
uniform int u_lit;
uniform int u_orthographic;
uniform vec3 u_eye;  // relative to the model origin
uniform vec3 u_forward;
uniform vec3 u_light;
uniform float u_ambient;
out vec4 o_color;
void main() {
  // The face normal from the position's screen derivatives: vertices may be shared between triangles,
  // so there is no per-triangle attribute; the sign does not matter (|n.v|, |n.l|).
  vec3 face = cross(dFdx(v_position), dFdy(v_position));
  face = dot(face, face) > 0.0 ? normalize(face) : vec3(0.0, 0.0, 1.0);
  vec3 n = dot(v_normal, v_normal) > 1e-12 ? normalize(v_normal) : face;
  vec3 c = v_color.rgb;
  if (u_lit != 0) c *= u_ambient + (1.0 - u_ambient) * abs(dot(n, u_light));
  float a = v_color.a;
  if (u_mode < 0) { o_color = vec4(c, 1.0); return; }
  vec3 to_eye = u_orthographic != 0 ? -u_forward : normalize(u_eye - v_position);
  if (u_mode == 1) o_color = vec4(c * a, a);
  else if (u_mode == 2) o_color = vec4(c, a * abs(dot(face, to_eye)));
  else o_color = vec4(c, a);
}
)";

constexpr int kVertexFloats = 10;  // position 3, normal 3, colour 4

// Throws GlError with the info log when a shader (GL_COMPILE_STATUS) or program (GL_LINK_STATUS)
// failed; the caller deletes the object.
void require(const Gl& gl, GLuint object, GLenum status, const char* what) {
  const bool shader = status == GL_COMPILE_STATUS;
  GLint ok = 0;
  (shader ? gl.GetShaderiv : gl.GetProgramiv)(object, status, &ok);
  if (ok) return;
  char log[2048] = {};
  (shader ? gl.GetShaderInfoLog : gl.GetProgramInfoLog)(object, sizeof log, nullptr, log);
  throw GlError(std::string("lucent_gl: ") + what + ": " + log);
}

GLuint compile(const Gl& gl, GLenum type, const char* header, const char* body) {
  const GLuint shader = gl.CreateShader(type);
  const char* sources[2] = {header, body};
  gl.ShaderSource(shader, 2, sources, nullptr);
  gl.CompileShader(shader);
  try {
    require(gl, shader, GL_COMPILE_STATUS,
            type == GL_VERTEX_SHADER ? "the vertex shader does not compile"
                                     : "the fragment shader does not compile");
  } catch (...) {
    gl.DeleteShader(shader);
    throw;
  }
  return shader;
}

// A vertex that triangles of different objects share gets one copy per object: its baked colour
// depends on the object. Returns false (and leaves `split` alone) when no vertex is shared.
bool split_shared_vertices(const BspModel& model, BspModel& split) {
  const std::size_t vertices = model.vertex_count();
  constexpr uint32_t kUnused = ~0u;
  std::vector<uint32_t> owner(vertices, kUnused);
  bool shared = false;
  for (std::size_t t = 0; t < model.triangle_count() && !shared; ++t)
    for (int k = 0; k < 3; ++k) {
      uint32_t& o = owner[model.indices[3 * t + k]];
      if (o == kUnused) o = model.triangle_object[t];
      shared |= o != model.triangle_object[t];
    }
  if (!shared) return false;
  split = model;
  split.positions.clear();
  split.normals.clear();
  split.colors.clear();
  split.uvs.clear();
  const bool normals = model.normals.size() == 3 * vertices, colors = model.colors.size() == 4 * vertices,
             uvs = model.uvs.size() == 2 * vertices;
  // (vertex, object) -> new vertex, found through a per-vertex list (objects per vertex are few).
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> copies(vertices);
  for (std::size_t t = 0; t < model.triangle_count(); ++t) {
    const uint32_t object = model.triangle_object[t];
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = model.indices[3 * t + k];
      uint32_t index = kUnused;
      for (const auto& [o, copy] : copies[v])
        if (o == object) index = copy;
      if (index == kUnused) {
        index = uint32_t(split.positions.size() / 3);
        copies[v].emplace_back(object, index);
        split.positions.insert(split.positions.end(), &model.positions[3 * v], &model.positions[3 * v] + 3);
        if (normals)
          split.normals.insert(split.normals.end(), &model.normals[3 * v], &model.normals[3 * v] + 3);
        if (colors) split.colors.insert(split.colors.end(), &model.colors[4 * v], &model.colors[4 * v] + 4);
        if (uvs) split.uvs.insert(split.uvs.end(), &model.uvs[2 * v], &model.uvs[2 * v] + 2);
      }
      split.indices[3 * t + k] = index;
    }
  }
  return true;
}

void set_blend(const Gl& gl, int mode) {
  switch (mode) {
    case 1:  // premultiplied
      gl.BlendFuncSeparate(GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
      break;
    case 2:  // transmit
      gl.BlendFuncSeparate(GL_ONE, GL_SRC_ALPHA, GL_ZERO, GL_ONE);
      break;
    case 3:  // additive
      gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE, GL_ZERO, GL_ONE);
      break;
    default:  // over
      gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
      break;
  }
}

}  // namespace

struct GlModel::Impl {
  Gl gl;
  BspModel split;  // the model with shared vertices split per object, when it has any
  const BspModel* model = nullptr;
  OrderUpdate order;
  std::vector<uint32_t> indices;     // the translucent index buffer as uploaded
  std::vector<uint8_t> vertex_mode;  // blend mode of each vertex's object
  bool one_mode = true;              // every translucent triangle has the same mode
  std::vector<ByteRange> uploaded;
  std::size_t uploaded_bytes = 0;
  bool ordered = false;
  View view;
  GLuint program = 0, vao = 0, vbo = 0, ebo = 0;
  GLint u_mvp = -1, u_mode = -1, u_lit = -1, u_orthographic = -1, u_eye = -1, u_forward = -1, u_light = -1,
        u_ambient = -1;

  Impl(const BspModel& source, GlLoader loader) : gl(loader) {
    validate_lbsp_model(source, "lucent_gl model");
    if (source.vertex_count() == 0 && source.triangle_count() > 0)
      throw std::invalid_argument("lucent_gl: the model has no vertex positions (a MappedLbsp's model?)");
    model = split_shared_vertices(source, split) ? &split : &source;
    order = OrderUpdate(*model);
    indices.resize(order.index_count());
    try {
      make_program();
      upload();
    } catch (...) {
      release();
      throw;
    }
  }

  void make_program() {
    const char* version = reinterpret_cast<const char*>(gl.GetString(GL_VERSION));
    const bool es = version && std::strncmp(version, "OpenGL ES", 9) == 0;
    const char* header = es ? "#version 300 es\nprecision highp float;\n" : "#version 330 core\n";
    const GLuint vs = compile(gl, GL_VERTEX_SHADER, header, kVertexShader);
    GLuint fs = 0;
    try {
      fs = compile(gl, GL_FRAGMENT_SHADER, header, kFragmentShader);
    } catch (...) {
      gl.DeleteShader(vs);
      throw;
    }
    program = gl.CreateProgram();
    gl.AttachShader(program, vs);
    gl.AttachShader(program, fs);
    gl.LinkProgram(program);
    gl.DeleteShader(vs);
    gl.DeleteShader(fs);
    require(gl, program, GL_LINK_STATUS, "the shader program does not link");
    u_mvp = gl.GetUniformLocation(program, "u_mvp");
    u_mode = gl.GetUniformLocation(program, "u_mode");
    u_lit = gl.GetUniformLocation(program, "u_lit");
    u_orthographic = gl.GetUniformLocation(program, "u_orthographic");
    u_eye = gl.GetUniformLocation(program, "u_eye");
    u_forward = gl.GetUniformLocation(program, "u_forward");
    u_light = gl.GetUniformLocation(program, "u_light");
    u_ambient = gl.GetUniformLocation(program, "u_ambient");
  }

  void upload() {
    const BspModel& m = *model;
    const std::size_t vertices = m.vertex_count();
    const bool normals = m.normals.size() == 3 * vertices, colors = m.colors.size() == 4 * vertices;
    std::vector<float> data(vertices * kVertexFloats, 0.0f);
    vertex_mode.assign(vertices, 0);
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
      const BspObject& o = m.objects[m.triangle_object[t]];
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = m.indices[3 * t + k];
        float* out = &data[std::size_t(v) * kVertexFloats];
        vertex_mode[v] = o.blend <= 3 ? o.blend : 0;
        for (int j = 0; j < 4; ++j)
          out[6 + j] = (colors ? float(m.colors[4 * v + j]) / 255.0f : 1.0f) * o.base_rgba[j];
      }
      if (t < m.translucent_triangles && vertex_mode[m.indices[3 * t]] != vertex_mode[m.indices[0]])
        one_mode = false;
    }
    for (std::size_t v = 0; v < vertices; ++v) {
      float* out = &data[v * kVertexFloats];
      std::memcpy(out, &m.positions[3 * v], 3 * sizeof(float));
      if (normals) std::memcpy(out + 3, &m.normals[3 * v], 3 * sizeof(float));
    }

    GLint previous_array = 0;
    gl.GetIntegerv(GL_ARRAY_BUFFER_BINDING, &previous_array);
    GLint previous_vao = 0;
    gl.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &previous_vao);
    gl.GenVertexArrays(1, &vao);
    gl.GenBuffers(1, &vbo);
    gl.GenBuffers(1, &ebo);
    gl.BindVertexArray(vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
    const int sizes[3] = {3, 3, 4}, offsets[3] = {0, 3, 6};
    for (GLuint a = 0; a < 3; ++a) {
      gl.EnableVertexAttribArray(a);
      gl.VertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, kVertexFloats * sizeof(float),
                             reinterpret_cast<const void*>(std::size_t(offsets[a]) * sizeof(float)));
    }
    // Translucent indices first (their contents come with the first update()), opaque ones after.
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.indices.size() * sizeof(uint32_t)), nullptr,
                  GL_DYNAMIC_DRAW);
    const std::size_t opaque_offset = indices.size() * sizeof(uint32_t);
    if (m.indices.size() > indices.size())
      gl.BufferSubData(GL_ELEMENT_ARRAY_BUFFER, GLintptr(opaque_offset),
                       GLsizeiptr(m.indices.size() * sizeof(uint32_t) - opaque_offset),
                       &m.indices[indices.size()]);
    gl.BindVertexArray(GLuint(previous_vao));
    gl.BindBuffer(GL_ARRAY_BUFFER, GLuint(previous_array));
    gl.check("the upload of the vertex and index data");
  }

  void release() {
    if (program) gl.DeleteProgram(program);
    if (vao) gl.DeleteVertexArrays(1, &vao);
    if (vbo) gl.DeleteBuffers(1, &vbo);
    if (ebo) gl.DeleteBuffers(1, &ebo);
    program = vao = vbo = ebo = 0;
  }

  void update(const View& v) {
    view = v;
    if (!ordered) {
      order.reset(v, indices.data());
      uploaded.assign(1, ByteRange{0, indices.size() * sizeof(uint32_t)});
      ordered = true;
    } else {
      uploaded = order.update(v, indices.data());
    }
    uploaded_bytes = 0;
    if (indices.empty()) {
      uploaded.clear();
      return;
    }
    // The element buffer is vertex array state: bind it through lucent_gl's own vertex array.
    GLint previous_vao = 0;
    gl.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &previous_vao);
    gl.BindVertexArray(vao);
    const auto* bytes = reinterpret_cast<const uint8_t*>(indices.data());
    for (const ByteRange& r : uploaded) {
      gl.BufferSubData(GL_ELEMENT_ARRAY_BUFFER, GLintptr(r.offset), GLsizeiptr(r.size), bytes + r.offset);
      uploaded_bytes += r.size;
    }
    gl.BindVertexArray(GLuint(previous_vao));
  }

  void draw(const float mvp[16], const GlDrawSettings& settings) {
    // The state draw() changes, restored at the end.
    GLint previous_program = 0, previous_vao = 0, depth_func = 0, blend_src_rgb = 0, blend_dst_rgb = 0,
          blend_src_alpha = 0, blend_dst_alpha = 0, blend_eq_rgb = 0, blend_eq_alpha = 0;
    GLboolean depth_mask = GL_TRUE;
    gl.GetIntegerv(GL_CURRENT_PROGRAM, &previous_program);
    gl.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &previous_vao);
    gl.GetIntegerv(GL_DEPTH_FUNC, &depth_func);
    gl.GetIntegerv(GL_BLEND_SRC_RGB, &blend_src_rgb);
    gl.GetIntegerv(GL_BLEND_DST_RGB, &blend_dst_rgb);
    gl.GetIntegerv(GL_BLEND_SRC_ALPHA, &blend_src_alpha);
    gl.GetIntegerv(GL_BLEND_DST_ALPHA, &blend_dst_alpha);
    gl.GetIntegerv(GL_BLEND_EQUATION_RGB, &blend_eq_rgb);
    gl.GetIntegerv(GL_BLEND_EQUATION_ALPHA, &blend_eq_alpha);
    gl.GetBooleanv(GL_DEPTH_WRITEMASK, &depth_mask);
    const bool blend = gl.IsEnabled(GL_BLEND), depth_test = gl.IsEnabled(GL_DEPTH_TEST),
               cull = gl.IsEnabled(GL_CULL_FACE);

    gl.UseProgram(program);
    gl.BindVertexArray(vao);
    gl.UniformMatrix4fv(u_mvp, 1, GL_FALSE, mvp);
    float light[3] = {settings.light_direction[0], settings.light_direction[1], settings.light_direction[2]};
    const float length = std::sqrt(light[0] * light[0] + light[1] * light[1] + light[2] * light[2]);
    for (float& l : light) l = length > 0.0f ? l / length : 0.0f;
    if (!(length > 0.0f)) light[2] = 1.0f;
    gl.Uniform3fv(u_light, 1, light);
    gl.Uniform1f(u_ambient, settings.ambient);
    gl.Uniform1i(u_lit, settings.lit ? 1 : 0);
    // The eye and view direction relative to the model origin, rounded to float only after that.
    const float eye[3] = {float(view.eye[0] - model->origin[0]), float(view.eye[1] - model->origin[1]),
                          float(view.eye[2] - model->origin[2])};
    const double dl =
        std::sqrt(view.direction[0] * view.direction[0] + view.direction[1] * view.direction[1] +
                  view.direction[2] * view.direction[2]);
    float forward[3] = {0.0f, 0.0f, -1.0f};
    if (dl > 0.0)
      for (int k = 0; k < 3; ++k) forward[k] = float(view.direction[k] / dl);
    gl.Uniform3fv(u_eye, 1, eye);
    gl.Uniform3fv(u_forward, 1, forward);
    gl.Uniform1i(u_orthographic, view.orthographic ? 1 : 0);

    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.DepthMask(GL_TRUE);
    gl.Disable(GL_BLEND);
    const std::size_t opaque = model->opaque_triangles();
    if (opaque > 0) {
      gl.Uniform1i(u_mode, -1);
      gl.DrawElements(GL_TRIANGLES, GLsizei(3 * opaque), GL_UNSIGNED_INT,
                      reinterpret_cast<const void*>(indices.size() * sizeof(uint32_t)));
    }
    if (ordered && !indices.empty()) {
      gl.DepthMask(GL_FALSE);
      gl.Disable(GL_CULL_FACE);
      gl.Enable(GL_BLEND);
      gl.BlendEquationSeparate(GL_FUNC_ADD, GL_FUNC_ADD);
      // Runs of one blend mode, each one glDrawElements.
      const std::size_t triangles = indices.size() / 3;
      std::size_t i = 0;
      while (i < triangles) {
        const int mode = vertex_mode[indices[3 * i]];
        std::size_t j = one_mode ? triangles : i + 1;
        while (j < triangles && vertex_mode[indices[3 * j]] == mode) ++j;
        gl.Uniform1i(u_mode, mode);
        set_blend(gl, mode);
        gl.DrawElements(GL_TRIANGLES, GLsizei(3 * (j - i)), GL_UNSIGNED_INT,
                        reinterpret_cast<const void*>(3 * i * sizeof(uint32_t)));
        i = j;
      }
    }

    gl.UseProgram(GLuint(previous_program));
    gl.BindVertexArray(GLuint(previous_vao));
    gl.DepthFunc(GLenum(depth_func));
    gl.DepthMask(depth_mask);
    gl.BlendFuncSeparate(GLenum(blend_src_rgb), GLenum(blend_dst_rgb), GLenum(blend_src_alpha),
                         GLenum(blend_dst_alpha));
    gl.BlendEquationSeparate(GLenum(blend_eq_rgb), GLenum(blend_eq_alpha));
    (blend ? gl.Enable : gl.Disable)(GL_BLEND);
    (depth_test ? gl.Enable : gl.Disable)(GL_DEPTH_TEST);
    (cull ? gl.Enable : gl.Disable)(GL_CULL_FACE);
  }
};

GlModel::GlModel(const BspModel& model, GlLoader loader) : impl_(std::make_unique<Impl>(model, loader)) {}
GlModel::GlModel(GlModel&&) noexcept = default;
GlModel& GlModel::operator=(GlModel&& other) noexcept {
  if (this != &other) {
    if (impl_) impl_->release();
    impl_ = std::move(other.impl_);
  }
  return *this;
}
GlModel::~GlModel() {
  if (impl_) impl_->release();
}

void GlModel::update(const View& view) {
  impl_->update(view);
}
void GlModel::draw(const float mvp[16], const GlDrawSettings& settings) {
  impl_->draw(mvp, settings);
}
const std::vector<ByteRange>& GlModel::last_uploaded_ranges() const {
  return impl_->uploaded;
}
std::size_t GlModel::last_uploaded_bytes() const {
  return impl_->uploaded_bytes;
}
unsigned GlModel::element_buffer() const {
  return impl_->ebo;
}
std::size_t GlModel::translucent_triangles() const {
  return impl_->indices.size() / 3;
}
std::size_t GlModel::opaque_triangles() const {
  return impl_->model->opaque_triangles();
}

}  // namespace lucent
