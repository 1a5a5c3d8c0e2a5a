// lbsp_io.cpp — the .lbsp file: encode, decode with full validation, atomic write (AtomicFile), read.
//
// The layout is specified in docs/lbsp-format.md. Everything is written field by field in little-endian
// order, so the bytes depend only on the model (no struct padding, no host byte order). Checksums are
// FNV-1a 64 (Fowler, Noll, Vo): each step h = (h ^ byte) * prime is a bijection of h, so any single
// changed byte changes the checksum.
//
// Decoding runs in three phases so that nothing is allocated from an unvalidated number:
//   1. header: magic, version, size, checksum, flags, count limits;
//   2. framing: every section header is read and its tag, length (against the counts) and checksum are
//      checked, and each length against the bytes actually present;
//   3. parsing into a BspModel (allocations are now bounded by the file size), then
//      validate_lbsp_model() checks every value, index, range, and proves the nodes form a tree.

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include "huge_pages.hpp"
#include "lucent/atomic_file.hpp"
#include "lucent/runtime.hpp"
#include "platform.hpp"
#include "robust_orient3d.hpp"

namespace lucent {
namespace {

static_assert(std::numeric_limits<float>::is_iec559 && std::numeric_limits<double>::is_iec559,
              ".lbsp stores IEEE-754 binary32 and binary64");

constexpr char kMagic[4] = {'L', 'B', 'S', 'P'};
constexpr uint32_t kVersion = 3;  // 2: nodes carry plane_points; 3: as indices into a shared point list
constexpr std::size_t kHeaderSize = 200;  // including the trailing 8-byte checksum
constexpr std::size_t kHeaderChecked = kHeaderSize - 8;
constexpr std::size_t kSectionHeaderSize = 20;  // tag, u64 length, u64 checksum
constexpr std::size_t kNodeRecordSize = 48;     // without plane points
constexpr std::size_t kNodePointRefsSize = 12;  // three u32 plane point indices, when there are any
constexpr std::size_t kNodeFlagsSize = 4;       // u32 node flags, when the file has unresolved nodes
constexpr std::size_t kPlanePointSize = 24;     // f64 x, y, z
constexpr std::size_t kObjectRecordMin = 28;    // an object with two empty strings

constexpr uint32_t kFlagNormals = 1u << 0;
constexpr uint32_t kFlagColors = 1u << 1;
constexpr uint32_t kFlagUvs = 1u << 2;
// Some node is unresolved (BspNode::unresolved): every node record carries its u32 node flags.
constexpr uint32_t kFlagUnresolved = 1u << 3;
constexpr uint32_t kAttributeFlags = kFlagNormals | kFlagColors | kFlagUvs;
constexpr uint32_t kKnownFlags = kAttributeFlags | kFlagUnresolved;
constexpr uint32_t kNodeUnresolved = 1u << 0;  // the node flags' only bit

constexpr uint64_t kMaxVertices = std::numeric_limits<uint32_t>::max();   // indices are uint32
constexpr uint64_t kMaxTriangles = std::numeric_limits<uint32_t>::max();  // triangle ids are uint32
constexpr uint64_t kMaxNodes = std::numeric_limits<int32_t>::max();       // children are int32
constexpr uint64_t kMaxObjects = std::numeric_limits<uint32_t>::max();
constexpr uint32_t kMaxStringBytes = 4096;
constexpr uint8_t kMaxBlend = 3;    // lucent::BlendMode::Additive (geometry.hpp; not included here)
constexpr uint32_t kMaxKernel = 2;  // BuildInfo::kernel: 0 exact, 1 filtered, 2 double

enum Section {
  kPositions,
  kNormals,
  kColors,
  kUvs,
  kIndices,
  kTriangleObject,
  kTriangleSource,
  kPlanePoints,
  kNodes,
  kObjects,
  kSectionCount
};
constexpr char kSectionTag[kSectionCount][5] = {"POSN", "NORM", "COLR", "TXUV", "INDX",
                                                "TOBJ", "TSRC", "PLPT", "NODE", "OBJS"};
constexpr const char* kSectionName[kSectionCount] = {
    "positions",       "normals",         "colours",      "uvs",   "indices",
    "triangle_object", "triangle_source", "plane_points", "nodes", "objects"};

uint64_t fnv1a64(const uint8_t* data, std::size_t size) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= data[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

[[noreturn]] void fail(const std::string& name, const std::string& problem) {
  throw LbspError(name + ": " + problem);
}

std::string str(uint64_t v) {
  return std::to_string(v);
}

// ---------------------------------------------------------------------------------------------------
// Little-endian byte writer.

class Writer {
 public:
  explicit Writer(std::vector<uint8_t>& out) : out_(out) {}
  std::size_t size() const { return out_.size(); }
  void u8(uint8_t v) { out_.push_back(v); }
  void u16(uint16_t v) { put(v, 2); }
  void u32(uint32_t v) { put(v, 4); }
  void u64(uint64_t v) { put(v, 8); }
  void i32(int32_t v) { u32(static_cast<uint32_t>(v)); }
  void f32(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    u32(bits);
  }
  void f64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    u64(bits);
  }
  void bytes(const void* p, std::size_t n) {
    const uint8_t* b = static_cast<const uint8_t*>(p);
    out_.insert(out_.end(), b, b + n);
  }
  void patch_u64(std::size_t at, uint64_t v) {
    for (int k = 0; k < 8; ++k) out_[at + k] = static_cast<uint8_t>(v >> (8 * k));
  }

 private:
  void put(uint64_t v, int n) {
    for (int k = 0; k < n; ++k) out_.push_back(static_cast<uint8_t>(v >> (8 * k)));
  }
  std::vector<uint8_t>& out_;
};

// Little-endian reader over bytes whose length the caller has already checked.
class Reader {
 public:
  explicit Reader(const uint8_t* p) : p_(p) {}
  const uint8_t* position() const { return p_; }
  uint8_t u8() { return *p_++; }
  uint16_t u16() { return static_cast<uint16_t>(get(2)); }
  uint32_t u32() { return static_cast<uint32_t>(get(4)); }
  uint64_t u64() { return get(8); }
  int32_t i32() { return static_cast<int32_t>(u32()); }
  float f32() {
    const uint32_t bits = u32();
    float v;
    std::memcpy(&v, &bits, 4);
    return v;
  }
  double f64() {
    const uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  void skip(std::size_t n) { p_ += n; }

 private:
  uint64_t get(int n) {
    uint64_t v = 0;
    for (int k = 0; k < n; ++k) v |= static_cast<uint64_t>(p_[k]) << (8 * k);
    p_ += n;
    return v;
  }
  const uint8_t* p_;
};

// ---------------------------------------------------------------------------------------------------
// Encoding.

struct Counts {
  uint64_t vertices = 0, triangles = 0, translucent = 0, nodes = 0, objects = 0;
  uint64_t plane_points = 0;  // distinct plane points; 0: the nodes have none
  uint32_t flags = 0;
};

// The nodes' plane points, each distinct point once (bit for bit), in order of first use, and per node
// the indices of its three. Nodes share most of them: a mesh vertex is on the planes of all its faces.
struct PlanePointList {
  std::vector<double> points;  // x, y, z per point
  std::vector<uint32_t> refs;  // p0, p1, p2 per node
};

bool has_plane_points(const BspNode& n) {
  for (double v : n.plane_points)
    if (v != 0) return true;
  return false;
}

PlanePointList plane_point_list(const BspModel& m) {
  PlanePointList list;
  if (m.nodes.empty() || !has_plane_points(m.nodes[0])) return list;  // all or none (validated)
  using Key = std::array<uint64_t, 3>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      uint64_t h = k[0] * 0x9e3779b97f4a7c15ull;
      h = (h ^ (h >> 29) ^ k[1]) * 0xbf58476d1ce4e5b9ull;
      h = (h ^ (h >> 31) ^ k[2]) * 0x94d049bb133111ebull;
      return static_cast<std::size_t>(h ^ (h >> 32));
    }
  };
  std::unordered_map<Key, uint32_t, KeyHash> index;
  index.reserve(m.nodes.size());
  list.refs.reserve(3 * m.nodes.size());
  for (const BspNode& n : m.nodes)
    for (int i = 0; i < 3; ++i) {
      Key key;
      std::memcpy(key.data(), n.plane_points + 3 * i, sizeof key);  // bits: -0.0 stays -0.0
      const auto [it, added] = index.emplace(key, static_cast<uint32_t>(index.size()));
      if (added) {
        if (index.size() > std::numeric_limits<uint32_t>::max())
          fail("encode_lbsp", "more than 2^32 - 1 distinct plane points");
        list.points.insert(list.points.end(), n.plane_points + 3 * i, n.plane_points + 3 * i + 3);
      }
      list.refs.push_back(it->second);
    }
  return list;
}

// Payload size of each fixed-size section; objects are variable (their minimum is returned).
uint64_t expected_section_bytes(Section s, const Counts& c) {
  switch (s) {
    case kPositions:
      return c.vertices * 12;
    case kNormals:
      return (c.flags & kFlagNormals) ? c.vertices * 12 : 0;
    case kColors:
      return (c.flags & kFlagColors) ? c.vertices * 4 : 0;
    case kUvs:
      return (c.flags & kFlagUvs) ? c.vertices * 8 : 0;
    case kIndices:
      return c.triangles * 12;
    case kTriangleObject:
      return c.triangles * 4;
    case kTriangleSource:
      return c.triangles * 4;
    case kPlanePoints:
      return c.plane_points * kPlanePointSize;
    case kNodes:
      return c.nodes * (kNodeRecordSize + (c.flags & kFlagUnresolved ? kNodeFlagsSize : 0) +
                        (c.plane_points ? kNodePointRefsSize : 0));
    case kObjects:
      return c.objects * kObjectRecordMin;
    default:
      return 0;
  }
}

void write_string(Writer& w, const std::string& s) {
  w.u32(static_cast<uint32_t>(s.size()));
  w.bytes(s.data(), s.size());
}

void write_section_payload(Writer& w, Section s, const BspModel& m, const Counts& counts,
                           const PlanePointList& points) {
  switch (s) {
    case kPositions:
      for (float v : m.positions) w.f32(v);
      break;
    case kNormals:
      for (float v : m.normals) w.f32(v);
      break;
    case kColors:
      w.bytes(m.colors.data(), m.colors.size());
      break;
    case kUvs:
      for (float v : m.uvs) w.f32(v);
      break;
    case kIndices:
      for (uint32_t v : m.indices) w.u32(v);
      break;
    case kTriangleObject:
      for (uint32_t v : m.triangle_object) w.u32(v);
      break;
    case kTriangleSource:
      for (uint32_t v : m.triangle_source) w.u32(v);
      break;
    case kPlanePoints:
      for (double v : points.points) w.f64(v);
      break;
    case kNodes:
      for (std::size_t i = 0; i < m.nodes.size(); ++i) {
        const BspNode& n = m.nodes[i];
        for (double p : n.plane) w.f64(p);
        w.i32(n.front);
        w.i32(n.back);
        w.u32(n.first_triangle);
        w.u32(n.triangle_count);
        if (counts.flags & kFlagUnresolved) w.u32(n.unresolved ? kNodeUnresolved : 0);
        if (!points.refs.empty())
          for (int k = 0; k < 3; ++k) w.u32(points.refs[3 * i + k]);
      }
      break;
    case kObjects:
      for (const BspObject& o : m.objects) {
        write_string(w, o.name);
        for (float c : o.base_rgba) w.f32(c);
        w.u8(o.blend);
        w.u8(o.translucent ? 1 : 0);
        w.u16(0);  // reserved
        write_string(w, o.texture);
      }
      break;
    default:
      break;
  }
}

// ---------------------------------------------------------------------------------------------------
// Decoding.

struct Frame {
  const uint8_t* payload = nullptr;
  uint64_t length = 0;
};

// The four vertex attribute sections left in the file's bytes (MappedLbsp) instead of the model's
// arrays; decode_model checks them there exactly as validate_model checks the arrays.
struct VertexSections {
  uint64_t vertices = 0;
  Frame positions, normals, colors, uvs;
  Frame indices;  // also parsed into the model (the orders read it there); kept for the view
};

// Element i of a little-endian float section, wherever the vertex data lives.
float float_at(const Frame& f, std::size_t i) {
  return Reader(f.payload + 4 * i).f32();
}

void check_finite(const std::string& name, const double* v, int n, const char* what) {
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(v[k])) fail(name, std::string(what) + " is not finite");
}

std::string read_string(Reader& r, const uint8_t* end, const std::string& name, uint64_t object,
                        const char* field) {
  if (end - r.position() < 4) fail(name, "truncated: object " + str(object) + " " + field);
  const uint32_t len = r.u32();
  if (len > kMaxStringBytes)
    fail(name, "object " + str(object) + " " + field + " is " + str(len) + " bytes (limit " +
                   str(kMaxStringBytes) + ")");
  if (static_cast<uint64_t>(end - r.position()) < len)
    fail(name, "truncated: object " + str(object) + " " + field + " needs " + str(len) + " bytes, " +
                   str(static_cast<uint64_t>(end - r.position())) + " left");
  std::string s(reinterpret_cast<const char*>(r.position()), len);
  r.skip(len);
  return s;
}

void parse_floats(const Frame& f, std::vector<float>& out) {
  out.resize(f.length / 4);
  Reader r(f.payload);
  for (float& v : out) v = r.f32();
}

void parse_u32s(const Frame& f, std::vector<uint32_t>& out) {
  out.resize(f.length / 4);
  Reader r(f.payload);
  for (uint32_t& v : out) v = r.u32();
}

// The traversal's exact side test relies on all of this (traversal.cpp, robust_orient3d.hpp): points in
// the predicates' exact range, not collinear, and the rounded normal close to their exact normal.
void check_plane_points(const BspModel& m, std::size_t i, const std::string& name) {
  const BspNode& n = m.nodes[i];
  const bool has = has_plane_points(n);
  if (has != has_plane_points(m.nodes[0]))
    fail(name, "node " + str(i) +
                   (has ? " has plane points but node 0 has none" : " has no plane points but node 0 has"));
  if (!has) return;
  for (double p : n.plane_points)
    if (!std::isfinite(p)) fail(name, "node " + str(i) + " has a non-finite plane point");
  for (double p : n.plane_points)
    if (!detail::in_exact_range(p))
      fail(name, "node " + str(i) + " has a plane point coordinate outside 0 or [2^-300, 2^300]");
  for (int k = 0; k < 3; ++k)
    if (!detail::in_exact_range(n.plane[k]))
      fail(name, "node " + str(i) + " has a plane normal component outside 0 or [2^-300, 2^300]");
  const double* p = n.plane_points;
  int cross[3];
  detail::cross_signs(p, p + 3, p + 6, cross);
  if (cross[0] == 0 && cross[1] == 0 && cross[2] == 0)
    fail(name, "node " + str(i) + " has collinear plane points");
  if (!detail::normal_fits_points(n.plane, p, p + 3, p + 6))
    fail(name, "node " + str(i) + " plane normal is not the normal of its plane points (within 2^-46)");
}

}  // namespace

// ---------------------------------------------------------------------------------------------------

namespace {

// validate_lbsp_model, with the vertex attributes either in the model's arrays (`in_place` null) or
// left in the file's sections (whose lengths decode_lbsp's framing has already matched to the counts).
void validate_model(const BspModel& m, const std::string& name, const VertexSections* in_place) {
  // Array sizes agree with each other and fit the file's integer types.
  uint64_t nv = 0;
  if (in_place) {
    nv = in_place->vertices;
  } else {
    if (m.positions.size() % 3 != 0)
      fail(name, "positions size " + str(m.positions.size()) + " is not 3 per vertex");
    nv = m.positions.size() / 3;
  }
  if (nv > kMaxVertices) fail(name, "vertex count " + str(nv) + " exceeds " + str(kMaxVertices));
  if (!m.normals.empty() && m.normals.size() != 3 * nv)
    fail(name, "normals size " + str(m.normals.size()) + " is neither 0 nor 3 per vertex");
  if (!m.colors.empty() && m.colors.size() != 4 * nv)
    fail(name, "colours size " + str(m.colors.size()) + " is neither 0 nor 4 per vertex");
  if (!m.uvs.empty() && m.uvs.size() != 2 * nv)
    fail(name, "uvs size " + str(m.uvs.size()) + " is neither 0 nor 2 per vertex");
  if (m.indices.size() % 3 != 0)
    fail(name, "indices size " + str(m.indices.size()) + " is not 3 per triangle");
  const uint64_t nt = m.indices.size() / 3;
  if (nt > kMaxTriangles) fail(name, "triangle count " + str(nt) + " exceeds " + str(kMaxTriangles));
  if (m.triangle_object.size() != nt)
    fail(name,
         "triangle_object has " + str(m.triangle_object.size()) + " entries for " + str(nt) + " triangles");
  if (m.triangle_source.size() != nt)
    fail(name,
         "triangle_source has " + str(m.triangle_source.size()) + " entries for " + str(nt) + " triangles");
  if (m.translucent_triangles > nt)
    fail(name,
         "translucent triangle count " + str(m.translucent_triangles) + " exceeds triangle count " + str(nt));
  const uint64_t nn = m.nodes.size();
  if (nn > kMaxNodes) fail(name, "node count " + str(nn) + " exceeds " + str(kMaxNodes));
  if (m.objects.size() > kMaxObjects) fail(name, "object count " + str(m.objects.size()) + " exceeds limit");

  // Header values.
  check_finite(name, m.origin, 3, "origin");
  check_finite(name, m.bounds_min, 3, "bounds_min");
  check_finite(name, m.bounds_max, 3, "bounds_max");
  for (int k = 0; k < 3; ++k)
    if (m.bounds_min[k] > m.bounds_max[k]) fail(name, "bounds_min exceeds bounds_max on axis " + str(k));
  if (m.info.kernel > kMaxKernel) fail(name, "unknown kernel " + str(m.info.kernel));
  if (!std::isfinite(m.info.epsilon) || m.info.epsilon < 0) fail(name, "epsilon is not a finite value >= 0");
  if (!std::isfinite(m.info.build_seconds) || m.info.build_seconds < 0)
    fail(name, "build_seconds is not a finite value >= 0");

  // Vertex attributes.
  if (in_place) {
    for (std::size_t i = 0; i < in_place->positions.length / 4; ++i)
      if (!std::isfinite(float_at(in_place->positions, i)))
        fail(name, "vertex " + str(i / 3) + " has a non-finite position");
    for (std::size_t i = 0; i < in_place->normals.length / 4; ++i)
      if (!std::isfinite(float_at(in_place->normals, i)))
        fail(name, "vertex " + str(i / 3) + " has a non-finite normal");
    for (std::size_t i = 0; i < in_place->uvs.length / 4; ++i)
      if (!std::isfinite(float_at(in_place->uvs, i)))
        fail(name, "vertex " + str(i / 2) + " has a non-finite uv");
  }
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    if (!std::isfinite(m.positions[i])) fail(name, "vertex " + str(i / 3) + " has a non-finite position");
  for (std::size_t i = 0; i < m.normals.size(); ++i)
    if (!std::isfinite(m.normals[i])) fail(name, "vertex " + str(i / 3) + " has a non-finite normal");
  for (std::size_t i = 0; i < m.uvs.size(); ++i)
    if (!std::isfinite(m.uvs[i])) fail(name, "vertex " + str(i / 2) + " has a non-finite uv");

  // Triangles.
  for (std::size_t i = 0; i < m.indices.size(); ++i)
    if (m.indices[i] >= nv)
      fail(name, "triangle " + str(i / 3) + " has vertex index " + str(m.indices[i]) + " (vertex count " +
                     str(nv) + ")");
  for (std::size_t t = 0; t < nt; ++t)
    if (m.triangle_object[t] >= m.objects.size())
      fail(name, "triangle " + str(t) + " has object " + str(m.triangle_object[t]) + " (object count " +
                     str(m.objects.size()) + ")");

  // Objects.
  for (std::size_t o = 0; o < m.objects.size(); ++o) {
    const BspObject& obj = m.objects[o];
    for (const std::string* s : {&obj.name, &obj.texture}) {
      if (s->size() > kMaxStringBytes)
        fail(name, "object " + str(o) + " has a string of " + str(s->size()) + " bytes (limit " +
                       str(kMaxStringBytes) + ")");
      if (s->find('\0') != std::string::npos)
        fail(name, "object " + str(o) + " has a string with a NUL byte");
    }
    for (float c : obj.base_rgba)
      if (!std::isfinite(c)) fail(name, "object " + str(o) + " has a non-finite base colour");
    if (obj.blend > kMaxBlend) fail(name, "object " + str(o) + " has unknown blend mode " + str(obj.blend));
  }

  // Nodes: each one on its own, then the ranges together, then the shape.
  if (nn == 0) {
    if (m.root != kNoChild) fail(name, "root is " + str(m.root) + " but there are no nodes");
    if (m.translucent_triangles != 0)
      fail(name, str(m.translucent_triangles) + " translucent triangles but no nodes");
    return;
  }
  if (m.root < 0 || static_cast<uint64_t>(m.root) >= nn)
    fail(name, "root " + std::to_string(m.root) + " is out of range (node count " + str(nn) + ")");
  for (std::size_t i = 0; i < nn; ++i) {
    const BspNode& n = m.nodes[i];
    for (double p : n.plane)
      if (!std::isfinite(p)) fail(name, "node " + str(i) + " has a non-finite plane");
    if (n.plane[0] == 0 && n.plane[1] == 0 && n.plane[2] == 0)
      fail(name, "node " + str(i) + " has a zero plane normal");
    check_plane_points(m, i, name);
    if (n.unresolved && (n.front != kNoChild || n.back != kNoChild || n.triangle_count == 0))
      fail(name, "node " + str(i) + " is unresolved but not a leaf with triangles");
    for (int32_t child : {n.front, n.back})
      if (child != kNoChild && (child < 0 || static_cast<uint64_t>(child) >= nn))
        fail(name,
             "node " + str(i) + " has child " + std::to_string(child) + " (node count " + str(nn) + ")");
    if (static_cast<uint64_t>(n.first_triangle) + n.triangle_count > m.translucent_triangles)
      fail(name, "node " + str(i) + " range [" + str(n.first_triangle) + ", " +
                     str(static_cast<uint64_t>(n.first_triangle) + n.triangle_count) +
                     ") exceeds the translucent triangles (" + str(m.translucent_triangles) + ")");
  }

  // Ranges disjoint and covering every translucent triangle once.
  std::vector<uint8_t> covered(m.translucent_triangles, 0);
  for (std::size_t i = 0; i < nn; ++i) {
    const BspNode& n = m.nodes[i];
    for (uint32_t k = 0; k < n.triangle_count; ++k) {
      const uint32_t t = n.first_triangle + k;
      if (covered[t]) fail(name, "node " + str(i) + " range overlaps another node's at triangle " + str(t));
      covered[t] = 1;
    }
  }
  for (std::size_t t = 0; t < covered.size(); ++t)
    if (!covered[t]) fail(name, "translucent triangle " + str(t) + " is in no node's range");

  // A tree: walking from the root, every node is discovered exactly once (one parent, so no cycle and no
  // shared subtree), and every node is discovered (no orphans).
  std::vector<uint8_t> visited(nn, 0);
  std::vector<int32_t> stack;
  stack.push_back(m.root);
  visited[m.root] = 1;
  std::size_t reached = 1;
  while (!stack.empty()) {
    const int32_t i = stack.back();
    stack.pop_back();
    for (int32_t child : {m.nodes[i].back, m.nodes[i].front}) {
      if (child == kNoChild) continue;
      if (visited[child])
        fail(name, "node " + std::to_string(child) + " is reached a second time (from node " +
                       std::to_string(i) + "): the nodes are not a tree (cycle or shared subtree)");
      visited[child] = 1;
      ++reached;
      stack.push_back(child);
    }
  }
  if (reached != nn)
    for (std::size_t i = 0; i < nn; ++i)
      if (!visited[i]) fail(name, "node " + str(i) + " is not reachable from the root");
}

}  // namespace

void validate_lbsp_model(const BspModel& m, const std::string& name) {
  validate_model(m, name, nullptr);
}

std::vector<uint8_t> encode_lbsp(const BspModel& m) {
  validate_lbsp_model(m, "encode_lbsp");  // never write a file that would not load

  Counts c;
  c.vertices = m.vertex_count();
  c.triangles = m.triangle_count();
  c.translucent = m.translucent_triangles;
  c.nodes = m.nodes.size();
  c.objects = m.objects.size();
  c.flags = (m.normals.empty() ? 0 : kFlagNormals) | (m.colors.empty() ? 0 : kFlagColors) |
            (m.uvs.empty() ? 0 : kFlagUvs) |
            (std::any_of(m.nodes.begin(), m.nodes.end(), [](const BspNode& n) { return n.unresolved; })
                 ? kFlagUnresolved
                 : 0);
  const PlanePointList points = plane_point_list(m);
  c.plane_points = points.points.size() / 3;

  std::vector<uint8_t> bytes;
  uint64_t total = kHeaderSize;
  for (int s = 0; s < kSectionCount; ++s)
    total += kSectionHeaderSize + expected_section_bytes(static_cast<Section>(s), c);
  // The objects' strings too: the reservation is then the file's size exactly, and the buffer never
  // doubles (a doubling would copy the whole file into twice its size).
  for (const BspObject& o : m.objects) total += o.name.size() + o.texture.size();
  detail::reserve_huge(bytes, total);
  Writer w(bytes);

  w.bytes(kMagic, 4);
  w.u32(kVersion);
  w.u32(static_cast<uint32_t>(kHeaderSize));
  w.u32(c.flags);
  w.u64(c.vertices);
  w.u64(c.triangles);
  w.u64(c.translucent);
  w.u64(c.nodes);
  w.u64(c.objects);
  w.i32(m.root);
  w.u32(kSectionCount);
  for (double v : m.bounds_min) w.f64(v);
  for (double v : m.bounds_max) w.f64(v);
  for (double v : m.origin) w.f64(v);
  w.u32(m.info.kernel);
  w.u32(m.info.candidates);
  w.u64(m.info.seed);
  w.f64(m.info.epsilon);
  w.u64(m.info.input_triangles);
  w.u64(m.info.dropped_degenerate);
  w.u32(m.info.depth);
  w.u32(static_cast<uint32_t>(c.plane_points));
  w.f64(m.info.build_seconds);
  w.u64(fnv1a64(bytes.data(), kHeaderChecked));

  for (int s = 0; s < kSectionCount; ++s) {
    w.bytes(kSectionTag[s], 4);
    const std::size_t length_at = w.size();
    w.u64(0);  // length and checksum, patched once the payload is written
    w.u64(0);
    const std::size_t start = w.size();
    write_section_payload(w, static_cast<Section>(s), m, c, points);
    w.patch_u64(length_at, w.size() - start);
    w.patch_u64(length_at + 8, fnv1a64(bytes.data() + start, w.size() - start));
  }
  return bytes;
}

namespace {

// decode_lbsp; with `in_place`, the vertex attribute sections are left in `data` (described there)
// instead of being copied into the model, and are checked where they are.
BspModel decode_model(const uint8_t* data, std::size_t size, const std::string& name,
                      VertexSections* in_place) {
  // Phase 1: header.
  if (size < 4) fail(name, "truncated: header needs " + str(kHeaderSize) + " bytes, " + str(size) + " left");
  if (std::memcmp(data, kMagic, 4) != 0) fail(name, "not an .lbsp file (bad magic)");
  if (size < 8) fail(name, "truncated: header needs " + str(kHeaderSize) + " bytes, " + str(size) + " left");
  Reader r(data + 4);
  const uint32_t version = r.u32();
  if (version != kVersion)
    fail(name, "unsupported format version " + str(version) + " (this reader knows " + str(kVersion) + ")");
  if (size < kHeaderSize)
    fail(name, "truncated: header needs " + str(kHeaderSize) + " bytes, " + str(size) + " left");
  const uint32_t header_size = r.u32();
  if (header_size != kHeaderSize)
    fail(name, "header size " + str(header_size) + " is not " + str(kHeaderSize) + " (version " +
                   str(kVersion) + ")");
  Reader checksum_reader(data + kHeaderChecked);
  if (checksum_reader.u64() != fnv1a64(data, kHeaderChecked)) fail(name, "header checksum mismatch");

  BspModel m;
  Counts c;
  c.flags = r.u32();
  if (c.flags & ~kKnownFlags) fail(name, "unknown flag bits " + str(c.flags & ~kKnownFlags));
  c.vertices = r.u64();
  c.triangles = r.u64();
  c.translucent = r.u64();
  c.nodes = r.u64();
  c.objects = r.u64();
  m.root = r.i32();
  const uint32_t section_count = r.u32();
  for (double& v : m.bounds_min) v = r.f64();
  for (double& v : m.bounds_max) v = r.f64();
  for (double& v : m.origin) v = r.f64();
  m.info.kernel = r.u32();
  m.info.candidates = r.u32();
  m.info.seed = r.u64();
  m.info.epsilon = r.f64();
  m.info.input_triangles = r.u64();
  m.info.dropped_degenerate = r.u64();
  m.info.depth = r.u32();
  c.plane_points = r.u32();
  m.info.build_seconds = r.f64();

  // Limits first, so that the section sizes computed from the counts cannot overflow.
  if (c.vertices > kMaxVertices)
    fail(name, "vertex count " + str(c.vertices) + " exceeds " + str(kMaxVertices));
  if (c.triangles > kMaxTriangles)
    fail(name, "triangle count " + str(c.triangles) + " exceeds " + str(kMaxTriangles));
  if (c.translucent > c.triangles)
    fail(name,
         "translucent triangle count " + str(c.translucent) + " exceeds triangle count " + str(c.triangles));
  if (c.nodes > kMaxNodes) fail(name, "node count " + str(c.nodes) + " exceeds " + str(kMaxNodes));
  if (c.objects > kMaxObjects) fail(name, "object count " + str(c.objects) + " exceeds " + str(kMaxObjects));
  if (c.vertices == 0 && (c.flags & kAttributeFlags) != 0) fail(name, "attribute flags set without vertices");
  if (c.plane_points > 3 * c.nodes)
    fail(name,
         "plane point count " + str(c.plane_points) + " exceeds 3 per node (" + str(c.nodes) + " nodes)");
  if (section_count != kSectionCount)
    fail(name, "section count " + str(section_count) + " is not " + str(kSectionCount) + " (version " +
                   str(kVersion) + ")");
  m.translucent_triangles = static_cast<uint32_t>(c.translucent);

  // Phase 2: framing. Each length is checked against the counts and the remaining bytes, and each
  // checksum verified, before anything is allocated.
  Frame frames[kSectionCount];
  std::size_t pos = kHeaderSize;
  for (int s = 0; s < kSectionCount; ++s) {
    const std::string section = std::string("section '") + kSectionName[s] + "'";
    if (size - pos < kSectionHeaderSize)
      fail(name, "truncated: " + section + " header needs " + str(kSectionHeaderSize) + " bytes, " +
                     str(size - pos) + " left");
    if (std::memcmp(data + pos, kSectionTag[s], 4) != 0)
      fail(name, "expected " + section + " (tag " + kSectionTag[s] + ") at byte " + str(pos));
    Reader sr(data + pos + 4);
    const uint64_t length = sr.u64();
    const uint64_t checksum = sr.u64();
    pos += kSectionHeaderSize;
    const uint64_t expected = expected_section_bytes(static_cast<Section>(s), c);
    if (s == kObjects ? length < expected : length != expected)
      fail(name, section + " is " + str(length) + " bytes, expected " + (s == kObjects ? "at least " : "") +
                     str(expected));
    if (length > size - pos)
      fail(name, "truncated: " + section + " needs " + str(length) + " bytes, " + str(size - pos) + " left");
    if (fnv1a64(data + pos, length) != checksum) fail(name, section + " checksum mismatch");
    frames[s].payload = data + pos;
    frames[s].length = length;
    pos += length;
  }
  if (pos != size) fail(name, str(size - pos) + " trailing bytes after the last section");

  // Phase 3: parse (sizes are now backed by bytes that are present), then validate the values.
  if (in_place) {
    in_place->vertices = c.vertices;
    in_place->positions = frames[kPositions];
    in_place->normals = frames[kNormals];
    in_place->colors = frames[kColors];
    in_place->uvs = frames[kUvs];
    in_place->indices = frames[kIndices];
  } else {
    parse_floats(frames[kPositions], m.positions);
    parse_floats(frames[kNormals], m.normals);
    m.colors.assign(frames[kColors].payload, frames[kColors].payload + frames[kColors].length);
    parse_floats(frames[kUvs], m.uvs);
  }
  parse_u32s(frames[kIndices], m.indices);
  parse_u32s(frames[kTriangleObject], m.triangle_object);
  parse_u32s(frames[kTriangleSource], m.triangle_source);

  std::vector<double> points(3 * c.plane_points);
  Reader pr(frames[kPlanePoints].payload);
  for (double& v : points) v = pr.f64();
  std::vector<uint8_t> used(c.plane_points, 0);
  m.nodes.resize(c.nodes);
  Reader nr(frames[kNodes].payload);
  bool any_unresolved = false;
  for (uint64_t i = 0; i < c.nodes; ++i) {
    BspNode& n = m.nodes[i];
    for (double& p : n.plane) p = nr.f64();
    n.front = nr.i32();
    n.back = nr.i32();
    n.first_triangle = nr.u32();
    n.triangle_count = nr.u32();
    if (c.flags & kFlagUnresolved) {
      const uint32_t node_flags = nr.u32();
      if (node_flags & ~kNodeUnresolved)
        fail(name, "node " + str(i) + " has unknown flag bits " + str(node_flags));
      n.unresolved = node_flags != 0;
      any_unresolved = any_unresolved || n.unresolved;
    }
    if (c.plane_points == 0) continue;
    for (int k = 0; k < 3; ++k) {
      const uint32_t ref = nr.u32();
      if (ref >= c.plane_points)
        fail(name, "node " + str(i) + " plane point " + str(k) + " is " + str(ref) + " (plane point count " +
                       str(c.plane_points) + ")");
      used[ref] = 1;
      std::memcpy(n.plane_points + 3 * k, &points[3 * static_cast<std::size_t>(ref)], 3 * sizeof(double));
    }
  }
  if ((c.flags & kFlagUnresolved) && !any_unresolved)
    fail(name, "the unresolved-nodes flag is set but no node is unresolved");
  for (uint64_t p = 0; p < c.plane_points; ++p)
    if (!used[p]) fail(name, "plane point " + str(p) + " is used by no node");
  if (c.plane_points > 0 && !has_plane_points(m.nodes[0]))
    fail(name, "node 0 refers to plane points that are all zero (a file without plane points has none)");

  m.objects.resize(c.objects);
  Reader orr(frames[kObjects].payload);
  const uint8_t* objects_end = frames[kObjects].payload + frames[kObjects].length;
  for (uint64_t o = 0; o < c.objects; ++o) {
    BspObject& obj = m.objects[o];
    obj.name = read_string(orr, objects_end, name, o, "name");
    if (objects_end - orr.position() < 20) fail(name, "truncated: object " + str(o) + " fields");
    for (float& v : obj.base_rgba) v = orr.f32();
    obj.blend = orr.u8();
    const uint8_t translucent = orr.u8();
    if (translucent > 1) fail(name, "object " + str(o) + " has translucent flag " + str(translucent));
    obj.translucent = translucent != 0;
    if (orr.u16() != 0) fail(name, "object " + str(o) + " reserved field is not zero");
    obj.texture = read_string(orr, objects_end, name, o, "texture");
  }
  if (orr.position() != objects_end)
    fail(name, "section 'objects' has " + str(static_cast<uint64_t>(objects_end - orr.position())) +
                   " unused bytes");

  validate_model(m, name, in_place);
  return m;
}

}  // namespace

BspModel decode_lbsp(const uint8_t* data, std::size_t size, const std::string& name) {
  return decode_model(data, size, name, nullptr);
}

// ---------------------------------------------------------------------------------------------------
// Files.

void write_lbsp(const BspModel& model, const std::string& path) {
  const std::vector<uint8_t> bytes = encode_lbsp(model);  // may throw; nothing touched yet
  write_file_atomically(path, bytes.data(), bytes.size());
}

namespace {

platform::FileBytes file_bytes(const std::string& path, bool map) {
  platform::FileBytes bytes;
  if (const std::error_code error = platform::map_file(path, map, bytes)) {
    if (error == std::errc::invalid_argument) throw LbspIoError(path + ": not a regular file");
    throw LbspIoError(path + ": cannot open: " + error.message());
  }
  return bytes;
}

bool little_endian_host() {
  const uint32_t one = 1;
  uint8_t first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// A section of 4-byte little-endian values used in place when the host reads them as they are stored
// and the payload is aligned for T; otherwise copied (decoded) into `copy`.
template <typename T>
const T* in_place_or_copy(const Frame& f, std::vector<T>& copy, bool& copied) {
  static_assert(sizeof(T) == 4, "4-byte values");
  if (f.length == 0) return nullptr;
  if (little_endian_host() && reinterpret_cast<std::uintptr_t>(f.payload) % alignof(T) == 0)
    return reinterpret_cast<const T*>(f.payload);
  copy.resize(f.length / 4);
  Reader r(f.payload);
  for (T& v : copy) {
    const uint32_t bits = r.u32();
    std::memcpy(&v, &bits, 4);
  }
  copied = true;
  return copy.data();
}

}  // namespace

BspModel read_lbsp(const std::string& path) {
  // Read, not mapped: a file truncated by another process while it is decoded then reads short and is
  // reported as truncated, where a mapping would fault.
  const platform::FileBytes bytes = file_bytes(path, false);
  return decode_lbsp(bytes.data(), bytes.size(), path);
}

struct MappedLbsp::Data {
  platform::FileBytes file;  // empty when borrowing the caller's bytes
  BspModel model;
  std::size_t vertices = 0;
  const float* positions = nullptr;
  const float* normals = nullptr;
  const uint8_t* colors = nullptr;
  const float* uvs = nullptr;
  const uint32_t* indices = nullptr;
  bool zero_copy = true;
  std::vector<float> positions_copy, normals_copy,
      uvs_copy;  // only where a section could not be used in place
  std::vector<uint32_t> indices_copy;
};

MappedLbsp::MappedLbsp() = default;
MappedLbsp::MappedLbsp(MappedLbsp&&) noexcept = default;
MappedLbsp& MappedLbsp::operator=(MappedLbsp&&) noexcept = default;
MappedLbsp::~MappedLbsp() = default;

MappedLbsp MappedLbsp::open(const std::string& path) {
  platform::FileBytes file = file_bytes(path, true);
  MappedLbsp mapped = borrow(file.data(), file.size(), path);
  mapped.d_->file = std::move(file);  // moving keeps the bytes where they are
  return mapped;
}

MappedLbsp MappedLbsp::borrow(const void* data, std::size_t size, const std::string& name) {
  auto d = std::make_unique<Data>();
  VertexSections v;
  const auto* bytes = static_cast<const uint8_t*>(data);
  d->model = decode_model(bytes, size, name, &v);
  d->vertices = static_cast<std::size_t>(v.vertices);
  bool copied = false;
  d->positions = in_place_or_copy(v.positions, d->positions_copy, copied);
  d->normals = in_place_or_copy(v.normals, d->normals_copy, copied);
  d->uvs = in_place_or_copy(v.uvs, d->uvs_copy, copied);
  d->colors = v.colors.length ? v.colors.payload : nullptr;  // bytes: always in place
  // The index section: the validated copy in model().indices is what the orders read; the view is the
  // stored section itself. (The two hold the same values.)
  d->indices = in_place_or_copy(v.indices, d->indices_copy, copied);
  d->zero_copy = !copied;
  // Unresolved leaves (a split budget) are ordered by centroid depth per view, which reads the model's
  // positions: a budgeted file's model() holds a copy of them (the views still point into the file).
  if (std::any_of(d->model.nodes.begin(), d->model.nodes.end(),
                  [](const BspNode& n) { return n.unresolved; }))
    d->model.positions.assign(d->positions, d->positions + 3 * d->vertices);
  MappedLbsp mapped;
  mapped.d_ = std::move(d);
  return mapped;
}

const BspModel& MappedLbsp::model() const {
  static const BspModel kEmpty;
  return d_ ? d_->model : kEmpty;
}
std::size_t MappedLbsp::vertex_count() const {
  return d_ ? d_->vertices : 0;
}
const float* MappedLbsp::positions() const {
  return d_ ? d_->positions : nullptr;
}
const float* MappedLbsp::normals() const {
  return d_ ? d_->normals : nullptr;
}
const uint8_t* MappedLbsp::colors() const {
  return d_ ? d_->colors : nullptr;
}
const float* MappedLbsp::uvs() const {
  return d_ ? d_->uvs : nullptr;
}
const uint32_t* MappedLbsp::indices() const {
  return d_ ? d_->indices : nullptr;
}
bool MappedLbsp::zero_copy() const {
  return d_ ? d_->zero_copy : true;
}
bool MappedLbsp::mapped() const {
  return d_ && d_->file.mapped();
}

}  // namespace lucent
