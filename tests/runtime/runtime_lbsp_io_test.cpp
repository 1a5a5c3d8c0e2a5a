// encode_lbsp / decode_lbsp: round trips, determinism, and rejection of every kind of bad file.
//
// Bad files are made from a good one: either cut or corrupted as bytes (the checksums must catch it),
// or patched at a known field and resealed (new checksums), so that the value checks are reached. The
// patching follows docs/lbsp-format.md, with its own FNV-1a, so these tests also pin the layout.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "lucent/runtime.hpp"
#include "runtime_alloc_counter.hpp"
#include "runtime_test_model.hpp"

namespace lucent::test {
namespace {

using Bytes = std::vector<uint8_t>;

// Header field offsets (docs/lbsp-format.md).
constexpr std::size_t kVersionAt = 4, kHeaderSizeAt = 8, kFlagsAt = 12, kVerticesAt = 16, kTrianglesAt = 24,
                      kTranslucentAt = 32, kNodesAt = 40, kObjectsAt = 48, kRootAt = 56, kPlanePointsAt = 180,
                      kHeaderChecksumAt = 192, kHeaderSize = 200;
constexpr std::size_t kNodeSize = 60, kPlanePointSize = 24;  // a node with plane point indices; one point

uint64_t fnv1a64(const uint8_t* p, std::size_t n) {
  uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

void put(Bytes& b, std::size_t at, uint64_t v, int size) {
  for (int k = 0; k < size; ++k) b[at + k] = static_cast<uint8_t>(v >> (8 * k));
}
uint64_t get(const Bytes& b, std::size_t at, int size) {
  uint64_t v = 0;
  for (int k = 0; k < size; ++k) v |= static_cast<uint64_t>(b[at + k]) << (8 * k);
  return v;
}
void put_f64(Bytes& b, std::size_t at, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  put(b, at, bits, 8);
}
void put_f32(Bytes& b, std::size_t at, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  put(b, at, bits, 4);
}

struct SectionAt {
  std::size_t header;   // offset of the tag
  std::size_t payload;  // offset of the first payload byte
  uint64_t length;
};

SectionAt find_section(const Bytes& b, const char* tag) {
  std::size_t pos = kHeaderSize;
  while (pos + 20 <= b.size()) {
    const uint64_t length = get(b, pos + 4, 8);
    if (std::memcmp(&b[pos], tag, 4) == 0) return {pos, pos + 20, length};
    pos += 20 + length;
  }
  ADD_FAILURE() << "no section " << tag;
  return {0, 0, 0};
}

// Recomputes every checksum, so a patched value reaches the value checks.
void reseal(Bytes& b) {
  put(b, kHeaderChecksumAt, fnv1a64(b.data(), kHeaderChecksumAt), 8);
  std::size_t pos = kHeaderSize;
  while (pos + 20 <= b.size()) {
    const uint64_t length = get(b, pos + 4, 8);
    if (pos + 20 + length > b.size()) break;
    put(b, pos + 12, fnv1a64(&b[pos + 20], length), 8);
    pos += 20 + length;
  }
}

Bytes good_file() {
  return encode_lbsp(three_node_model());
}

BspModel decode(const Bytes& b) {
  return decode_lbsp(b.data(), b.size(), "t.lbsp");
}

// Expects decode to throw an LbspError whose message is "t.lbsp: ..." and contains `problem`.
void expect_rejected(const Bytes& b, const std::string& problem) {
  try {
    decode(b);
    ADD_FAILURE() << "accepted; expected: " << problem;
  } catch (const LbspError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("t.lbsp: ", 0), 0u) << msg;
    EXPECT_NE(msg.find(problem), std::string::npos) << "message: " << msg << "\nexpected: " << problem;
  }
}

TEST(LbspIo, RoundTripKeepsEveryField) {
  const BspModel m = three_node_model();
  const Bytes b = encode_lbsp(m);
  expect_same_model(decode(b), m);
}

TEST(LbspIo, RoundTripOfEmptyAndAttributeFreeModels) {
  const BspModel empty;
  expect_same_model(decode(encode_lbsp(empty)), empty);

  BspModel bare = three_node_model();
  bare.normals.clear();
  bare.colors.clear();
  bare.uvs.clear();
  expect_same_model(decode(encode_lbsp(bare)), bare);
}

TEST(LbspIo, RoundTripKeepsFarOriginAndNegativeZero) {
  BspModel m = three_node_model();
  m.origin[0] = 1e9 + 0.125;
  m.positions[0] = -0.0f;
  m.nodes[1].plane[3] = -1e9 - 1;  // planes are world space: any finite value
  const BspModel back = decode(encode_lbsp(m));
  EXPECT_EQ(back.origin[0], m.origin[0]);
  EXPECT_TRUE(std::signbit(back.positions[0]));
  expect_same_model(back, m);
}

TEST(LbspIo, RoundTripKeepsPlanePoints) {
  ModelBuilder b;
  b.add_object("glass");
  const Point p0 = {1e7 + 0.125, -3.5, 0.0625}, p1 = {1e7 - 2, 4.25, 1}, p2 = {1e7 + 0.5, 0.75, 3};
  const int32_t root = b.add_node(plane_through(p0, p1, p2), {{p0, p1, p2}}, {{{p0, p1, p2}}});
  const int32_t front = b.add_node({0, 0, -1, 7}, {tri_at_z(7)});
  b.link(root, front, kNoChild);
  const BspModel m = b.finish(root);
  const BspModel back = decode(encode_lbsp(m));
  expect_same_model(back, m);
  EXPECT_EQ(back.nodes[0].plane_points[0], 1e7 + 0.125);
  EXPECT_EQ(back.nodes[1].plane_points[2], 7.0);
  EXPECT_EQ(find_section(encode_lbsp(m), "PLPT").length, 6 * kPlanePointSize);

  BspModel legacy = three_node_model();  // no plane points anywhere: still a valid file
  for (BspNode& n : legacy.nodes)
    for (double& p : n.plane_points) p = 0;
  expect_same_model(decode(encode_lbsp(legacy)), legacy);
}

// Nodes share plane points (a mesh vertex is on all its faces' planes): each distinct point is stored
// once, bit for bit (0.0 and -0.0 are two points), and every node gets its own three back.
TEST(LbspIo, SharedPlanePointsAreStoredOnce) {
  ModelBuilder b;
  b.add_object("glass");
  const Point o = {0, 0, 0}, x = {1, 0, 0}, y = {0, 1, 0}, z = {0, 0, 1}, mz = {-0.0, 0, 1};
  const int32_t root = b.add_node({0, 0, 1, 0}, {{o, x, y}}, {{{o, x, y}}});
  const int32_t front = b.add_node({1, 0, 0, 0}, {{o, y, z}}, {{{o, y, z}}});
  const int32_t back = b.add_node({1, 0, 0, 0}, {{o, y, mz}}, {{{o, y, mz}}});
  b.link(root, front, back);
  const BspModel m = b.finish(root);
  const Bytes bytes = encode_lbsp(m);
  EXPECT_EQ(get(bytes, kPlanePointsAt, 4), 5u);  // o, x, y, z, -0.0 z
  EXPECT_EQ(find_section(bytes, "PLPT").length, 5 * kPlanePointSize);
  const BspModel back_model = decode(bytes);
  expect_same_model(back_model, m);
  EXPECT_TRUE(std::signbit(back_model.nodes[2].plane_points[6]));
  EXPECT_FALSE(std::signbit(back_model.nodes[1].plane_points[6]));
}

TEST(LbspIo, EncodingIsDeterministic) {
  const Bytes a = encode_lbsp(three_node_model());
  const Bytes b = encode_lbsp(three_node_model());
  EXPECT_EQ(a, b);
  EXPECT_EQ(encode_lbsp(decode(a)), a);
}

// The encoder reserves the file's size exactly: a buffer that had to grow would double, copying the
// whole file into twice its size at the build's peak of memory. (std::vector::reserve gives exactly the
// capacity asked for in libstdc++, and growth doubles it, so a short reservation shows as capacity.)
TEST(LbspIo, EncodingReservesTheFileSizeExactly) {
  BspModel m = three_node_model();
  ASSERT_FALSE(m.objects.empty());
  m.objects[0].name = "a name of some length";
  m.objects[0].texture = "textures/some_texture.png";
  const Bytes b = encode_lbsp(m);
  EXPECT_EQ(b.capacity(), b.size());
  expect_same_model(decode(b), m);
}

TEST(LbspIo, HeaderStartsWithMagicAndVersion) {
  const Bytes b = good_file();
  ASSERT_GE(b.size(), kHeaderSize);
  EXPECT_EQ(std::string(b.begin(), b.begin() + 4), "LBSP");
  EXPECT_EQ(get(b, kVersionAt, 4), 3u);
  EXPECT_EQ(get(b, kHeaderSizeAt, 4), kHeaderSize);
  EXPECT_EQ(get(b, kFlagsAt, 4), 7u);
  EXPECT_EQ(get(b, kVerticesAt, 8), 15u);
  EXPECT_EQ(get(b, kTrianglesAt, 8), 5u);
  EXPECT_EQ(get(b, kTranslucentAt, 8), 4u);
  EXPECT_EQ(get(b, kNodesAt, 8), 3u);
  EXPECT_EQ(get(b, kObjectsAt, 8), 3u);
  EXPECT_EQ(get(b, kPlanePointsAt, 4), 9u);
  EXPECT_EQ(find_section(b, "PLPT").length, 9 * kPlanePointSize);
  EXPECT_EQ(find_section(b, "NODE").length, 3 * kNodeSize);
}

TEST(LbspIo, EveryTruncationIsRejected) {
  const Bytes b = good_file();
  for (std::size_t n = 0; n < b.size(); ++n) {
    Bytes cut(b.begin(), b.begin() + n);
    EXPECT_THROW(decode_lbsp(cut.data(), cut.size(), "t.lbsp"), LbspError) << "length " << n;
  }
  // nullptr with size 0 is a valid empty buffer
  EXPECT_THROW(decode_lbsp(nullptr, 0, "t.lbsp"), LbspError);
}

TEST(LbspIo, TruncationMessageNamesTheSection) {
  const Bytes b = good_file();
  const SectionAt nodes = find_section(b, "NODE");
  const Bytes cut(b.begin(), b.begin() + nodes.payload + 100);
  expect_rejected(cut, "truncated: section 'nodes' needs 180 bytes, 100 left");
  expect_rejected(Bytes(b.begin(), b.begin() + 57), "truncated: header needs 200 bytes, 57 left");
}

TEST(LbspIo, EverySingleByteCorruptionIsRejected) {
  const Bytes b = good_file();
  for (std::size_t i = 0; i < b.size(); ++i) {
    for (uint8_t flip : {0x01, 0x80, 0xff}) {
      Bytes bad = b;
      bad[i] ^= flip;
      EXPECT_THROW(decode(bad), LbspError) << "byte " << i << " ^ " << int(flip);
    }
  }
}

TEST(LbspIo, ChecksumMismatchesAreNamed) {
  Bytes b = good_file();
  b[find_section(b, "INDX").payload] ^= 1;
  expect_rejected(b, "section 'indices' checksum mismatch");
  b = good_file();
  b[kRootAt] ^= 1;
  expect_rejected(b, "header checksum mismatch");
}

TEST(LbspIo, WrongMagicAndVersion) {
  Bytes b = good_file();
  b[0] = 'X';
  expect_rejected(b, "not an .lbsp file (bad magic)");
  b = good_file();
  put(b, kVersionAt, 1, 4);  // version 1 had 48-byte nodes without plane points
  reseal(b);
  expect_rejected(b, "unsupported format version 1 (this reader knows 3)");
  b = good_file();
  put(b, kVersionAt, 2, 4);  // version 2 had the plane points in each node record
  reseal(b);
  expect_rejected(b, "unsupported format version 2 (this reader knows 3)");
  b = good_file();
  put(b, kHeaderSizeAt, 208, 4);
  reseal(b);
  expect_rejected(b, "header size 208");
}

TEST(LbspIo, TrailingBytesAreRejected) {
  Bytes b = good_file();
  b.push_back(0);
  expect_rejected(b, "1 trailing bytes");
}

// Counts far beyond the file are refused before anything is allocated for them.
TEST(LbspIo, HugeCountsAreRejectedWithoutAllocating) {
  const uint64_t huge = uint64_t{1} << 40;
  struct Case {
    std::size_t at;
    uint64_t value;
    std::string problem;
  };
  const std::vector<Case> cases = {
      {kVerticesAt, huge, "vertex count 1099511627776 exceeds"},
      {kTrianglesAt, huge, "triangle count 1099511627776 exceeds"},
      {kNodesAt, huge, "node count 1099511627776 exceeds"},
      {kObjectsAt, huge, "object count 1099511627776 exceeds"},
      {kNodesAt, uint64_t{1} << 30, "section 'nodes' is 180 bytes, expected 64424509440"},
      {kObjectsAt, uint64_t{1} << 31, "section 'objects' is"},
  };
  for (const Case& c : cases) {
    Bytes b = good_file();
    put(b, c.at, c.value, 8);
    reseal(b);
    CountAllocations allocations;
    expect_rejected(b, c.problem);
    EXPECT_LT(allocations.largest(), 4096u) << c.problem;
  }

  // A count and section length that agree, with the bytes missing: truncated, still no allocation.
  Bytes b = good_file();
  put(b, kNodesAt, uint64_t{1} << 30, 8);
  put(b, find_section(b, "NODE").header + 4, (uint64_t{1} << 30) * kNodeSize, 8);
  reseal(b);
  CountAllocations allocations;
  expect_rejected(b, "truncated: section 'nodes' needs 64424509440 bytes");
  EXPECT_LT(allocations.largest(), 4096u);
}

TEST(LbspIo, HugeStringLengthIsRejectedWithoutAllocating) {
  Bytes b = good_file();
  put(b, find_section(b, "OBJS").payload, 0x7fffffff, 4);
  reseal(b);
  CountAllocations allocations;
  expect_rejected(b, "object 0 name is 2147483647 bytes (limit 4096)");
  EXPECT_LT(allocations.largest(), 4096u);
}

// One field patched and the file resealed: each must be caught by its own check.
struct Patch {
  const char* what;
  std::function<void(Bytes&)> apply;
  std::string problem;
};

// What CTest shows after a test's name: the patch, not the object's bytes.
void PrintTo(const Patch& p, std::ostream* os) {
  *os << p.what;
}

std::size_t node_field(const Bytes& b, int node, std::size_t field_offset) {
  return find_section(b, "NODE").payload + node * kNodeSize + field_offset;
}
constexpr std::size_t kPlane = 0, kFront = 32, kBack = 36, kFirst = 40, kCount = 44, kPointRefs = 48;

// Coordinate k (0..8) of a node's plane points p0, p1, p2 in good_file(), whose nodes share none: node
// i's points are i * 3 .. i * 3 + 2 in the plane point list.
std::size_t plane_point(const Bytes& b, int node, int k) {
  return find_section(b, "PLPT").payload + (3 * node + k / 3) * kPlanePointSize + (k % 3) * 8;
}

class LbspPatched : public ::testing::TestWithParam<Patch> {};

TEST_P(LbspPatched, IsRejected) {
  Bytes b = good_file();
  GetParam().apply(b);
  reseal(b);
  expect_rejected(b, GetParam().problem);
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();

INSTANTIATE_TEST_SUITE_P(
    Values, LbspPatched,
    ::testing::Values(
        Patch{"index", [](Bytes& b) { put(b, find_section(b, "INDX").payload + 4, 999, 4); },
              "triangle 0 has vertex index 999 (vertex count 15)"},
        Patch{"object", [](Bytes& b) { put(b, find_section(b, "TOBJ").payload + 4, 7, 4); },
              "triangle 1 has object 7 (object count 3)"},
        Patch{"front", [](Bytes& b) { put(b, node_field(b, 0, kFront), 3, 4); },
              "node 0 has child 3 (node count 3)"},
        Patch{"back", [](Bytes& b) { put(b, node_field(b, 0, kBack), uint32_t(-7), 4); },
              "node 0 has child -7"},
        Patch{"root", [](Bytes& b) { put(b, kRootAt, 3, 4); }, "root 3 is out of range"},
        Patch{"no root", [](Bytes& b) { put(b, kRootAt, uint32_t(kNoChild), 4); }, "root -1 is out of range"},
        Patch{"nan plane", [](Bytes& b) { put_f64(b, node_field(b, 1, kPlane), kNaN); },
              "node 1 has a non-finite plane"},
        Patch{"inf plane d", [](Bytes& b) { put_f64(b, node_field(b, 2, kPlane + 24), INFINITY); },
              "node 2 has a non-finite plane"},
        Patch{"zero normal", [](Bytes& b) { put_f64(b, node_field(b, 1, kPlane), 0.0); },
              "node 1 has a zero plane normal"},
        Patch{"nan plane point", [](Bytes& b) { put_f64(b, plane_point(b, 1, 4), kNaN); },
              "node 1 has a non-finite plane point"},
        Patch{"inf plane point", [](Bytes& b) { put_f64(b, plane_point(b, 2, 0), -INFINITY); },
              "node 2 has a non-finite plane point"},
        Patch{"subnormal plane point", [](Bytes& b) { put_f64(b, plane_point(b, 0, 1), 1e-310); },
              "node 0 has a plane point coordinate outside 0 or [2^-300, 2^300]"},
        Patch{"huge plane point", [](Bytes& b) { put_f64(b, plane_point(b, 1, 8), 1e100); },
              "node 1 has a plane point coordinate outside"},
        Patch{"tiny normal", [](Bytes& b) { put_f64(b, node_field(b, 2, kPlane + 8), 1e-100); },
              "node 2 has a plane normal component outside"},
        // Node 1 is x = 1 through (1,0,0), (1,1,0), (1,0,1): move p2 onto the line p0 p1.
        Patch{"collinear points",
              [](Bytes& b) {
                put_f64(b, plane_point(b, 1, 7), 2.0);
                put_f64(b, plane_point(b, 1, 8), 0.0);
              },
              "node 1 has collinear plane points"},
        Patch{"points without plane", [](Bytes& b) { put_f64(b, plane_point(b, 1, 0), 1.5); },
              "node 1 plane normal is not the normal of its plane points"},
        Patch{"flipped points",  // p1 and p2 swapped: the normal points the other way
              [](Bytes& b) {
                put_f64(b, plane_point(b, 2, 4), 0.0);
                put_f64(b, plane_point(b, 2, 5), 1.0);
                put_f64(b, plane_point(b, 2, 7), 1.0);
                put_f64(b, plane_point(b, 2, 8), 0.0);
              },
              "node 2 plane normal is not the normal of its plane points"},
        Patch{"tilted normal", [](Bytes& b) { put_f64(b, node_field(b, 0, kPlane + 8), 1e-9); },
              "node 0 plane normal is not the normal of its plane points"},
        Patch{"one node without points",
              [](Bytes& b) {
                for (int k = 0; k < 9; ++k) put_f64(b, plane_point(b, 2, k), 0.0);
              },
              "node 2 has no plane points but node 0 has"},
        Patch{"cycle to root", [](Bytes& b) { put(b, node_field(b, 1, kFront), 0, 4); },
              "node 0 is reached a second time (from node 1)"},
        Patch{"self loop", [](Bytes& b) { put(b, node_field(b, 2, kBack), 2, 4); },
              "node 2 is reached a second time (from node 2)"},
        Patch{"shared subtree", [](Bytes& b) { put(b, node_field(b, 1, kFront), 2, 4); },
              "node 2 is reached a second time"},
        Patch{"same child twice", [](Bytes& b) { put(b, node_field(b, 0, kBack), 1, 4); },
              "node 1 is reached a second time (from node 0)"},
        Patch{"orphan", [](Bytes& b) { put(b, node_field(b, 0, kBack), uint32_t(kNoChild), 4); },
              "node 2 is not reachable from the root"},
        Patch{"overlap", [](Bytes& b) { put(b, node_field(b, 1, kFirst), 1, 4); },
              "node 1 range overlaps another node's at triangle 1"},
        Patch{"missing", [](Bytes& b) { put(b, node_field(b, 2, kCount), 0, 4); },
              "translucent triangle 3 is in no node's range"},
        Patch{"range past translucent", [](Bytes& b) { put(b, node_field(b, 2, kCount), 2, 4); },
              "node 2 range [3, 5) exceeds the translucent triangles (4)"},
        Patch{"range wraps", [](Bytes& b) { put(b, node_field(b, 2, kCount), 0xffffffff, 4); },
              "node 2 range [3, 4294967298) exceeds"},
        Patch{"translucent > triangles", [](Bytes& b) { put(b, kTranslucentAt, 6, 8); },
              "translucent triangle count 6 exceeds triangle count 5"},
        Patch{"unknown flag", [](Bytes& b) { put(b, kFlagsAt, 16 | 7, 4); }, "unknown flag bits 16"},
        Patch{"missing attribute", [](Bytes& b) { put(b, kFlagsAt, 6, 4); },
              "section 'normals' is 180 bytes, expected 0"},
        Patch{"plane point index", [](Bytes& b) { put(b, node_field(b, 1, kPointRefs + 4), 99, 4); },
              "node 1 plane point 1 is 99 (plane point count 9)"},
        Patch{"unused plane point", [](Bytes& b) { put(b, node_field(b, 1, kPointRefs + 4), 3, 4); },
              "plane point 4 is used by no node"},
        Patch{"plane points all zero",
              [](Bytes& b) {
                for (int k = 0; k < 9; ++k) put_f64(b, plane_point(b, 0, k), 0.0);
              },
              "node 0 refers to plane points that are all zero"},
        Patch{"plane point count", [](Bytes& b) { put(b, kPlanePointsAt, 10, 4); },
              "plane point count 10 exceeds 3 per node (3 nodes)"},
        Patch{"plane point length", [](Bytes& b) { put(b, kPlanePointsAt, 8, 4); },
              "section 'plane_points' is 216 bytes, expected 192"},
        Patch{"no plane point count", [](Bytes& b) { put(b, kPlanePointsAt, 0, 4); },
              "section 'plane_points' is 216 bytes, expected 0"},
        Patch{"section count", [](Bytes& b) { put(b, 60, 9, 4); }, "section count 9 is not 10"},
        Patch{"kernel", [](Bytes& b) { put(b, 136, 3, 4); }, "unknown kernel 3"},
        Patch{"nan origin", [](Bytes& b) { put_f64(b, 112, kNaN); }, "origin is not finite"},
        Patch{"bounds order", [](Bytes& b) { put_f64(b, 64, 1e9); },
              "bounds_min exceeds bounds_max on axis 0"},
        Patch{"negative epsilon", [](Bytes& b) { put_f64(b, 152, -1.0); }, "epsilon is not a finite value"},
        Patch{"inf position",
              [](Bytes& b) { put_f32(b, find_section(b, "POSN").payload + 12 * 4, INFINITY); },
              "vertex 4 has a non-finite position"},
        Patch{"nan normal", [](Bytes& b) { put_f32(b, find_section(b, "NORM").payload, NAN); },
              "vertex 0 has a non-finite normal"},
        Patch{"nan uv", [](Bytes& b) { put_f32(b, find_section(b, "TXUV").payload + 8 * 3 + 4, NAN); },
              "vertex 3 has a non-finite uv"},
        Patch{"long name", [](Bytes& b) { put(b, find_section(b, "OBJS").payload, 5000, 4); },
              "object 0 name is 5000 bytes (limit 4096)"},
        Patch{"name past section", [](Bytes& b) { put(b, find_section(b, "OBJS").payload, 4000, 4); },
              "truncated: object 0 name needs 4000 bytes"},
        Patch{"nul in name", [](Bytes& b) { b[find_section(b, "OBJS").payload + 4] = 0; },
              "object 0 has a string with a NUL byte"},
        Patch{"blend", [](Bytes& b) { b[find_section(b, "OBJS").payload + 4 + 5 + 16] = 9; },
              "object 0 has unknown blend mode 9"},
        Patch{"translucent flag", [](Bytes& b) { b[find_section(b, "OBJS").payload + 4 + 5 + 17] = 2; },
              "object 0 has translucent flag 2"},
        Patch{"object reserved", [](Bytes& b) { b[find_section(b, "OBJS").payload + 4 + 5 + 18] = 1; },
              "object 0 reserved field is not zero"},
        Patch{"wrong tag", [](Bytes& b) { b[find_section(b, "NODE").header] = 'X'; },
              "expected section 'nodes' (tag NODE)"}),
    [](const ::testing::TestParamInfo<Patch>& param_info) {
      std::string name;
      for (const char* c = param_info.param.what; *c; ++c) name += std::isalnum(*c) ? *c : '_';
      return name;
    });

TEST(LbspIo, EmptyModelWithNodesOrRootIsRejected) {
  BspModel m;
  m.root = 0;
  EXPECT_THROW(encode_lbsp(m), LbspError);
  BspModel t = three_node_model();
  t.nodes.clear();
  t.root = kNoChild;
  EXPECT_THROW(encode_lbsp(t), LbspError);  // 4 translucent triangles but no nodes
}

TEST(LbspIo, EncodeRefusesInconsistentModels) {
  const std::vector<std::pair<std::function<void(BspModel&)>, std::string>> cases = {
      {[](BspModel& m) { m.positions.pop_back(); }, "positions size 44 is not 3 per vertex"},
      {[](BspModel& m) { m.normals.resize(3); }, "normals size 3 is neither 0 nor 3 per vertex"},
      {[](BspModel& m) { m.colors.resize(4); }, "colours size 4"},
      {[](BspModel& m) { m.uvs.resize(2); }, "uvs size 2"},
      {[](BspModel& m) { m.indices.pop_back(); }, "indices size 14"},
      {[](BspModel& m) { m.triangle_object.pop_back(); }, "triangle_object has 4 entries for 5 triangles"},
      {[](BspModel& m) { m.triangle_source.push_back(0); }, "triangle_source has 6 entries"},
      {[](BspModel& m) { m.objects[1].texture = std::string(5000, 'a'); }, "object 1 has a string of 5000"},
      {[](BspModel& m) { m.objects[2].base_rgba[3] = NAN; }, "object 2 has a non-finite base colour"},
      {[](BspModel& m) { m.info.build_seconds = INFINITY; }, "build_seconds"},
  };
  for (const auto& c : cases) {
    BspModel m = three_node_model();
    c.first(m);
    try {
      encode_lbsp(m);
      ADD_FAILURE() << "accepted; expected " << c.second;
    } catch (const LbspError& e) {
      EXPECT_NE(std::string(e.what()).find("encode_lbsp: " + c.second), std::string::npos) << e.what();
    }
    EXPECT_THROW(validate_lbsp_model(m, "m"), LbspError);
  }
}

}  // namespace
}  // namespace lucent::test
