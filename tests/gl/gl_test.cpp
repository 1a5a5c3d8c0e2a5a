// lucent_gl against lucent_render: the same BSP model, camera and order drawn by GlModel in an OSMesa
// context of the test's own (a GL 3.3 core context with a window-sized colour and depth buffer) and by
// Renderer::draw_sorted; the reversed order must differ; the element buffer after partial uploads must
// equal a full upload; draw() must restore the GL state it changes. The same draws in an OpenGL ES 3.0
// context (EGL on Mesa's surfaceless platform, llvmpipe, into a framebuffer object) must give the GL
// 3.3 context's pixels.
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>
#include <GL/osmesa.h>
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "frame.hpp"
#include "lucent/build.hpp"
#include "lucent/gl.hpp"
#include "lucent/render.hpp"

namespace lucent {
namespace {

constexpr int kSize = 128;

// The OSMesa entry points, opened with dlopen as lucent_render does (it is not linked).
decltype(&OSMesaGetProcAddress) get_proc_address = nullptr;

void* loader(const char* name) {
  return reinterpret_cast<void*>(get_proc_address(name));
}

template <class F>
F symbol(void* library, const char* name) {
  void* address = dlsym(library, name);
  if (!address) throw std::runtime_error(std::string("libOSMesa has no ") + name);
  F f;
  std::memcpy(&f, &address, sizeof f);
  return f;
}

// The entry point `name` through `loader` into `entry`; throws when there is none.
template <class F>
void load_entry(void* (*loader)(const char*), F& entry, const char* name) {
  void* address = loader(name);
  if (!address) throw std::runtime_error(std::string("no ") + name);
  std::memcpy(&entry, &address, sizeof entry);
}

// kSize x kSize RGBA8 pixels, row 0 at the bottom (as OpenGL reads them), as an Image (row 0 at the top).
Image image_from_bottom_up(const uint8_t* pixels) {
  Image out(kSize, kSize);
  const std::size_t row = std::size_t(kSize) * 4;
  for (int y = 0; y < kSize; ++y)
    std::memcpy(out.rgba.data() + std::size_t(y) * row, pixels + std::size_t(kSize - 1 - y) * row, row);
  return out;
}

// What both test contexts (OSMesa's core profile, EGL's OpenGL ES) call alike.
struct CommonCalls {
  PFNGLVIEWPORTPROC Viewport = nullptr;
  PFNGLCLEARCOLORPROC ClearColor = nullptr;
  PFNGLCLEARPROC Clear = nullptr;
  PFNGLFINISHPROC Finish = nullptr;
  PFNGLBINDBUFFERPROC BindBuffer = nullptr;
  PFNGLBUFFERSUBDATAPROC BufferSubData = nullptr;
  void load_common(void* (*loader)(const char*)) {
    load_entry(loader, Viewport, "glViewport");
    load_entry(loader, ClearColor, "glClearColor");
    load_entry(loader, Clear, "glClear");
    load_entry(loader, Finish, "glFinish");
    load_entry(loader, BindBuffer, "glBindBuffer");
    load_entry(loader, BufferSubData, "glBufferSubData");
  }
  void clear() {
    Viewport(0, 0, kSize, kSize);
    ClearColor(0, 0, 0, 1);
    Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  }
};

// A 3.3 core context drawing into `pixels` (kSize x kSize RGBA8, row 0 at the bottom), made current.
struct TestContext : CommonCalls {
  OSMesaContext context = nullptr;
  decltype(&OSMesaMakeCurrent) make_current = nullptr;
  std::vector<uint8_t> pixels = std::vector<uint8_t>(std::size_t(kSize) * kSize * 4);
  PFNGLGETBUFFERSUBDATAPROC GetBufferSubData = nullptr;
  PFNGLENABLEPROC Enable = nullptr;
  PFNGLISENABLEDPROC IsEnabled = nullptr;
  PFNGLBLENDFUNCSEPARATEPROC BlendFuncSeparate = nullptr;
  PFNGLDEPTHMASKPROC DepthMask = nullptr;
  PFNGLGETINTEGERVPROC GetIntegerv = nullptr;
  PFNGLGETBOOLEANVPROC GetBooleanv = nullptr;

  TestContext() {
    void* library = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_LOCAL);
    if (!library) throw std::runtime_error("cannot load libOSMesa.so.8");
    auto create = symbol<decltype(&OSMesaCreateContextAttribs)>(library, "OSMesaCreateContextAttribs");
    make_current = symbol<decltype(&OSMesaMakeCurrent)>(library, "OSMesaMakeCurrent");
    get_proc_address = symbol<decltype(&OSMesaGetProcAddress)>(library, "OSMesaGetProcAddress");
    // clang-format off
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    // clang-format on
    context = create(attribs, nullptr);
    if (!context) throw std::runtime_error("OSMesa: no 3.3 core context");
    current();
    load_common(loader);
    load_entry(loader, GetBufferSubData, "glGetBufferSubData");
    load_entry(loader, Enable, "glEnable");
    load_entry(loader, IsEnabled, "glIsEnabled");
    load_entry(loader, BlendFuncSeparate, "glBlendFuncSeparate");
    load_entry(loader, DepthMask, "glDepthMask");
    load_entry(loader, GetIntegerv, "glGetIntegerv");
    load_entry(loader, GetBooleanv, "glGetBooleanv");
  }
  void current() {
    if (!make_current(context, pixels.data(), GL_UNSIGNED_BYTE, kSize, kSize))
      throw std::runtime_error("OSMesa: cannot make the test context current");
  }
  // The buffer as an Image (row 0 at the top).
  Image image() {
    Finish();
    return image_from_bottom_up(pixels.data());
  }
  std::vector<uint32_t> buffer(unsigned name, std::size_t values) {
    std::vector<uint32_t> out(values);
    BindBuffer(GL_COPY_READ_BUFFER, name);
    GetBufferSubData(GL_COPY_READ_BUFFER, 0, GLsizeiptr(values * sizeof(uint32_t)), out.data());
    BindBuffer(GL_COPY_READ_BUFFER, 0);
    return out;
  }
};

TestContext& context() {
  static TestContext c;
  c.current();
  return c;
}

// An OpenGL ES 3.0 context without a window: EGL on Mesa's surfaceless platform (libEGL opened with
// dlopen, as OSMesa is), drawing into a kSize x kSize framebuffer object (RGBA8 colour, 24-bit depth)
// whose pixels glReadPixels returns. Throws when the system offers no such context.
struct EsContext : CommonCalls {
  void* library = nullptr;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  decltype(&eglMakeCurrent) make_current = nullptr;
  PFNGLREADPIXELSPROC ReadPixels = nullptr;
  PFNGLBINDFRAMEBUFFERPROC BindFramebuffer = nullptr;
  std::string version;

  EsContext() {
    library = dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL);
    if (!library) throw std::runtime_error("cannot load libEGL.so.1");
    auto get_display = symbol<decltype(&eglGetPlatformDisplay)>(library, "eglGetPlatformDisplay");
    auto initialize = symbol<decltype(&eglInitialize)>(library, "eglInitialize");
    auto bind_api = symbol<decltype(&eglBindAPI)>(library, "eglBindAPI");
    auto choose_config = symbol<decltype(&eglChooseConfig)>(library, "eglChooseConfig");
    auto create_context = symbol<decltype(&eglCreateContext)>(library, "eglCreateContext");
    make_current = symbol<decltype(&eglMakeCurrent)>(library, "eglMakeCurrent");
    es_get_proc_address = symbol<decltype(&eglGetProcAddress)>(library, "eglGetProcAddress");
    display = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (display == EGL_NO_DISPLAY || !initialize(display, &major, &minor))
      throw std::runtime_error("EGL: no surfaceless display");
    if (!bind_api(EGL_OPENGL_ES_API)) throw std::runtime_error("EGL: no OpenGL ES");
    const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_SURFACE_TYPE,
                                     EGL_PBUFFER_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    if (!choose_config(display, config_attribs, &config, 1, &configs) || configs == 0)
      throw std::runtime_error("EGL: no OpenGL ES 3 configuration");
    const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0, EGL_NONE};
    context = create_context(display, config, EGL_NO_CONTEXT, context_attribs);
    if (context == EGL_NO_CONTEXT) throw std::runtime_error("EGL: no OpenGL ES 3.0 context");
    current();
    auto load = [](auto& entry, const char* name) { load_entry(es_loader, entry, name); };
    PFNGLGENFRAMEBUFFERSPROC GenFramebuffers = nullptr;
    PFNGLGENRENDERBUFFERSPROC GenRenderbuffers = nullptr;
    PFNGLBINDRENDERBUFFERPROC BindRenderbuffer = nullptr;
    PFNGLRENDERBUFFERSTORAGEPROC RenderbufferStorage = nullptr;
    PFNGLFRAMEBUFFERRENDERBUFFERPROC FramebufferRenderbuffer = nullptr;
    PFNGLCHECKFRAMEBUFFERSTATUSPROC CheckFramebufferStatus = nullptr;
    PFNGLGETSTRINGPROC GetString = nullptr;
    load(GenFramebuffers, "glGenFramebuffers");
    load(GenRenderbuffers, "glGenRenderbuffers");
    load(BindRenderbuffer, "glBindRenderbuffer");
    load(RenderbufferStorage, "glRenderbufferStorage");
    load(FramebufferRenderbuffer, "glFramebufferRenderbuffer");
    load(CheckFramebufferStatus, "glCheckFramebufferStatus");
    load(GetString, "glGetString");
    load_common(es_loader);
    load(ReadPixels, "glReadPixels");
    load(BindFramebuffer, "glBindFramebuffer");
    version = reinterpret_cast<const char*>(GetString(GL_VERSION));
    GLuint framebuffer = 0, buffers[2] = {0, 0};
    GenFramebuffers(1, &framebuffer);
    GenRenderbuffers(2, buffers);
    BindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    BindRenderbuffer(GL_RENDERBUFFER, buffers[0]);
    RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, kSize, kSize);
    FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, buffers[0]);
    BindRenderbuffer(GL_RENDERBUFFER, buffers[1]);
    RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, kSize, kSize);
    FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, buffers[1]);
    if (CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("OpenGL ES: the framebuffer object is not complete");
  }
  void current() {
    if (!make_current(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context))
      throw std::runtime_error("EGL: cannot make the ES context current");
  }
  // The framebuffer as an Image (row 0 at the top).
  Image image() {
    Finish();
    std::vector<uint8_t> pixels(std::size_t(kSize) * kSize * 4);
    ReadPixels(0, 0, kSize, kSize, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
    return image_from_bottom_up(pixels.data());
  }

  static decltype(&eglGetProcAddress) es_get_proc_address;
  static void* es_loader(const char* name) { return reinterpret_cast<void*>(es_get_proc_address(name)); }
};
decltype(&eglGetProcAddress) EsContext::es_get_proc_address = nullptr;

EsContext& es_context() {
  static EsContext c;
  c.current();
  return c;
}

struct Scene3 {
  Camera camera;
  BspModel model;
};

// The pinwheel (three quads overlapping cyclically: only split fragments order them), its objects in
// the given blend modes.
Scene3 pinwheel(std::vector<BlendMode> modes) {
  const Scene scene = generate_scene("pinwheel");
  Scene3 s{default_cameras(scene.bounds())[0], build_bsp(scene).model};
  for (std::size_t o = 0; o < s.model.objects.size(); ++o)
    s.model.objects[o].blend = uint8_t(modes[o % modes.size()]);
  return s;
}

void mvp_of(const BspModel& model, const Camera& camera, float mvp[16]) {
  const detail::FrameTransform frame = detail::frame_transform(model, camera, kSize, kSize);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) mvp[4 * c + r] = float(frame.view_projection[c][r]);
}

Image reference(const Scene3& s) {
  Renderer renderer;
  RenderSettings settings;
  settings.width = settings.height = kSize;
  std::vector<uint32_t> order;
  back_to_front_triangles(s.model, view_of(s.camera), OrderMethod::Bsp, order);
  return renderer.draw_sorted(s.model, s.camera, order, settings).image;
}

// The triangles of an index list in the opposite order (each triangle's own indices kept).
std::vector<uint32_t> reversed_triangles(const std::vector<uint32_t>& order) {
  const std::size_t n = order.size() / 3;
  std::vector<uint32_t> back(order.size());
  for (std::size_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) back[3 * t + k] = order[3 * (n - 1 - t) + k];
  return back;
}

Image draw_gl(const Scene3& s, bool reversed) {
  TestContext& c = context();
  GlModel gpu(s.model, loader);
  gpu.update(view_of(s.camera));
  if (reversed) {
    const std::size_t n = gpu.translucent_triangles();
    const std::vector<uint32_t> back = reversed_triangles(c.buffer(gpu.element_buffer(), 3 * n));
    c.BindBuffer(GL_COPY_WRITE_BUFFER, gpu.element_buffer());
    c.BufferSubData(GL_COPY_WRITE_BUFFER, 0, GLsizeiptr(back.size() * sizeof(uint32_t)), back.data());
    c.BindBuffer(GL_COPY_WRITE_BUFFER, 0);
  }
  float mvp[16];
  mvp_of(s.model, s.camera, mvp);
  c.clear();
  gpu.draw(mvp);
  return c.image();
}

// The draw of draw_gl in the ES context: the model's order, or that order reversed (uploaded over the
// translucent part of the element buffer: ES 3.0 cannot read a buffer back, and the order is known).
Image draw_es(const Scene3& s, bool reversed) {
  EsContext& c = es_context();
  GlModel gpu(s.model, EsContext::es_loader);
  const View view = view_of(s.camera);
  gpu.update(view);
  if (reversed) {
    const std::size_t n = gpu.translucent_triangles();
    std::vector<uint32_t> order(3 * n);
    BackToFrontOrder(s.model).indices(view, order.data());
    const std::vector<uint32_t> back = reversed_triangles(order);
    c.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu.element_buffer());
    c.BufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0, GLsizeiptr(back.size() * sizeof(uint32_t)), back.data());
    c.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
  }
  float mvp[16];
  mvp_of(s.model, s.camera, mvp);
  c.clear();
  gpu.draw(mvp);
  return c.image();
}

// OpenGL ES 3.0: GlModel compiles its `#version 300 es` shaders and draws the pixels of the GL 3.3
// core context, for every blend mode; the reversed order differs there too (so the comparison can fail).
TEST(GlModel, AnEs3ContextDrawsTheGl33ContextsPixels) {
  es_context();
  std::printf("  ES context: %s\n", es_context().version.c_str());
  EXPECT_EQ(es_context().version.rfind("OpenGL ES 3.", 0), 0u) << es_context().version;
  for (const auto& modes :
       {std::vector<BlendMode>{BlendMode::Over},
        std::vector<BlendMode>{BlendMode::Over, BlendMode::Premultiplied, BlendMode::Transmit},
        std::vector<BlendMode>{BlendMode::Transmit, BlendMode::Additive, BlendMode::Over}}) {
    const Scene3 s = pinwheel(modes);
    const Image gl33 = draw_gl(s, false), es = draw_es(s, false);
    const ImageMetrics m = compare_images(es, gl33), to_renderer = compare_images(es, reference(s));
    std::printf("  ES against GL 3.3, %zu modes: max %d  >2: %.4f%% (against the renderer: %.4f%%)\n",
                modes.size(), m.max_abs, 100.0 * m.frac_gt2, 100.0 * to_renderer.frac_gt2);
    EXPECT_LE(m.frac_gt2, 0.002);
    EXPECT_LE(to_renderer.frac_gt2, 0.002);
  }
  const Scene3 s = pinwheel({BlendMode::Over});
  const ImageMetrics wrong = compare_images(draw_es(s, true), draw_gl(s, false));
  std::printf("  ES reversed against GL 3.3: max %d  >2: %.3f%%\n", wrong.max_abs, 100.0 * wrong.frac_gt2);
  EXPECT_GE(wrong.frac_gt2, 0.005);
  EXPECT_GE(wrong.max_abs, 20);
}

TEST(GlModel, MatchesTheRenderersSortedDrawWithBlendingPerObject) {
  for (const auto& modes :
       {std::vector<BlendMode>{BlendMode::Over},
        std::vector<BlendMode>{BlendMode::Over, BlendMode::Premultiplied, BlendMode::Transmit},
        std::vector<BlendMode>{BlendMode::Transmit, BlendMode::Additive, BlendMode::Over}}) {
    const Scene3 s = pinwheel(modes);
    ASSERT_GT(s.model.nodes.size(), 0u);
    const Image expected = reference(s);
    const Image got = draw_gl(s, false);
    const ImageMetrics m = compare_images(got, expected);
    std::printf("  pinwheel, %zu modes: max %d  >2: %.4f%%\n", modes.size(), m.max_abs, 100.0 * m.frac_gt2);
    // Within 2 per channel everywhere but rasterisation differences at a few edge pixels (llvmpipe's
    // 24-bit depth here against the renderer's 32-bit float depth, derivative face normals).
    EXPECT_LE(m.frac_gt2, 0.002);
  }
}

TEST(GlModel, VerticesSharedByTwoObjectsGetEachObjectsColour) {
  Scene3 s = pinwheel({BlendMode::Over});
  // Every second triangle of object 0 goes to a new object of another colour and mode, so that vertices
  // the builder shared within object 0 are now shared by two objects (GlModel splits them).
  BspObject other = s.model.objects[0];
  other.base_rgba[0] = 0.2f;
  other.base_rgba[1] = 0.9f;
  other.base_rgba[3] = 0.7f;
  other.blend = uint8_t(BlendMode::Premultiplied);
  s.model.objects.push_back(other);
  bool odd = false;
  for (uint32_t& o : s.model.triangle_object)
    if (o == 0 && (odd = !odd)) o = uint32_t(s.model.objects.size() - 1);
  std::vector<int64_t> owner(s.model.vertex_count(), -1);
  bool shared = false;
  for (std::size_t t = 0; t < s.model.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      int64_t& v = owner[s.model.indices[3 * t + k]];
      shared |= v >= 0 && v != s.model.triangle_object[t];
      v = s.model.triangle_object[t];
    }
  ASSERT_TRUE(shared);
  const ImageMetrics m = compare_images(draw_gl(s, false), reference(s));
  std::printf("  shared vertices split: max %d  >2: %.4f%%\n", m.max_abs, 100.0 * m.frac_gt2);
  EXPECT_LE(m.frac_gt2, 0.002);
}

TEST(GlModel, TheReversedOrderDiffersVisibly) {
  const Scene3 s = pinwheel({BlendMode::Over});
  const Image expected = reference(s);
  const ImageMetrics right = compare_images(draw_gl(s, false), expected);
  const ImageMetrics wrong = compare_images(draw_gl(s, true), expected);
  std::printf("  reversed: max %d  >2: %.3f%% (in order: %.4f%%)\n", wrong.max_abs, 100.0 * wrong.frac_gt2,
              100.0 * right.frac_gt2);
  EXPECT_LE(right.frac_gt2, 0.002);
  EXPECT_GE(wrong.frac_gt2, 0.005);  // measured 1.1%: where the three quads overlap
  EXPECT_GE(wrong.max_abs, 20);
}

TEST(GlModel, PartialUploadsGiveTheFullUploadsBuffer) {
  const Scene scene = generate_scene("nested-shells");
  const BspModel model = build_bsp(scene).model;
  const Camera camera = default_cameras(scene.bounds())[0];
  TestContext& c = context();
  GlModel gpu(model, loader);
  const std::size_t values = model.indices.size(), translucent = 3 * gpu.translucent_triangles();
  ASSERT_GT(translucent, 0u);
  BackToFrontOrder order(model);
  std::vector<uint32_t> expected(values);
  std::size_t partial_bytes = 0, frames_with_change = 0;
  const int kFrames = 60;
  for (int f = 0; f < kFrames; ++f) {
    // An orbit around the target, 1 degree a frame.
    const double a = f * 3.14159265358979 / 180.0;
    View view;
    const glm::dvec3 offset = camera.eye - camera.target;
    view.eye[0] = camera.target.x + offset.x * std::cos(a) - offset.z * std::sin(a);
    view.eye[1] = camera.eye.y;
    view.eye[2] = camera.target.z + offset.x * std::sin(a) + offset.z * std::cos(a);
    gpu.update(view);
    if (f == 0) {
      ASSERT_EQ(gpu.last_uploaded_bytes(), translucent * sizeof(uint32_t));
    } else {
      partial_bytes += gpu.last_uploaded_bytes();
      frames_with_change += gpu.last_uploaded_bytes() > 0;
      ASSERT_LT(gpu.last_uploaded_bytes(), translucent * sizeof(uint32_t) + 1);
    }
    // A fresh GlModel's first update is a full upload of the same order.
    GlModel full(model, loader);
    full.update(view);
    const std::vector<uint32_t> got = c.buffer(gpu.element_buffer(), values);
    ASSERT_EQ(got, c.buffer(full.element_buffer(), values)) << "frame " << f;
    // And both are the runtime's order followed by the opaque triangles.
    order.indices(view, expected.data());
    std::copy(model.indices.begin() + std::ptrdiff_t(translucent), model.indices.end(),
              expected.begin() + std::ptrdiff_t(translucent));
    ASSERT_EQ(got, expected) << "frame " << f;
  }
  std::printf("  %d frames: %zu of %zu frames changed, %.1f%% of a full upload per frame on average\n",
              kFrames, frames_with_change, std::size_t(kFrames - 1),
              100.0 * double(partial_bytes) / double((kFrames - 1) * translucent * sizeof(uint32_t)));
  EXPECT_GT(frames_with_change, 0u);
  EXPECT_LT(partial_bytes, (kFrames - 1) * translucent * sizeof(uint32_t));
}

TEST(GlModel, DrawRestoresTheStateItChanges) {
  const Scene3 s = pinwheel({BlendMode::Transmit});
  TestContext& c = context();
  GlModel gpu(s.model, loader);
  gpu.update(view_of(s.camera));
  c.Enable(GL_CULL_FACE);
  c.Enable(GL_BLEND);
  c.BlendFuncSeparate(GL_DST_COLOR, GL_ZERO, GL_ONE, GL_ZERO);
  c.DepthMask(GL_FALSE);
  float mvp[16];
  mvp_of(s.model, s.camera, mvp);
  gpu.draw(mvp);
  // (state, the value set before draw): the program and vertex array were none.
  const std::pair<GLenum, GLint> kept[] = {{GL_BLEND_SRC_RGB, GL_DST_COLOR},
                                           {GL_BLEND_DST_RGB, GL_ZERO},
                                           {GL_CURRENT_PROGRAM, 0},
                                           {GL_VERTEX_ARRAY_BINDING, 0}};
  for (const auto& [state, value] : kept) {
    GLint now = -1;
    c.GetIntegerv(state, &now);
    EXPECT_EQ(now, value) << "state 0x" << std::hex << state;
  }
  GLboolean mask = GL_TRUE;
  c.GetBooleanv(GL_DEPTH_WRITEMASK, &mask);
  EXPECT_EQ(mask, GL_FALSE);
  EXPECT_TRUE(c.IsEnabled(GL_CULL_FACE));
  EXPECT_TRUE(c.IsEnabled(GL_BLEND));
  EXPECT_FALSE(c.IsEnabled(GL_DEPTH_TEST));
}

TEST(GlModel, ALoaderWithoutAnEntryPointIsNamed) {
  context();
  const Scene3 s = pinwheel({BlendMode::Over});
  auto partial = [](const char* name) -> void* {
    return std::strcmp(name, "glBufferSubData") == 0 ? nullptr : loader(name);
  };
  try {
    GlModel gpu(s.model, partial);
    FAIL() << "no error";
  } catch (const GlError& e) {
    EXPECT_NE(std::string(e.what()).find("glBufferSubData"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lucent
