// The OSMesa context: one per process, OpenGL 4.5 core profile, entry points loaded through
// OSMesaGetProcAddress. This is the only file that includes GL/osmesa.h.
#include "gl_functions.hpp"

#include <GL/osmesa.h>

#include <cstdio>
#include <string>

#include "lucent/render.hpp"

namespace lucent::gl {

#define LUCENT_GL_DEFINE(type, name) type name = nullptr;
LUCENT_GL_FUNCTIONS(LUCENT_GL_DEFINE)
#undef LUCENT_GL_DEFINE

namespace {

struct Context {
  OSMesaContext context = nullptr;
  // OSMesa needs a colour buffer to make a context current; everything is drawn into FBOs, so a tiny
  // one is enough.
  unsigned char window[4 * 4 * 4] = {};
};

Context create() {
  Context c;
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                         OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 4, OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
  c.context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!c.context) throw RenderError("OSMesa: cannot create an OpenGL 4.5 core-profile context");
  if (!OSMesaMakeCurrent(c.context, c.window, GL_UNSIGNED_BYTE, 4, 4))
    throw RenderError("OSMesa: cannot make the context current");
#define LUCENT_GL_LOAD(type, name)                                                       \
  name = reinterpret_cast<type>(OSMesaGetProcAddress("gl" #name));                      \
  if (!name) throw RenderError("OSMesa: no entry point gl" #name);
  LUCENT_GL_FUNCTIONS(LUCENT_GL_LOAD)
#undef LUCENT_GL_LOAD
  return c;
}

}  // namespace

void ensure_context() {
  // Created once and kept until exit: llvmpipe contexts are expensive, and every Renderer shares it.
  static Context context = create();
  if (OSMesaGetCurrentContext() != context.context &&
      !OSMesaMakeCurrent(context.context, context.window, GL_UNSIGNED_BYTE, 4, 4))
    throw RenderError("OSMesa: cannot make the context current");
}

void check(const char* step) {
  const GLenum error = GetError();
  if (error != GL_NO_ERROR) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", unsigned(error));
    throw RenderError(std::string("OpenGL error ") + code + " in " + step);
  }
}

}  // namespace lucent::gl
