// lucent/gl.hpp — lucent_gl: draws a BspModel in the caller's OpenGL context, opaque first, then the
// translucent triangles back to front, updating the index buffer from frame to frame.
//
// It needs an OpenGL 3.3 core (or compatibility) or OpenGL ES 3.0 context, current on the calling
// thread, and a loader: a function that returns the address of a GL entry point by name
// (glfwGetProcAddress, SDL_GL_GetProcAddress, eglGetProcAddress, OSMesaGetProcAddress, ...). lucent_gl
// loads the few entry points it uses itself and links no GL library; it links lucent_runtime only.
// With an ES context (GL_VERSION starting "OpenGL ES") the shaders are `#version 300 es` with highp
// floats; every call lucent_gl makes is in ES 3.0. tests/gl draws the same scenes in an ES context
// (EGL on Mesa's surfaceless platform, llvmpipe; Mesa gives ES 3.2 for the 3.0 request) and in an
// OSMesa GL 3.3 core context and requires the same pixels.
//
// Using it (examples/orbit is a whole program):
//   once:        BspModel model = read_lbsp(path); GlModel gpu(model, loader);
//                (compiles its shader program, uploads the vertex data and the opaque triangles'
//                indices, and prepares the model's OrderUpdate).
//   every frame: gpu.update(view) (the order for the eye: the first call uploads the whole translucent
//                index buffer, later ones only the byte ranges OrderUpdate reports changed, with
//                glBufferSubData), then gpu.draw(mvp) into the caller's bound framebuffer and viewport.
//                `mvp` maps the model's stored positions (world minus model.origin) to clip space; for
//                a moving model (SceneOrder) give update() SceneOrder::local_view(i, view) and fold the
//                model's transform into mvp, and draw the models in SceneOrder::order(view)'s order.
//   moved from:  only destroy or assign to it.
//   destroy:     with the same context (or one sharing its objects) current; the GL objects are deleted.
//
// What draw() draws. Colour = vertex colour x the object's base RGBA (BspObject::base_rgba, baked into
// the vertex data at upload); Flat shading uses it as is, Lit multiplies it by ambient + (1 - ambient) *
// |n.l| (vertex normals; the face normal where a vertex has none). Object textures are not drawn (the
// model names them by path; lucent_gl loads no images). The opaque triangles are drawn with depth test
// on (GL_LESS), depth writes on and no blending, with the caller's face culling; the translucent ones
// after them in the last update()'s order, depth test on (GL_LESS), depth writes off, culling off and
// blending per object as BspObject::blend says (c the shaded colour, a its alpha):
//   mode               writes        colour factors (src, dst)        alpha factors (src, dst)
//   over (0)           (c, a)        SRC_ALPHA, ONE_MINUS_SRC_ALPHA   ONE, ONE_MINUS_SRC_ALPHA
//   premultiplied (1)  (a c, a)      ONE, ONE_MINUS_SRC_ALPHA         ONE, ONE_MINUS_SRC_ALPHA
//   transmit (2)       (c, a |n.v|)  ONE, SRC_ALPHA                   ZERO, ONE
//   additive (3)       (c, a)        SRC_ALPHA, ONE                   ZERO, ONE
// (n the face normal, v towards the eye: the same operators as lucent_render's sorted draw, whose images
// lucent_gl reproduces; tests/gl compares them). Consecutive triangles of one mode are one
// glDrawElements call.
//
// GL state. draw() sets and afterwards restores: the program, the vertex array binding, GL_BLEND, the
// blend functions and equations, GL_DEPTH_TEST, the depth function, the depth write mask and GL_CULL_FACE.
// It leaves alone the framebuffer, viewport, colour mask, stencil and scissor state. update() and the
// constructor change the GL_ARRAY_BUFFER binding and restore it; the element buffer is bound only inside
// lucent_gl's own vertex array.
//
// Memory. The vertex buffer holds 10 floats per vertex (position, normal, colour); a vertex that
// triangles of several objects share is stored once per object (its colour depends on the object), so
// the model is then copied with those vertices split. The element buffer holds every triangle's three
// uint32 indices: translucent ones first (rewritten by update()), opaque ones after them (uploaded once).
// The model must outlive the GlModel, unchanged (the OrderUpdate keeps a pointer to it, or to the copy).
//
// Threading: a GlModel is used by one thread at a time, the one whose context is current.
//
// Errors: a loader without one of the entry points, a shader that does not compile or link, or a GL
// error after the upload throw GlError with a message naming the entry point or the step; a model that
// is not valid, or has no vertex positions (MappedLbsp::model()), throws std::invalid_argument. draw()
// and update() do not call glGetError (it can stall the pipeline): call it yourself when debugging.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "lucent/runtime.hpp"

namespace lucent {

/// The GL work could not be done: missing entry point, shader error, GL error (the message says which).
class GlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Returns the address of a GL entry point ("glBufferSubData"), or null when there is none.
using GlLoader = void* (*)(const char* name);

struct GlDrawSettings {
  bool lit = false;                               ///< false: flat (unlit) colours
  float light_direction[3] = {0.3f, 0.5f, 0.8f};  ///< towards the light, model frame (Lit); normalised
  float ambient = 0.25f;                          ///< Lit: share of the colour the light does not scale
};

class GlModel {
 public:
  /// Once, with the context current: loads the entry points, compiles the program, uploads the vertex
  /// data and the opaque indices. Throws GlError or std::invalid_argument (see the errors above).
  GlModel(const BspModel& model, GlLoader loader);
  GlModel(const BspModel&&, GlLoader) = delete;  // would keep a pointer to a temporary
  GlModel(GlModel&&) noexcept;
  GlModel& operator=(GlModel&&) noexcept;
  ~GlModel();  ///< deletes the program, buffers and vertex array (the context must be current)

  /// Orders the translucent triangles for `view` (the model's own frame) and uploads what changed: the
  /// whole translucent index buffer on the first call, afterwards only OrderUpdate's changed ranges.
  void update(const View& view);
  /// Draws opaque, then translucent in the last update()'s order (none before the first update()).
  void draw(const float mvp[16], const GlDrawSettings& settings = {});

  /// The byte ranges the last update() uploaded (of the element buffer, which starts with the
  /// translucent indices); all of them after the first call.
  const std::vector<ByteRange>& last_uploaded_ranges() const;
  std::size_t last_uploaded_bytes() const;
  /// The element buffer's GL name: translucent indices (3 per triangle, in the current order), then the
  /// opaque ones. For tests and debugging; drawing never needs it.
  unsigned element_buffer() const;
  std::size_t translucent_triangles() const;
  std::size_t opaque_triangles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lucent
