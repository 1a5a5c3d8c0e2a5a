// lucent/geometry.hpp — the scene model, loading and validation.
//
// A Scene is a list of Objects (triangle meshes in world space, double precision) plus cameras. Loading
// applies each object's transform, validates every value, and drops zero-area triangles (counted in
// Scene::stats). Everything here is plain C++17 and GLM; CGAL and OpenMesh stay inside the .cpp files
// (OpenMesh: STL reading and mesh_topology's halfedge mesh).
//
// Errors in user input are thrown as InputError whose message names the file, the element and the
// problem, e.g. "bunny.ply: face 1203 has a non-finite vertex".
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace lucent {

/// Bad user input (file, JSON, parameters). The message names the source, the element and the problem.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How a translucent surface combines with what is behind it.
enum class BlendMode : uint8_t {
  Over = 0,           ///< (SRC_ALPHA, ONE_MINUS_SRC_ALPHA): the usual opacity model
  Premultiplied = 1,  ///< (ONE, ONE_MINUS_SRC_ALPHA) with colour premultiplied by alpha
  Transmit = 2,       ///< a + t(b), t(b) = alpha * |n.v| * b: (ONE, SRC_ALPHA)
  Additive = 3,       ///< (SRC_ALPHA, ONE): order independent, the control
};

/// How texture coordinates outside [0, 1] are read (GL's and glTF's sampler wrap modes).
enum class TextureWrap : uint8_t {
  Repeat = 0,          ///< GL_REPEAT (the default of OBJ and glTF)
  ClampToEdge = 1,     ///< GL_CLAMP_TO_EDGE
  MirroredRepeat = 2,  ///< GL_MIRRORED_REPEAT
};

struct Material {
  glm::vec4 base_rgba{1.0f, 1.0f, 1.0f, 0.5f};  ///< multiplied with the vertex colour (when present)
  std::string texture;                          ///< RGBA PNG, path as resolved at load; empty = none
  BlendMode blend = BlendMode::Over;            ///< used by the renderer when no mode is forced
  /// Above 0: alpha-tested (glTF MASK), for opaque objects: fragments whose alpha (vertex colour x
  /// base_rgba x texel) is below it are not drawn. Never affects the BSP.
  float alpha_cutoff = 0.0f;
  bool double_sided = true;  ///< false (glTF doubleSided false): back faces of opaque geometry are culled
  TextureWrap wrap_s = TextureWrap::Repeat;  ///< the texture's sampler along u (glTF wrapS)
  TextureWrap wrap_t = TextureWrap::Repeat;  ///< the texture's sampler along v (glTF wrapT)
};

/// Indexed triangle mesh. Attribute arrays are either empty or exactly positions.size() long.
/// Vertices with equal positions need not be welded: the BSP builder welds positions itself, so
/// attribute seams (UV seams, per-face colours) are kept as separate vertices.
struct Mesh {
  std::vector<glm::dvec3> positions;
  std::vector<glm::vec3> normals;  ///< unit normals, optional
  std::vector<glm::vec4> colors;   ///< RGBA in [0,1], optional
  std::vector<glm::vec2> uvs;      ///< texture coordinates, optional
  std::vector<std::array<uint32_t, 3>> triangles;
  /// Optional: index into group_names per triangle (OBJ `g`/`o` lines); empty or triangles.size() long.
  std::vector<uint32_t> triangle_group;
  std::vector<std::string> group_names;  ///< group names in order of first appearance
};

struct Object {
  std::string name;
  Mesh mesh;  ///< world space (the object's transform is applied at load)
  Material material;
  bool translucent = true;  ///< opaque objects never enter the BSP; they are drawn first with depth writes
};

/// A pinhole (or orthographic) camera, OpenGL conventions: right-handed, looking down -Z in eye space.
struct Camera {
  std::string name;
  glm::dvec3 eye{0.0, 0.0, 5.0};
  glm::dvec3 target{0.0, 0.0, 0.0};
  glm::dvec3 up{0.0, 1.0, 0.0};
  double fov_deg = 45.0;      ///< vertical field of view (perspective)
  bool orthographic = false;  ///< view direction is target - eye; the eye point is then only a hint
};

/// How a triangle mesh is connected (mesh_topology()), after welding vertices at bit-identical positions.
/// An edge is a pair of welded vertices; a face uses an edge in one of its two directions.
struct MeshTopology {
  std::size_t vertices = 0;               ///< distinct positions
  std::size_t components = 0;             ///< parts: faces that share a vertex belong to one part
  std::size_t boundary_edges = 0;         ///< edges of exactly one face
  std::size_t boundary_loops = 0;         ///< holes: closed chains of boundary edges (OpenMesh)
  std::size_t non_manifold_edges = 0;     ///< edges of more than two faces
  std::size_t misoriented_edges = 0;      ///< edges of two faces that run along it in the same direction
  std::size_t non_manifold_vertices = 0;  ///< vertices whose (accepted) faces form more than one fan
  /// Faces OpenMesh's halfedge mesh refused (add_face): each would have made an edge or a vertex
  /// non-manifold or contradicted a neighbour's orientation. Every non-manifold edge costs at least one.
  std::size_t rejected_faces = 0;
  std::size_t collapsed_faces = 0;  ///< faces with two corners at one position (skipped)
  /// Every edge has exactly two faces running along it in opposite directions, no face was refused or
  /// collapsed, and every vertex has one fan: the mesh bounds a volume (possibly several).
  bool closed = false;
};

/// A planar mirror (scene file key `mirrors`): a convex polygon, one-sided. Its front is the side its
/// counter-clockwise normal points to; only an eye on that side sees a reflection. Not part of the BSP.
struct Mirror {
  std::string name;
  std::vector<glm::dvec3> polygon;  ///< 3 or more corners, counter-clockwise seen from the front
  glm::vec4 color{0.0f};  ///< alpha 0: a perfect mirror; alpha > 0: blended ("over") on the reflection
  glm::dvec3 normal{0.0, 0.0, 1.0};  ///< unit, towards the front
  double offset = 0.0;               ///< plane: dot(normal, p) + offset = 0

  /// dot(normal, p) + offset: positive in front of the mirror.
  double side(const glm::dvec3& p) const { return glm::dot(normal, p) + offset; }
};

/// A mirror from its corners: computes the plane (Newell's normal) and checks that there are at least 3
/// finite corners, that they lie in one plane (within 1e-9 of the polygon's size) and that the polygon is
/// convex (every turn the same way, once around). Throws InputError "mirror '<name>': <problem>".
Mirror make_mirror(const std::string& name, const std::vector<glm::dvec3>& polygon, const glm::vec4& color);

struct LoadStats {
  std::size_t input_triangles = 0;     ///< triangles read, before dropping degenerate ones
  std::size_t dropped_degenerate = 0;  ///< zero-area triangles removed (exact collinearity test)
  /// Per object (as Scene::objects), of its mesh after dropping zero-area triangles (validate_scene).
  std::vector<MeshTopology> topology;
  std::size_t closed_objects() const;  ///< objects whose mesh is closed
};

struct Bounds {
  glm::dvec3 min{0.0};
  glm::dvec3 max{0.0};
  bool empty() const { return !(min.x <= max.x && min.y <= max.y && min.z <= max.z); }
  glm::dvec3 center() const { return 0.5 * (min + max); }
  double diagonal() const { return glm::length(max - min); }
};

struct Scene {
  std::string source;  ///< file name or generator name, for messages
  std::vector<Object> objects;
  std::vector<Camera> cameras;
  std::vector<Mirror> mirrors;  ///< drawn by the renderer, never part of the BSP
  LoadStats stats;
  /// Problems that did not stop loading, each naming the file and the element (a glTF image that is
  /// missing or not PNG: its material falls back to its factors). LoadOptions::strict makes them errors.
  std::vector<std::string> warnings;

  std::size_t triangle_count() const;
  std::size_t translucent_triangle_count() const;
  Bounds bounds() const;  ///< of all objects; empty() when there are no vertices
};

/// Colours given to a bare mesh that carries none of its own.
enum class ColorBy : uint8_t {
  Part = 0,  ///< one translucent colour per connected part (default)
  Face = 1,  ///< one translucent colour per input face
  None = 2,  ///< one colour for everything (then "over" is order independent)
};

struct LoadOptions {
  ColorBy color_by = ColorBy::Part;  ///< only for bare meshes without colours
  float default_alpha = 0.5f;        ///< alpha of generated colours
  bool strict = false;               ///< what would be a warning (Scene::warnings) is an InputError
  bool mirrors = true;               ///< false: a scene file's `mirrors` are checked but not kept
};

/// Reads OBJ, PLY, OFF or STL through OpenMesh, with per-vertex or per-face RGBA where the format
/// carries it (per-face colours become per-vertex by unwelding). Throws InputError.
/// Coordinates are kept exactly as the file's doubles: OBJ, ASCII OFF and PLY (ASCII and binary) are
/// read by lucent's own parsers, because OpenMesh rounds them to float; STL goes through OpenMesh. Binary
/// OFF is read as plain "OFF BINARY" (Geomview layout, little-endian); other binary variants throw.
/// Polygons are fan-triangulated; OBJ `g`/`o` names fill triangle_group and group_names.
Mesh load_mesh(const std::string& path);

/// Reads a scene: a .json scene file (see data/scenes/README.md), a glTF 2.0 file (.gltf with its
/// buffers and images beside it, or .glb: one object per node, mesh and material, named
/// `node/mesh/material`, materials mapped as docs/architecture.md says, its cameras), or a bare mesh
/// file, which becomes one translucent object. Validates and drops zero-area triangles. Throws InputError.
Scene load_scene(const std::string& path, const LoadOptions& options = {});

/// True for a glTF path: .gltf or .glb (any case).
bool is_gltf_path(const std::string& path);

/// Builds a procedural scene by name ("pinwheel", "crossing", "nested-shells", "soup", "stack", "knot") with
/// parameters given as a JSON object text (e.g. R"({"n": 1000, "seed": 7})"). Throws InputError.
Scene generate_scene(const std::string& generator, const std::string& params_json = "{}");

/// Checks every value (finite coordinates, indices in range, attribute sizes) and drops zero-area
/// triangles, counting them in scene.stats, where it also records each mesh's topology (closed objects,
/// boundary and non-manifold edges). Throws InputError naming scene.source and the element.
void validate_scene(Scene& scene);

/// The scene with every position and camera point p replaced by p * scale + offset (rounded as doubles;
/// not validated again). For tests and benchmarks of scale and distance from the origin.
Scene scaled_and_moved(Scene scene, double scale, const glm::dvec3& offset);

/// Three cameras on the bounding sphere of `bounds`, looking at its centre, for scenes without cameras.
std::vector<Camera> default_cameras(const Bounds& bounds);

/// Connectivity of `mesh` (see MeshTopology), through OpenMesh's halfedge structure.
MeshTopology mesh_topology(const Mesh& mesh);

/// Exact test (CGAL predicates on the double input): true when a, b, c are collinear.
bool is_degenerate_triangle(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c);

}  // namespace lucent
