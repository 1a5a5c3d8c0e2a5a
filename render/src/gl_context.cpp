// The OSMesa context: one per process, OpenGL 4.5 core profile, entry points loaded through
// OSMesaGetProcAddress. This is the only file that includes GL/osmesa.h.
//
// libOSMesa is opened when the first context is made, not linked: it brings LLVM, whose loading at
// start-up cost every lucent command tens of milliseconds (README, "Library API", has the measurement),
// and only drawing needs it.
#include "gl_functions.hpp"

#include <GL/osmesa.h>
#include <dlfcn.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "lucent/render.hpp"

namespace lucent::gl {

#define LUCENT_GL_DEFINE(type, name) type name = nullptr;
LUCENT_GL_FUNCTIONS(LUCENT_GL_DEFINE)
#undef LUCENT_GL_DEFINE

namespace {

// The four OSMesa entry points lucent calls, from the library opened on first use (kept open).
struct OSMesa {
  decltype(&OSMesaCreateContextAttribs) create_context_attribs = nullptr;
  decltype(&OSMesaMakeCurrent) make_current = nullptr;
  decltype(&OSMesaGetCurrentContext) get_current_context = nullptr;
  decltype(&OSMesaGetProcAddress) get_proc_address = nullptr;
};

OSMesa open_osmesa() {
  void* library = nullptr;
  for (const char* name : {"libOSMesa.so.8", "libOSMesa.so"})
    if ((library = dlopen(name, RTLD_NOW | RTLD_LOCAL))) break;
  if (!library) {
    const char* why = dlerror();
    throw RenderError(std::string("OSMesa: cannot load libOSMesa.so.8 (package libosmesa6): ") +
                      (why ? why : "not found"));
  }
  OSMesa api;
  auto load = [&](auto& entry, const char* name) {
    void* address = dlsym(library, name);
    if (!address) throw RenderError(std::string("OSMesa: libOSMesa has no ") + name);
    static_assert(sizeof entry == sizeof address);
    std::memcpy(&entry, &address, sizeof entry);  // object to function pointer, as POSIX allows
  };
  load(api.create_context_attribs, "OSMesaCreateContextAttribs");
  load(api.make_current, "OSMesaMakeCurrent");
  load(api.get_current_context, "OSMesaGetCurrentContext");
  load(api.get_proc_address, "OSMesaGetProcAddress");
  return api;
}

const OSMesa& osmesa() {
  static const OSMesa api = open_osmesa();
  return api;
}

struct Context {
  OSMesaContext context = nullptr;
  // OSMesa needs a colour buffer to make a context current; everything is drawn into FBOs, so a tiny
  // one is enough.
  unsigned char window[4 * 4 * 4] = {};
};

Context create() {
  Context c;
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         4,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         5,
                         0};
  const OSMesa& api = osmesa();
  c.context = api.create_context_attribs(attribs, nullptr);
  if (!c.context) throw RenderError("OSMesa: cannot create an OpenGL 4.5 core-profile context");
  if (!api.make_current(c.context, c.window, GL_UNSIGNED_BYTE, 4, 4))
    throw RenderError("OSMesa: cannot make the context current");
#define LUCENT_GL_LOAD(type, name)                                 \
  name = reinterpret_cast<type>(api.get_proc_address("gl" #name)); \
  if (!name) throw RenderError("OSMesa: no entry point gl" #name);
  LUCENT_GL_FUNCTIONS(LUCENT_GL_LOAD)
#undef LUCENT_GL_LOAD
  return c;
}

}  // namespace

void ensure_context() {
  // Created once and kept until exit: llvmpipe contexts are expensive, and every Renderer shares it.
  static Context context = create();
  if (osmesa().get_current_context() != context.context &&
      !osmesa().make_current(context.context, context.window, GL_UNSIGNED_BYTE, 4, 4))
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
