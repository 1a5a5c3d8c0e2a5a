// lucent/runtime.hpp — the sorted-draw runtime: .lbsp files and back-to-front orders.
//
// This is the part a game or viewer embeds. It is plain C++17: no CGAL, OpenMesh, GMP or GL (a test
// fails if lucent_runtime ever links one of them).
//
// A BspModel holds the split translucent fragments as triangles, grouped so that each BSP node owns one
// contiguous range, plus the opaque triangles after them. For an eye point, back_to_front() walks the
// tree iteratively and writes the fragments far to near: at a node with plane value s = n.e + d, an eye
// in front (s > 0) emits back subtree, node triangles, front subtree; behind, the reverse; on the plane
// either is correct (no ray from a point on the plane crosses it). The sign of s is decided exactly for
// the plane through the node's plane_points (a filtered double test, exact arithmetic when it is
// close). The output is a uint32_t index buffer (three vertex indices per triangle) ready for
// GL_ELEMENT_ARRAY_BUFFER; callers own it.
//
// Using it (examples/embed_order is a whole program; lucent/runtime.h is the same for C):
//   once:        read_lbsp(path) (or MappedLbsp::open, which leaves the vertex data in a mapping of the
//                file for upload, or decode_lbsp on bytes in memory), then BackToFrontOrder order(model);
//                upload the vertex data and the opaque triangles' indices.
//   every frame: order.indices(view, buffer) into a caller-owned buffer of 3 * order.triangle_count();
//                draw the opaque triangles, then the buffer with blending on and depth writes off.
//   threading:   a model and a BackToFrontOrder are read-only after construction: any number of threads
//                may order the same model at once (each has its own scratch, thread_local).
//   memory:      the model owns its arrays; BackToFrontOrder and MappedLbsp's model() keep pointers into
//                the model or the mapping, so they must outlive the orders made from them. Per-frame
//                calls allocate nothing once a thread's scratch has grown to the tree.
//   errors:      a bad file throws LbspError (LbspIoError when it cannot be opened or read), with a
//                message naming the file and the problem; misuse throws std::invalid_argument or
//                std::logic_error. Nothing is half-loaded: a throw leaves no model behind.
//
// File format (.lbsp, little-endian; specified in docs/lbsp-format.md): header (magic "LBSP", version,
// counts, bounds, origin (double), build options, header checksum), then sections, each with its own
// checksum: vertex positions (float, relative to the origin), normals, colours (RGBA8), UVs, triangles (three
// uint32 vertex indices each), per-triangle object and source ids, the nodes' exact plane points (each
// distinct point once), nodes (referring to them), objects. read_lbsp validates every count, index,
// range and checksum before use, proves the nodes form a tree, and throws LbspError.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace lucent {

/// A malformed, truncated or corrupted .lbsp. The message names the file and the problem.
class LbspError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The file itself could not be opened or read, or is not a regular file (an LbspError too).
class LbspIoError : public LbspError {
 public:
  using LbspError::LbspError;
};

constexpr int32_t kNoChild = -1;

/// One BSP node. The plane is in world coordinates: a point p is in front when it is on the side that
/// (p1 - p0) x (p2 - p0) points to, for the three plane_points p0, p1, p2 (exactly; the traversal's
/// side test is exact for double eyes). The rounded unit plane n.p + d > 0 says the same up to rounding.
struct BspNode {
  double plane[4] = {0, 0, 0, 0};  ///< n.x, n.y, n.z, d (n unit length)
  int32_t front = kNoChild;        ///< child node index, or kNoChild
  int32_t back = kNoChild;         ///< child node index, or kNoChild
  uint32_t first_triangle = 0;     ///< this node's coplanar fragments: [first, first + count)
  uint32_t triangle_count = 0;
  /// p0, p1, p2 (x, y, z each): three points that define the plane exactly, not collinear, with n
  /// within 2^-46 relative per component of a positive multiple of (p1 - p0) x (p2 - p0) (the exact
  /// normal rounded and normalised qualifies). Coordinates 0 or of magnitude in [2^-300, 2^300].
  /// All nine zero: no exact plane (hand-made models); the side is taken from `plane` alone. A model
  /// has them on every node or on none.
  double plane_points[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  /// A leaf that a split budget (`lucent build --max-growth`) left unresolved: its triangles are not
  /// coplanar and are not ordered by the tree. The orders sort them far to near by centroid depth for
  /// each view (as OrderMethod::Triangle does), which needs the model's positions; the plane is that of
  /// its first triangle's input triangle and decides nothing. False on every node of an exact build.
  bool unresolved = false;
};

/// Per-object data the renderer needs (materials are per object).
struct BspObject {
  std::string name;
  float base_rgba[4] = {1, 1, 1, 0.5f};
  uint8_t blend = 0;  ///< lucent::BlendMode value
  bool translucent = true;
  std::string texture;  ///< texture path as given at build time (may be empty)
};

/// What produced the file: recorded in the header, shown by `lucent info`.
struct BuildInfo {
  uint32_t kernel = 0;              ///< 0 exact, 1 filtered, 2 double
  uint32_t candidates = 0;          ///< splitter candidates sampled per node
  uint64_t seed = 0;                ///< sampling seed
  double epsilon = 0.0;             ///< tolerance of the double kernel (0 for exact kernels)
  uint64_t input_triangles = 0;     ///< translucent input triangles (after dropping degenerate ones)
  uint64_t dropped_degenerate = 0;  ///< zero-area input triangles removed at load
  uint32_t depth = 0;               ///< tree depth (levels)
  double build_seconds = 0.0;
};

struct BspModel {
  double origin[3] = {0, 0, 0};      ///< positions are stored relative to this (far-from-origin scenes)
  double bounds_min[3] = {0, 0, 0};  ///< world-space bounds of all vertices
  double bounds_max[3] = {0, 0, 0};

  std::vector<float> positions;  ///< 3 per vertex, relative to origin
  std::vector<float> normals;    ///< 3 per vertex
  std::vector<uint8_t> colors;   ///< 4 per vertex, RGBA8
  std::vector<float> uvs;        ///< 2 per vertex

  /// 3 vertex indices per triangle. Triangles [0, translucent_triangles) are the BSP fragments, each
  /// node's range contiguous; triangles after that are opaque (never in the tree).
  std::vector<uint32_t> indices;
  std::vector<uint32_t> triangle_object;  ///< per triangle: index into objects
  std::vector<uint32_t> triangle_source;  ///< per triangle: input triangle it came from (submission order)
  uint32_t translucent_triangles = 0;

  std::vector<BspNode> nodes;
  int32_t root = kNoChild;  ///< kNoChild when there are no translucent triangles

  std::vector<BspObject> objects;
  BuildInfo info;

  std::size_t vertex_count() const { return positions.size() / 3; }
  std::size_t triangle_count() const { return indices.size() / 3; }
  std::size_t opaque_triangles() const { return triangle_count() - translucent_triangles; }
};

/// Serialises to bytes (deterministic: equal models give equal bytes).
std::vector<uint8_t> encode_lbsp(const BspModel& model);
/// Parses and validates a whole .lbsp held in memory (`size` bytes at `data`, any alignment; nothing is
/// kept pointing into it); `name` is used in error messages. Throws LbspError.
BspModel decode_lbsp(const uint8_t* data, std::size_t size, const std::string& name);
/// Writes atomically: a temporary in the same folder, renamed when complete. Throws std::runtime_error.
void write_lbsp(const BspModel& model, const std::string& path);
/// Reads and validates a file (read into a buffer, then decode_lbsp). Throws LbspError naming the file.
BspModel read_lbsp(const std::string& path);

/// A validated .lbsp whose vertex sections stay where the file's bytes are: a read-only memory mapping
/// of the file (open), or the caller's memory (borrow). For an engine that uploads the vertex data once
/// and keeps only the tree: nothing of the positions, normals, colours and UVs is copied into the heap
/// (but the positions of a budgeted file, see below).
///
/// Validation is exactly read_lbsp's (every count, checksum, index, range, finite value, the tree), with
/// the vertex sections checked in place. model() holds every other section decoded (the nodes, the
/// objects, the per-triangle ids and a copy of the index buffer, which the orders read), and its
/// normals, colors and uvs are EMPTY: use the views below. Its positions are empty too, except in a file
/// built with a split budget (`lucent build --max-growth`, unresolved nodes): the BSP order sorts those
/// leaves by centroid depth for each view, so model() then holds a copy of the positions (12 bytes per
/// vertex of heap). Give model() to BackToFrontOrder, OrderUpdate or back_to_front_indices/_triangles
/// with OrderMethod::Bsp: the same orders as on read_lbsp's model of the file. The engine-style orders
/// need positions and throw std::invalid_argument on a model() without them.
///
/// Zero-copy: a view points into the file's bytes when the host is little-endian and the section is
/// aligned for its type. Every vertex and index section starts at a multiple of 4 bytes from the start of
/// the file (docs/lbsp-format.md), so a mapping (page-aligned) and any 4-byte-aligned buffer qualify; a
/// view that does not qualify points at a decoded copy instead (zero_copy() false). Views are valid until
/// the object is destroyed or moved from (moving keeps them valid in the destination).
///
/// A mapped file must not be truncated while it is open (the system signals SIGBUS on access to pages
/// past the new end); replacing it by rename (write_lbsp does) is safe. Where the system has no mmap, or
/// the file cannot be mapped, open() reads it into an owned, aligned buffer (mapped() false).
class MappedLbsp {
 public:
  MappedLbsp();  ///< holds nothing: an empty model, null views
  /// Maps and validates the file. Throws LbspError naming it.
  static MappedLbsp open(const std::string& path);
  /// Validates `size` bytes at `data`, which the caller keeps alive and unchanged for the object's
  /// lifetime. Throws LbspError naming `name`.
  static MappedLbsp borrow(const void* data, std::size_t size, const std::string& name);
  MappedLbsp(MappedLbsp&&) noexcept;
  MappedLbsp& operator=(MappedLbsp&&) noexcept;
  ~MappedLbsp();

  const BspModel& model() const;     ///< everything but the vertex attributes (see above)
  std::size_t vertex_count() const;  ///< vertices of the file
  const float* positions() const;    ///< 3 per vertex, relative to model().origin
  const float* normals() const;      ///< 3 per vertex; nullptr when the file has none
  const uint8_t* colors() const;     ///< 4 per vertex (RGBA8); nullptr when the file has none
  const float* uvs() const;          ///< 2 per vertex; nullptr when the file has none
  const uint32_t* indices() const;   ///< 3 per triangle: the stored index section (= model().indices)
  bool zero_copy() const;            ///< every view points into the file's bytes
  bool mapped() const;               ///< the bytes are a memory mapping of the file

 private:
  struct Data;
  std::unique_ptr<Data> d_;
};
/// Checks everything decode_lbsp checks on a model in memory (array sizes, finite values, indices,
/// object ids, node children and ranges, and that the nodes form one tree from root); encode_lbsp calls
/// it first, so no invalid file is ever written. Throws LbspError "<name>: <problem>". Attribute arrays
/// (normals, colors, uvs) may each be empty; otherwise they hold exactly one entry per vertex.
void validate_lbsp_model(const BspModel& model, const std::string& name);

/// The orders the project compares. Only Bsp is correct; the others are what engines do.
enum class OrderMethod : uint8_t {
  Bsp = 0,       ///< BSP traversal: exact, up to rasterisation
  Unsorted = 1,  ///< submission order (input triangle order)
  Object = 2,    ///< objects by centroid depth, far to near; each object's triangles in submission order
  Triangle = 3,  ///< triangles by centroid depth, far to near, sorted every frame
};
const char* order_method_name(OrderMethod method);
/// Parses "bsp", "unsorted", "object", "triangle". Throws std::invalid_argument.
OrderMethod parse_order_method(const std::string& name);

/// Where the viewer is: a perspective eye point, or an orthographic view direction. The BSP side tests
/// are exact when the coordinates are 0 or of magnitude in [2^-300, 2^300] (nodes with plane_points).
struct View {
  double eye[3] = {0, 0, 0};         ///< world space
  double direction[3] = {0, 0, -1};  ///< world space, only used when orthographic
  bool orthographic = false;
};

/// Translucent triangles (ids in [0, translucent_triangles)) far to near for `view`, written into
/// `out` (resized to translucent_triangles). Within an unresolved node, by centroid depth (positions
/// needed, else std::invalid_argument). No allocation when out already has the capacity. For an
/// order every frame, prepare a BackToFrontOrder once instead: the same order, several times faster on
/// large trees.
void back_to_front_triangles(const BspModel& model, const View& view, OrderMethod method,
                             std::vector<uint32_t>& out);

/// The same order as a GL index buffer: 3 vertex indices per triangle, written into `out`.
void back_to_front_indices(const BspModel& model, const View& view, OrderMethod method,
                           std::vector<uint32_t>& out);

/// The BSP order prepared once for per-frame use: the fast form of back_to_front_triangles and
/// back_to_front_indices with OrderMethod::Bsp, giving exactly the same orders.
///
/// The constructor lays the tree out flat in preorder (each node's front child right after it), 32 bytes
/// per node in blocks of eight: the plane scaled and rounded to float, the triangle counts of the node
/// and of its two subtrees, and whether it pushes or pops the walk's stack. A call reads the blocks once
/// from start to end, without recursion: in chunks of 256 nodes, first every side test of the chunk
/// (AVX2 where the processor has it), then each node's triangles (from the model's index buffer) are
/// written straight to their place in the caller's buffer. It allocates nothing once this thread's
/// scratch (thread_local, only grows: 3 KB, and a few bytes per level of a balanced tree) has the size
/// the tree needs, so concurrent calls from several threads are fine. Each side test is decided by the
/// float plane when a proven error bound allows it, and otherwise by the model's own node exactly as
/// back_to_front_triangles decides it: the same sign decisions, so the same order, for every view.
///
/// Unresolved nodes (BspNode::unresolved) have their triangles sorted by centroid depth after the walk,
/// from the model's positions: such a model needs them (MappedLbsp::model() of a budgeted file has a
/// copy; a model without positions makes the constructor throw std::invalid_argument).
///
/// The model must be valid (decode_lbsp or validate_lbsp_model) and must outlive the order, unchanged:
/// the order keeps a pointer to it (index buffer, exact plane points). A call throws std::logic_error
/// if the model's triangle or node counts changed since.
class BackToFrontOrder {
 public:
  BackToFrontOrder();  ///< no triangles
  /// O(nodes) time, 32.25 bytes per node (plus a copy of the translucent triangles' indices when the
  /// model's node ranges are not in preorder, which the builder's are). Throws std::invalid_argument if
  /// the nodes are not a tree from root, their ranges do not tile the translucent triangles, or there
  /// are 2^31 nodes or 2^30 translucent triangles or more.
  explicit BackToFrontOrder(const BspModel& model);
  BackToFrontOrder(const BspModel&&) = delete;  // would keep a pointer to a temporary
  BackToFrontOrder(BackToFrontOrder&&) noexcept;
  BackToFrontOrder& operator=(BackToFrontOrder&&) noexcept;
  ~BackToFrontOrder();

  /// Translucent triangles: triangles() writes this many ids, indices() three times as many values.
  std::size_t triangle_count() const { return triangles_; }
  /// Translucent triangle ids far to near, into out[0, triangle_count()).
  void triangles(const View& view, uint32_t* out) const;
  /// The same order as a GL index buffer, 3 vertex indices per triangle, into out[0, 3 * triangle_count()).
  void indices(const View& view, uint32_t* out) const;
  /// Bytes of the flat node blocks (and their two one-byte block flags), which a call reads once
  /// (besides the index buffer): for benchmarks.
  std::size_t node_bytes() const;

 private:
  friend class OrderUpdate;  // keeps an order from frame to frame on the same prepared tables
  struct Tables;
  const BspModel* model_ = nullptr;
  std::unique_ptr<const Tables> tables_;
  std::size_t triangles_ = 0;
};

/// The engine-style orders only (Unsorted, Object, Triangle; Bsp throws std::invalid_argument), as
/// triangle ids like back_to_front_triangles, which calls it for those methods. Deterministic: ties are
/// broken by triangle or object id. Object depth is taken at the area-weighted centroid of the object's
/// translucent triangles (splitting leaves it unchanged); perspective depth is the distance from the eye,
/// orthographic depth is dot(point, direction).
void baseline_back_to_front(const BspModel& model, const View& view, OrderMethod method,
                            std::vector<uint32_t>& out);

/// World-space position of vertex v in double: origin + stored float offset (exact).
inline void world_position(const BspModel& model, std::size_t v, double out[3]) {
  for (int k = 0; k < 3; ++k) out[k] = model.origin[k] + static_cast<double>(model.positions[3 * v + k]);
}

}  // namespace lucent

#include "lucent/scene_order.hpp"  // moving objects and frame-to-frame updates
