// The exact CPU reference: one ray per sample, every hit found, sorted and composited in double, after
// T. Whitted, "An improved illumination model for shaded display", CACM 23(6), 1980 (rays through pixel
// centres), with the hits found by CGAL's AABB tree (P. Alliez, S. Tayeb, C. Wormser, "3D Fast
// Intersection and Distance Computation", CGAL User and Reference Manual).
//
// The triangles are projected with the renderer's matrices in double and clipped to the near and far
// planes (as depth_complexity() does), so a pixel's ray becomes the vertical segment x = sx, y = sy,
// z in [0, 1] of window space: projective maps keep lines straight, and window depth is the depth the
// GL methods compare. The AABB tree (Epick: exact predicates) lists every projected triangle the
// segment touches; each is then tested with exact orientation predicates and the rasteriser's top-left
// rule, so a sample on or within rounding of an edge that two triangles share belongs to exactly one of
// them (as on the GPU: each surface crossing is counted once), and its depth and perspective-correct
// barycentrics are computed in double. An edge is exactly shared when both triangles keep its projected
// corners; where the near or far plane (or a mirror's plane) cuts it, each side computes the cut point
// itself, and a sample within rounding of that cut edge may fall in both or neither. The nearest opaque
// hit ends the ray, except that an opaque hit whose alpha is below its object's cut-off (glTF MASK,
// RenderSettings::alpha_cutoff) is skipped, as the GL opaque pass discards it; translucent hits in front
// of the nearest are sorted far to near and blended in double with the blend equations of draw_sorted
// (render.hpp), each result clamped to [0, 1] as the RGBA8 target clamps it, rounded to 8 bits once at
// the end. Textures are sampled as GL samples them (bilinear, the sampler's wrap modes, no mipmaps,
// v = 0 at the bottom of the picture), for the colour and for the alpha test. N x N samples per pixel (a
// regular grid) are averaged before rounding.
// Rows are shared among threads with TBB; the result does not depend on the thread count.
// Mirrors (one bounce): a mirror's reflection is the scene projected with the reflection premultiplied
// and clipped in double to the mirror's front half-space, which is exactly what the reflected rays
// meet; see trace_with_mirrors.
#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <map>
#include <stdexcept>
#include <vector>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <tbb/parallel_for.h>

#include "frame.hpp"
#include "renderer_impl.hpp"

namespace lucent {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

using detail::edge_function;
using detail::owns_edge;
using detail::ScreenVertex;

// One projected (clipped) triangle: its screen corners, their clip w, and their barycentric
// coordinates in the model triangle it comes from.
struct ScreenTriangle {
  uint32_t source = 0;
  ScreenVertex v[3];
  double w[3];
  glm::dvec3 bary[3];
  bool own[3];  // own[k]: the edge opposite corner k follows the top-left rule
  double area = 0;
};

struct Hit {
  double z;
  glm::dvec4 value;  // what the blend unit receives (the mode's colour and alpha)
  int mode;
};

struct Texture {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // row 0 = v 0 (the bottom of the picture), as GL stores it

  // GL_LINEAR at level 0 with the wrap modes along u and v (GL 4.5, 8.14.2: the texel index i
  // wraps as repeat, clamps to [0, n - 1], or mirrors with period 2n).
  glm::dvec4 sample(glm::dvec2 uv, std::array<TextureWrap, 2> modes) const {
    const double s = uv.x * width - 0.5, t = uv.y * height - 0.5;
    const double fs = std::floor(s), ft = std::floor(t);
    const double a = s - fs, b = t - ft;
    auto wrap = [](double i, int n, TextureWrap mode) {
      const long long k = (long long)(i);
      switch (mode) {
        case TextureWrap::ClampToEdge:
          return int(std::clamp<long long>(k, 0, n - 1));
        case TextureWrap::MirroredRepeat: {
          const long long m = ((k % (2LL * n)) + 2LL * n) % (2LL * n);
          return int(m < n ? m : 2LL * n - 1 - m);
        }
        default:
          return int((k % n + n) % n);
      }
    };
    const int x0 = wrap(fs, width, modes[0]), x1 = wrap(fs + 1, width, modes[0]),
              y0 = wrap(ft, height, modes[1]), y1 = wrap(ft + 1, height, modes[1]);
    auto texel = [&](int x, int y) {
      const uint8_t* p = &rgba[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4];
      return glm::dvec4(p[0], p[1], p[2], p[3]) / 255.0;
    };
    return (texel(x0, y0) * (1 - a) + texel(x1, y0) * a) * (1 - b) +
           (texel(x0, y1) * (1 - a) + texel(x1, y1) * a) * b;
  }
};

Texture load_texture(const std::string& path) {
  Image image;
  try {
    image = read_png(path);
  } catch (const std::exception& e) {
    throw RenderError(std::string("texture: ") + e.what());
  }
  Texture t;
  t.width = image.width;
  t.height = image.height;
  t.rgba.resize(image.rgba.size());
  const std::size_t row = std::size_t(image.width) * 4;
  for (int y = 0; y < image.height; ++y)
    std::copy_n(image.rgba.begin() + std::ptrdiff_t(std::size_t(y) * row), row,
                t.rgba.begin() + std::ptrdiff_t(std::size_t(image.height - 1 - y) * row));
  return t;
}

// Sutherland-Hodgman against dot(plane, p) >= 0, carrying each vertex's barycentric coordinates.
void clip(std::vector<std::pair<glm::dvec4, glm::dvec3>>& poly, const glm::dvec4& plane,
          std::vector<std::pair<glm::dvec4, glm::dvec3>>& scratch) {
  scratch.clear();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    const double da = glm::dot(plane, a.first), db = glm::dot(plane, b.first);
    if (da >= 0) scratch.push_back(a);
    if ((da >= 0) != (db >= 0)) {
      const double f = da / (da - db);
      scratch.push_back({a.first + (b.first - a.first) * f, a.second + (b.second - a.second) * f});
    }
  }
  poly.swap(scratch);
}

class RayCaster {
 public:
  // `frame` projects the model (for a mirror's reflection: with the reflection premultiplied); only what
  // is on the positive side of `clip_plane` (relative to the model origin) is kept; with culling, the
  // front faces are clockwise on screen when `clockwise_front` (a reflection), else counter-clockwise;
  // `alpha_test` applies settings.alpha_cutoff (false for a mirror's outline).
  RayCaster(const BspModel& model, const RenderSettings& settings, const detail::FrameTransform& frame,
            const glm::dvec4& clip_plane = glm::dvec4(0.0, 0.0, 0.0, 1.0), bool clockwise_front = false,
            bool alpha_test = true)
      : model_(model),
        settings_(settings),
        frame_(frame),
        clip_plane_(clip_plane),
        clockwise_front_(clockwise_front),
        alpha_test_(alpha_test) {
    glm::dvec3 light(settings.light_direction[0], settings.light_direction[1], settings.light_direction[2]);
    light_ = glm::length(light) > 0.0 ? glm::normalize(light) : glm::dvec3(0.0, 0.0, 1.0);
    for (const BspObject& o : model.objects)
      if (!o.texture.empty() && !textures_.count(o.texture))
        textures_.emplace(o.texture, load_texture(o.texture));
    project();
  }

  // The composited colour of one sample at window position (sx, sy), in [0, 1].
  glm::dvec4 trace(double sx, double sy, std::vector<Primitive::Id>& ids, std::vector<Hit>& hits) const {
    double opaque_z = 1.0;
    glm::dvec4 opaque = background(settings_);
    gather(sx, sy, ids, hits, opaque_z, opaque);
    return composite(opaque, hits, opaque_z);
  }

  // The nearest opaque hit nearer than opaque_z (its depth and colour replace them) and every translucent
  // hit (into `hits`, unsorted) of the sample.
  void gather(double sx, double sy, std::vector<Primitive::Id>& ids, std::vector<Hit>& hits, double& opaque_z,
              glm::dvec4& opaque) const {
    ids.clear();
    hits.clear();
    const K::Segment_3 ray(K::Point_3(sx, sy, -1.0), K::Point_3(sx, sy, 2.0));
    tree_.all_intersected_primitives(ray, std::back_inserter(ids));
    for (const Primitive::Id& id : ids) {
      const ScreenTriangle& s = screen_[std::size_t(id - triangles_.begin())];
      double l[3];
      if (!covers(s, sx, sy, l)) continue;
      const double z = (l[0] * s.v[0].z + l[1] * s.v[1].z + l[2] * s.v[2].z);
      if (!(z >= 0.0 && z <= 1.0)) continue;
      const bool translucent = s.source < model_.translucent_triangles;
      if (!translucent && !(z < opaque_z)) continue;
      // Perspective-correct weights in the source triangle.
      double m[3], sum = 0;
      for (int k = 0; k < 3; ++k) sum += (m[k] = l[k] / s.w[k]);
      const glm::dvec3 bary = (m[0] * s.bary[0] + m[1] * s.bary[1] + m[2] * s.bary[2]) / sum;
      int mode = 0;
      double alpha = 1.0;
      const glm::dvec4 value = shade(s.source, bary, translucent, mode, alpha);
      if (!translucent && alpha < alpha_cutoff(s.source)) continue;  // alpha test (glTF MASK)
      if (translucent) {
        hits.push_back({z, value, mode});
      } else {
        opaque_z = z;
        opaque = value;
      }
    }
  }

  const RenderSettings& settings() const { return settings_; }

  static glm::dvec4 background(const RenderSettings& settings) {
    return glm::dvec4(settings.background[0], settings.background[1], settings.background[2],
                      settings.background[3]);
  }

  // `hits` in front of depth `limit` blended over `dst`, far to near (sorts `hits`).
  static glm::dvec4 composite(glm::dvec4 dst, std::vector<Hit>& hits, double limit) {
    std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.z > b.z; });
    for (const Hit& h : hits) {
      if (!(h.z < limit)) continue;
      const glm::dvec4& s = h.value;
      glm::dvec3 rgb(dst);
      double alpha = dst.a;
      switch (h.mode) {
        case 1:  // (ONE, ONE_MINUS_SRC_ALPHA), alpha the same
          rgb = glm::dvec3(s) + (1.0 - s.a) * rgb;
          alpha = s.a + (1.0 - s.a) * alpha;
          break;
        case 2:  // (ONE, SRC_ALPHA), alpha kept
          rgb = glm::dvec3(s) + s.a * rgb;
          break;
        case 3:  // (SRC_ALPHA, ONE), alpha kept
          rgb = s.a * glm::dvec3(s) + rgb;
          break;
        default:  // (SRC_ALPHA, ONE_MINUS_SRC_ALPHA), alpha (ONE, ONE_MINUS_SRC_ALPHA)
          rgb = s.a * glm::dvec3(s) + (1.0 - s.a) * rgb;
          alpha = s.a + (1.0 - s.a) * alpha;
          break;
      }
      dst = glm::clamp(glm::dvec4(rgb, alpha), 0.0, 1.0);
    }
    return dst;
  }

 private:
  // Whether the sample lies in the triangle, decided exactly: each edge's side is CGAL's exact
  // orientation predicate, which is antisymmetric (the two triangles of a shared edge see opposite signs,
  // where the rounded edge functions can both be positive or both negative within an ulp of the edge),
  // and a sample exactly on an edge goes to the triangle that owns it. `l` gets the barycentric
  // coordinates in double.
  static bool covers(const ScreenTriangle& s, double sx, double sy, double l[3]) {
    const K::Point_2 p(sx, sy);
    for (int k = 0; k < 3; ++k) {
      const ScreenVertex& a = s.v[(k + 1) % 3];
      const ScreenVertex& b = s.v[(k + 2) % 3];
      const CGAL::Orientation side = CGAL::orientation(K::Point_2(a.x, a.y), K::Point_2(b.x, b.y), p);
      if (side == CGAL::RIGHT_TURN || (side == CGAL::COLLINEAR && !s.own[k])) return false;
    }
    l[0] = std::max(0.0, edge_function(s.v[1], s.v[2], sx, sy)) / s.area;
    l[1] = std::max(0.0, edge_function(s.v[2], s.v[0], sx, sy)) / s.area;
    l[2] = std::max(0.0, edge_function(s.v[0], s.v[1], sx, sy)) / s.area;
    return true;
  }

  void project() {
    const std::size_t triangles = model_.triangle_count();
    std::vector<std::pair<glm::dvec4, glm::dvec3>> poly, scratch;
    const glm::dvec3 corners[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const double width = settings_.width, height = settings_.height;
    for (std::size_t t = 0; t < triangles; ++t) {
      poly.clear();
      for (int k = 0; k < 3; ++k) poly.push_back({glm::dvec4(position(t, k), 1.0), corners[k]});
      clip(poly, clip_plane_, scratch);  // a mirror's plane (gl_ClipDistance[0]), else keeps everything
      for (auto& corner : poly) corner.first = frame_.view_projection * corner.first;
      if (!poly.empty()) clip(poly, glm::dvec4(0, 0, 1, 1), scratch);   // near: z >= -w
      if (!poly.empty()) clip(poly, glm::dvec4(0, 0, -1, 1), scratch);  // far: z <= w
      for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
        ScreenTriangle s;
        s.source = uint32_t(t);
        const std::size_t fan[3] = {0, i, i + 1};
        bool ok = true;
        for (int k = 0; k < 3; ++k) {
          const glm::dvec4& c = poly[fan[k]].first;
          ok = ok && c.w > 0;
          s.v[k] = {(c.x / c.w * 0.5 + 0.5) * width, (c.y / c.w * 0.5 + 0.5) * height, c.z / c.w * 0.5 + 0.5};
          s.w[k] = c.w;
          s.bary[k] = poly[fan[k]].second;
        }
        // The winding is the exact orientation, so that covers() sees a counter-clockwise triangle.
        s.area = edge_function(s.v[0], s.v[1], s.v[2].x, s.v[2].y);
        if (!ok || s.area == 0 || !std::isfinite(s.area)) continue;
        const CGAL::Orientation winding = CGAL::orientation(
            K::Point_2(s.v[0].x, s.v[0].y), K::Point_2(s.v[1].x, s.v[1].y), K::Point_2(s.v[2].x, s.v[2].y));
        if (winding == CGAL::COLLINEAR) continue;
        const bool opaque = t >= model_.translucent_triangles;
        const bool cull =
            settings_.cull_back_faces || (model_.triangle_object[t] < settings_.cull_back_objects.size() &&
                                          settings_.cull_back_objects[model_.triangle_object[t]] != 0);
        if (opaque && cull && (winding == CGAL::LEFT_TURN) == clockwise_front_) continue;  // back face
        if (winding == CGAL::RIGHT_TURN) {  // counter-clockwise, as the top-left rule expects
          std::swap(s.v[1], s.v[2]);
          std::swap(s.w[1], s.w[2]);
          std::swap(s.bary[1], s.bary[2]);
        }
        s.area = std::abs(s.area);
        for (int k = 0; k < 3; ++k) s.own[k] = owns_edge(s.v[(k + 1) % 3], s.v[(k + 2) % 3]);
        screen_.push_back(s);
        triangles_.emplace_back(K::Point_3(s.v[0].x, s.v[0].y, s.v[0].z),
                                K::Point_3(s.v[1].x, s.v[1].y, s.v[1].z),
                                K::Point_3(s.v[2].x, s.v[2].y, s.v[2].z));
      }
    }
    tree_.insert(triangles_.begin(), triangles_.end());
    tree_.build();
  }

  glm::dvec3 position(std::size_t t, int k) const {
    const uint32_t v = model_.indices[3 * t + std::size_t(k)];
    return glm::dvec3(model_.positions[3 * v], model_.positions[3 * v + 1], model_.positions[3 * v + 2]);
  }

  // The alpha test of opaque triangle t's object, as the GL opaque pass applies it (a fragment whose
  // alpha is below a positive cut-off is discarded): RenderSettings::alpha_cutoff, or 0 (none) for a
  // mirror's outline, whose model has objects of its own.
  double alpha_cutoff(uint32_t t) const {
    const uint32_t object = model_.triangle_object[t];
    if (!alpha_test_ || object >= settings_.alpha_cutoff.size()) return 0.0;
    return double(settings_.alpha_cutoff[object]);
  }

  // What the fragment shader of the GL methods computes: the opaque pass's (c, 1), or the mode's value;
  // `alpha` gets the interpolated, textured alpha the alpha test compares.
  glm::dvec4 shade(uint32_t t, const glm::dvec3& bary, bool translucent, int& mode, double& alpha) const {
    const BspObject& o = model_.objects[model_.triangle_object[t]];
    const std::size_t vertices = model_.vertex_count();
    const bool has_normals = model_.normals.size() == vertices * 3;
    const bool has_colors = model_.colors.size() == vertices * 4;
    const bool has_uvs = model_.uvs.size() == vertices * 2;
    const glm::dvec3 p[3] = {position(t, 0), position(t, 1), position(t, 2)};
    glm::dvec3 face = glm::cross(p[1] - p[0], p[2] - p[0]);
    const double fl = glm::length(face);
    face = fl > 0.0 ? face / fl : glm::dvec3(0.0, 0.0, 1.0);
    // The upload stores float attributes; so does this.
    const glm::dvec3 face_f = glm::dvec3(glm::vec3(face));
    glm::dvec4 base(0.0);
    glm::dvec3 normal(0.0), at(0.0);
    glm::dvec2 uv(0.0);
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = model_.indices[3 * t + std::size_t(k)];
      glm::dvec4 color;
      for (int j = 0; j < 4; ++j)
        color[j] =
            double(float(has_colors ? float(model_.colors[4 * v + j]) / 255.0f : 1.0f) * o.base_rgba[j]);
      glm::dvec3 n = face_f;
      if (has_normals) {
        const float* vn = &model_.normals[3 * v];
        if (vn[0] * vn[0] + vn[1] * vn[1] + vn[2] * vn[2] > 1e-12f) n = glm::dvec3(vn[0], vn[1], vn[2]);
      }
      base += bary[k] * color;
      normal += bary[k] * n;
      at += bary[k] * p[k];
      if (has_uvs) uv += bary[k] * glm::dvec2(model_.uvs[2 * v], model_.uvs[2 * v + 1]);
    }
    if (!o.texture.empty()) {
      const uint32_t object = model_.triangle_object[t];
      const std::array<TextureWrap, 2> modes = object < settings_.texture_wrap.size()
                                                   ? settings_.texture_wrap[object]
                                                   : std::array<TextureWrap, 2>{};
      base *= textures_.at(o.texture).sample(uv, modes);
    }
    glm::dvec3 c(base);
    if (settings_.shading == Shading::Lit) {
      const double nl = glm::length(normal) > 0.0 ? std::abs(glm::dot(glm::normalize(normal), light_)) : 0.0;
      c *= settings_.ambient + (1.0 - settings_.ambient) * nl;
    }
    const double a = alpha = base.a;
    if (!translucent) return glm::dvec4(c, 1.0);
    mode = settings_.blend >= 0 ? settings_.blend : o.blend;
    if (mode < 0 || mode > 3) mode = 0;
    if (mode == 1) return glm::dvec4(c * a, a);
    if (mode == 2) {
      const glm::dvec3 to_eye = frame_.orthographic ? -frame_.forward : glm::normalize(frame_.eye - at);
      return glm::dvec4(c, a * std::abs(glm::dot(face_f, to_eye)));
    }
    return glm::dvec4(c, a);
  }

  const BspModel& model_;
  const RenderSettings& settings_;
  detail::FrameTransform frame_;
  glm::dvec4 clip_plane_;
  bool clockwise_front_;
  bool alpha_test_;
  glm::dvec3 light_;
  std::map<std::string, Texture> textures_;
  std::vector<ScreenTriangle> screen_;
  Triangles triangles_;
  Tree tree_;
};

// One sample with mirrors: the nearest mirror outline the sample falls in (if any, and nearer than the
// scene's opaque hit) shows its reflection, with its colour blended "over" it; the scene's translucent
// hits in front of the mirror and of the opaque hit are blended over that.
glm::dvec4 trace_with_mirrors(const RayCaster& scene, const std::vector<const Mirror*>& mirrors,
                              const std::vector<RayCaster>& outlines,
                              const std::vector<RayCaster>& reflections, double sx, double sy,
                              std::vector<Primitive::Id>& ids, std::vector<Hit>& hits) {
  if (mirrors.empty()) return scene.trace(sx, sy, ids, hits);
  double mirror_z = 1.0;
  glm::dvec4 mirror_shade(0.0);
  std::size_t nearest = mirrors.size();
  for (std::size_t i = 0; i < mirrors.size(); ++i) {
    const double before = mirror_z;
    outlines[i].gather(sx, sy, ids, hits, mirror_z, mirror_shade);
    if (mirror_z < before) nearest = i;
  }
  glm::dvec4 dst(0.0);
  if (nearest < mirrors.size()) {
    dst = reflections[nearest].trace(sx, sy, ids, hits);
    const double a = mirrors[nearest]->color.a;
    if (a > 0.0) {
      const glm::dvec3 rgb = a * glm::dvec3(mirror_shade) + (1.0 - a) * glm::dvec3(dst);
      dst = glm::clamp(glm::dvec4(rgb, a + (1.0 - a) * dst.a), 0.0, 1.0);
    }
  }
  double opaque_z = 1.0;
  glm::dvec4 opaque = RayCaster::background(scene.settings());
  scene.gather(sx, sy, ids, hits, opaque_z, opaque);
  double limit = opaque_z;
  if (nearest < mirrors.size() && mirror_z < opaque_z)
    limit = mirror_z;
  else
    dst = opaque;
  return RayCaster::composite(dst, hits, limit);
}

}  // namespace

RenderResult ray_cast(const BspModel& model, const Camera& camera, const RenderSettings& settings,
                      int samples) {
  if (samples < 1 || samples > 16) throw std::invalid_argument("raycast: samples must be 1..16");
  if (settings.blend < -1 || settings.blend > 3) throw std::invalid_argument("render: blend must be -1..3");
  const auto start = Clock::now();
  const detail::FrameTransform frame =
      detail::frame_transform(model, camera, settings.width, settings.height, settings.mirrors);
  const RayCaster caster(model, settings, frame);
  // One bounce: each mirror the eye sees the front of is its outline (an opaque model) and the scene
  // reflected through its plane, clipped to what is in front of it, front faces clockwise.
  const glm::dvec3 origin(model.origin[0], model.origin[1], model.origin[2]);
  std::vector<const Mirror*> mirrors;
  std::vector<BspModel> surfaces;
  for (const Mirror& m : settings.mirrors)
    if (sees_front(camera, m)) {
      mirrors.push_back(&m);
      surfaces.push_back(detail::mirror_model(m, model));
    }
  std::vector<RayCaster> outlines, reflections;
  outlines.reserve(mirrors.size());
  reflections.reserve(mirrors.size());
  for (std::size_t i = 0; i < mirrors.size(); ++i) {
    outlines.emplace_back(surfaces[i], settings, frame, glm::dvec4(0.0, 0.0, 0.0, 1.0), false, false);
    const detail::MirrorFrame mf = detail::mirror_frame(frame, *mirrors[i], origin);
    reflections.emplace_back(model, settings, mf.frame, mf.clip_plane, true);
  }
  const int width = settings.width, height = settings.height;
  RenderResult result;
  result.image = Image(width, height);
  tbb::parallel_for(0, height, [&](int y) {
    std::vector<Primitive::Id> ids;
    std::vector<Hit> hits;
    for (int x = 0; x < width; ++x) {
      glm::dvec4 sum(0.0);
      for (int j = 0; j < samples; ++j)
        for (int i = 0; i < samples; ++i)
          sum += trace_with_mirrors(caster, mirrors, outlines, reflections, x + (i + 0.5) / samples,
                                    y + (j + 0.5) / samples, ids, hits);
      sum /= double(samples * samples);
      uint8_t* out = result.image.pixel(x, height - 1 - y);  // window y is up, image row 0 the top
      for (int k = 0; k < 4; ++k) out[k] = uint8_t(std::lround(std::clamp(sum[k], 0.0, 1.0) * 255.0));
    }
  });
  result.stats.passes = 1;
  result.stats.triangles = model.triangle_count();
  result.stats.draw_ms = ms_since(start);
  return result;
}

}  // namespace lucent
