// Planar mirrors in the raster pipeline, one bounce, with the steps of the seed notes (the stencil
// mirror of M. J. Kilgard, "Improving Shadows and Reflections via the Stencil Buffer", NVIDIA 1999):
//   (1) eye behind the mirror plane: skip the reflection entirely (a client-side test);
//   (2) stencil: glStencilFunc(GL_NEVER, i + 1, ~0), glStencilOp(GL_REPLACE, ...), draw the mirror
//       polygon, so only its outline holds value i + 1 (each mirror its own value);
//   (3) with GL_EQUAL, i + 1 and GL_KEEP: the scene with the reflection matrix premultiplied to the
//       world matrix, gl_ClipDistance[0] against the mirror plane (what lies behind the mirror is cut
//       away, so nothing reflected comes nearer than the mirror), glFrontFace(GL_CW) while the
//       reflection is on (a reflection reverses every triangle's winding, so back-face culling would
//       otherwise cull the faces that face the mirrored eye); opaque triangles first, then the
//       translucent ones in the order for the mirrored eye (the BSP traversed at the eye reflected
//       through the plane: the real eye's order is wrong in the reflection);
//   (4) the mirror itself writing depth, colour masked, or blended "over" when its colour has alpha,
//       so objects behind the mirror stay hidden even where they are nearer than the reflected scene;
//       stencil off;
// then (5) the rest of the scene as usual (begin_frame and the caller). A mirror is not drawn in
// another mirror's reflection (one bounce). Known limit: where two mirrors overlap on screen, the later
// one's stencil wins there whatever their depths.
#include <stdexcept>
#include <string>

#include "renderer_impl.hpp"

namespace lucent {

namespace {

// The reflection of positions relative to `origin`: r -> R (origin + r) - origin.
glm::dmat4 relative_reflection(const Mirror& mirror, const glm::dvec3& origin) {
  const glm::dvec3 n = mirror.normal;
  const double d = mirror.offset + glm::dot(n, origin);
  glm::dmat4 r(1.0);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) r[c][k] -= 2.0 * n[c] * n[k];
  for (int k = 0; k < 3; ++k) r[3][k] = -2.0 * d * n[k];
  return r;
}

}  // namespace

glm::dmat4 reflection_matrix(const Mirror& mirror) {
  return relative_reflection(mirror, glm::dvec3(0.0));
}

Camera mirrored_camera(const Camera& camera, const Mirror& mirror) {
  const glm::dmat4 r = reflection_matrix(mirror);
  Camera c = camera;
  c.eye = glm::dvec3(r * glm::dvec4(camera.eye, 1.0));
  c.target = glm::dvec3(r * glm::dvec4(camera.target, 1.0));
  c.up = glm::dvec3(r * glm::dvec4(camera.up, 0.0));
  return c;
}

bool sees_front(const Camera& camera, const Mirror& mirror) {
  if (camera.orthographic) return glm::dot(mirror.normal, camera.target - camera.eye) < 0.0;
  return mirror.side(camera.eye) > 0.0;
}

namespace detail {

MirrorFrame mirror_frame(const FrameTransform& frame, const Mirror& mirror, const glm::dvec3& origin) {
  MirrorFrame f;
  f.frame = frame;
  const glm::dmat4 r = relative_reflection(mirror, origin);
  f.frame.view_projection = frame.view_projection * r;
  f.frame.eye = glm::dvec3(r * glm::dvec4(frame.eye, 1.0));
  f.frame.forward = glm::dvec3(r * glm::dvec4(frame.forward, 0.0));
  f.clip_plane = glm::dvec4(mirror.normal, mirror.offset + glm::dot(mirror.normal, origin));
  return f;
}

BspModel mirror_model(const Mirror& mirror, const BspModel& scene) {
  BspModel m;
  const glm::dvec3 origin(scene.origin[0], scene.origin[1], scene.origin[2]);
  for (int k = 0; k < 3; ++k) {
    m.origin[k] = scene.origin[k];
    m.bounds_min[k] = scene.bounds_min[k];
    m.bounds_max[k] = scene.bounds_max[k];
  }
  for (const glm::dvec3& p : mirror.polygon) {
    const glm::dvec3 r = p - origin;
    for (int k = 0; k < 3; ++k) {
      m.positions.push_back(float(r[k]));
      m.normals.push_back(float(mirror.normal[k]));
    }
  }
  for (uint32_t i = 1; i + 1 < uint32_t(mirror.polygon.size()); ++i) {
    m.indices.insert(m.indices.end(), {0, i, i + 1});
    m.triangle_object.push_back(0);
    m.triangle_source.push_back(i - 1);
  }
  BspObject o;
  for (int k = 0; k < 4; ++k) o.base_rgba[k] = mirror.color[k];
  o.translucent = false;
  m.objects.push_back(o);
  return m;
}

}  // namespace detail

RenderResult Renderer::draw_sorted_mirrored(const BspModel& model, const Camera& camera,
                                            const std::vector<uint32_t>& order,
                                            const std::vector<std::vector<uint32_t>>& mirror_orders,
                                            const RenderSettings& settings, const MirrorSteps& steps) {
  if (mirror_orders.size() != settings.mirrors.size())
    throw std::invalid_argument("render: " + std::to_string(mirror_orders.size()) + " mirror orders for " +
                                std::to_string(settings.mirrors.size()) + " mirrors");
  Impl::MirrorPass pass{mirror_orders, steps};
  return impl_->sorted_frame(model, camera, order, settings, &pass);
}

void Renderer::Impl::draw_mirrors(const BspModel& model, const GpuModel& gpu, const Camera& camera,
                                  const detail::FrameTransform& frame, const RenderSettings& settings,
                                  MirrorPass& pass) {
  const glm::dvec3 origin(model.origin[0], model.origin[1], model.origin[2]);
  const glm::dvec4 no_clip(0.0, 0.0, 0.0, 1.0);
  if (!mirror_vao) {
    gl::GenVertexArrays(1, &mirror_vao);
    gl::GenBuffers(1, &mirror_vbo);
  }
  for (std::size_t i = 0; i < settings.mirrors.size(); ++i) {
    const Mirror& mirror = settings.mirrors[i];
    // (1) Seen from behind, a mirror reflects nothing and is not drawn.
    if (pass.steps.eye_side_check && !sees_front(camera, mirror)) continue;
    const BspModel surface = detail::mirror_model(mirror, model);
    const GLsizei corners = GLsizei(surface.indices.size());
    std::vector<float> fan;
    for (uint32_t v : surface.indices)
      for (int k = 0; k < 3; ++k) fan.push_back(surface.positions[3 * v + k]);
    gl::BindVertexArray(mirror_vao);
    gl::BindBuffer(GL_ARRAY_BUFFER, mirror_vbo);
    gl::BufferData(GL_ARRAY_BUFFER, GLsizeiptr(fan.size() * sizeof(float)), fan.data(), GL_STREAM_DRAW);
    gl::EnableVertexAttribArray(0);
    gl::VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
    for (GLuint a = 1; a < 5; ++a) gl::DisableVertexAttribArray(a);
    const GLint stencil_value = GLint(i + 1);

    // (2) The mirror's outline into the stencil buffer.
    if (pass.steps.stencil) {
      gl::Enable(GL_STENCIL_TEST);
      gl::StencilMask(0xff);
      gl::StencilFunc(GL_NEVER, stencil_value, 0xff);
      gl::StencilOp(GL_REPLACE, GL_KEEP, GL_KEEP);
      gl::UseProgram(program);
      gl::Uniform1i(uniform(false, "u_pass"), kPassOpaque);
      use_run(int(BlendMode::Over), 0, false);  // untextured, no alpha test: the whole outline counts
      gl::DrawArrays(GL_TRIANGLES, 0, corners);
      gl::StencilFunc(GL_EQUAL, stencil_value, 0xff);
      gl::StencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    }

    // (3) The reflected scene, inside the outline, clipped to what is in front of the mirror.
    const detail::MirrorFrame mf = detail::mirror_frame(frame, mirror, origin);
    set_view(mf.frame.view_projection, mf.frame.eye, mf.frame.forward,
             pass.steps.clip_plane ? mf.clip_plane : no_clip);
    gl::Enable(GL_CLIP_DISTANCE0);
    gl::BindVertexArray(gpu.vao);
    gl::Enable(GL_DEPTH_TEST);
    gl::DepthFunc(GL_LESS);
    gl::Uniform1i(uniform(false, "u_pass"), kPassOpaque);
    draw_opaque(gpu, settings, pass.steps.flip_front_face);
    gl::DepthMask(GL_FALSE);
    gl::Enable(GL_BLEND);
    gl::BlendEquation(GL_FUNC_ADD);
    gl::Uniform1i(uniform(false, "u_pass"), kPassBlend);
    draw_order(gpu, pass.orders[i], settings, true);
    gl::Disable(GL_BLEND);
    gl::DepthMask(GL_TRUE);
    gl::Disable(GL_CLIP_DISTANCE0);
    set_view(frame.view_projection, frame.eye, frame.forward, no_clip);
    pass.triangles += (gpu.triangles - gpu.translucent) + pass.orders[i].size();

    // (4) The mirror's depth (hiding what lies behind it), its colour blended when it has one.
    gl::BindVertexArray(mirror_vao);
    gl::VertexAttrib4f(1, float(mirror.normal.x), float(mirror.normal.y), float(mirror.normal.z), 0.0f);
    gl::VertexAttrib4f(2, mirror.color.r, mirror.color.g, mirror.color.b, mirror.color.a);
    gl::VertexAttrib4f(3, 0.0f, 0.0f, 0.0f, 1.0f);
    gl::VertexAttrib4f(4, float(mirror.normal.x), float(mirror.normal.y), float(mirror.normal.z), 0.0f);
    const bool tinted = mirror.color.a > 0.0f;
    if (tinted) {
      gl::Enable(GL_BLEND);
      use_run(int(BlendMode::Over), 0, true);
      gl::Uniform1i(uniform(false, "u_pass"), kPassBlend);
    } else {
      gl::ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    }
    gl::DepthMask(pass.steps.mirror_depth ? GL_TRUE : GL_FALSE);
    gl::DrawArrays(GL_TRIANGLES, 0, corners);
    gl::ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl::DepthMask(GL_TRUE);
    gl::Disable(GL_BLEND);
    gl::Disable(GL_STENCIL_TEST);
    pass.triangles += surface.triangle_count();
  }
  gl::BindVertexArray(gpu.vao);
}

}  // namespace lucent
