// MappedLbsp (vertex sections in place) and the C API (lucent/runtime.h) against the C++ runtime:
// the same values and orders, zero-copy exactly where alignment allows, and hostile files refused.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "lucent/runtime.h"
#include "lucent/runtime.hpp"
#include "runtime_temp_folder.hpp"
#include "runtime_test_model.hpp"

namespace lucent::test {
namespace {

template <typename T>
std::vector<T> view(const T* p, std::size_t n) {
  return p ? std::vector<T>(p, p + n) : std::vector<T>();
}

void expect_same_vertices(const MappedLbsp& mapped, const BspModel& m) {
  const std::size_t nv = m.vertex_count();
  EXPECT_EQ(mapped.vertex_count(), nv);
  EXPECT_EQ(view(mapped.positions(), 3 * nv), m.positions);
  EXPECT_EQ(view(mapped.normals(), m.normals.empty() ? 0 : 3 * nv), m.normals);
  EXPECT_EQ(view(mapped.colors(), m.colors.empty() ? 0 : 4 * nv), m.colors);
  EXPECT_EQ(view(mapped.uvs(), m.uvs.empty() ? 0 : 2 * nv), m.uvs);
  EXPECT_EQ(view(mapped.indices(), m.indices.size()), m.indices);
  // Everything else is decoded as decode_lbsp decodes it; the vertex arrays are left empty.
  EXPECT_TRUE(mapped.model().positions.empty());
  EXPECT_EQ(mapped.model().indices, m.indices);
  EXPECT_EQ(mapped.model().triangle_object, m.triangle_object);
  EXPECT_EQ(mapped.model().nodes.size(), m.nodes.size());
  EXPECT_EQ(mapped.model().objects.size(), m.objects.size());
}

class MappedLbspTest : public TempFolderTest {};

TEST_F(MappedLbspTest, OpenMapsAndMatchesReadLbsp) {
  const BspModel m = three_node_model();
  const std::string path = (dir_ / "m.lbsp").string();
  write_lbsp(m, path);
  const MappedLbsp mapped = MappedLbsp::open(path);
  EXPECT_TRUE(mapped.mapped());
  EXPECT_TRUE(mapped.zero_copy());
  expect_same_vertices(mapped, read_lbsp(path));
}

TEST_F(MappedLbspTest, BorrowIsZeroCopyWhenAlignedAndCopiesOtherwise) {
  const BspModel m = three_node_model();
  const std::vector<uint8_t> bytes = encode_lbsp(m);
  // An aligned buffer (std::vector's storage) and the same bytes one byte into a buffer.
  std::vector<uint8_t> shifted(bytes.size() + 1);
  std::memcpy(shifted.data() + 1, bytes.data(), bytes.size());
  const MappedLbsp aligned = MappedLbsp::borrow(bytes.data(), bytes.size(), "aligned");
  const MappedLbsp unaligned = MappedLbsp::borrow(shifted.data() + 1, bytes.size(), "unaligned");
  EXPECT_TRUE(aligned.zero_copy());
  EXPECT_FALSE(aligned.mapped());
  EXPECT_GE(reinterpret_cast<const uint8_t*>(aligned.positions()), bytes.data());
  EXPECT_LT(reinterpret_cast<const uint8_t*>(aligned.positions()), bytes.data() + bytes.size());
  EXPECT_FALSE(unaligned.zero_copy());
  expect_same_vertices(aligned, m);
  expect_same_vertices(unaligned, m);
}

TEST_F(MappedLbspTest, OrdersOfTheMappedModelAreTheReadModelsOrders) {
  const BspModel m = chain_model(40);
  const std::vector<uint8_t> bytes = encode_lbsp(m);
  const MappedLbsp mapped = MappedLbsp::borrow(bytes.data(), bytes.size(), "chain");
  const BackToFrontOrder a(m), b(mapped.model());
  std::vector<uint32_t> x(3 * a.triangle_count()), y(3 * b.triangle_count());
  for (double z : {-5.0, 3.5, 17.0, 50.0}) {
    a.indices(perspective(0.2, 0.1, z), x.data());
    b.indices(perspective(0.2, 0.1, z), y.data());
    EXPECT_EQ(x, y);
  }
  std::vector<uint32_t> ids;
  EXPECT_THROW(back_to_front_triangles(mapped.model(), perspective(0, 0, 1), OrderMethod::Triangle, ids),
               std::invalid_argument);
  back_to_front_triangles(mapped.model(), perspective(0, 0, 1), OrderMethod::Unsorted, ids);
  EXPECT_EQ(ids.size(), 40u);
}

TEST_F(MappedLbspTest, ValidationIsReadLbspsForTheVertexSectionsToo) {
  const BspModel m = three_node_model();
  std::vector<uint8_t> bytes = encode_lbsp(m);
  // A NaN position with the section's checksum fixed up is still refused (checked in place).
  const std::size_t at = 200 + 20 + 4 * 4;  // header, section header, float 4 of positions
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&bytes[at], &nan, 4);
  uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a 64 of the positions payload, as lbsp-format.md says
  for (std::size_t i = 0; i < 12 * m.vertex_count(); ++i) h = (h ^ bytes[220 + i]) * 0x100000001b3ull;
  std::memcpy(&bytes[200 + 12], &h, 8);
  try {
    MappedLbsp::borrow(bytes.data(), bytes.size(), "nan");
    ADD_FAILURE() << "accepted a NaN position";
  } catch (const LbspError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite position"), std::string::npos) << e.what();
  }
  EXPECT_THROW(decode_lbsp(bytes.data(), bytes.size(), "nan"), LbspError);
}

TEST_F(MappedLbspTest, MissingFilesAndFoldersAreIoErrors) {
  EXPECT_THROW(MappedLbsp::open((dir_ / "none.lbsp").string()), LbspIoError);
  EXPECT_THROW(MappedLbsp::open(dir_.string()), LbspIoError);
  EXPECT_THROW(read_lbsp(dir_.string()), LbspIoError);
}

// The C API gives the C++ order for every view, and its views are the mapped file's.
TEST_F(MappedLbspTest, CApiOrdersAreTheCppOrders) {
  const BspModel m = three_node_model();
  const std::string path = (dir_ / "m.lbsp").string();
  write_lbsp(m, path);
  lucent_model* model = nullptr;
  ASSERT_EQ(lucent_model_open(path.c_str(), &model), LUCENT_OK) << lucent_last_error();
  lucent_model_info info;
  ASSERT_EQ(lucent_model_get_info(model, &info), LUCENT_OK);
  EXPECT_EQ(info.vertices, m.vertex_count());
  EXPECT_EQ(info.translucent_triangles, m.translucent_triangles);
  EXPECT_EQ(info.origin[2], m.origin[2]);
  lucent_object_info object;
  ASSERT_EQ(lucent_model_object(model, 0, &object), LUCENT_OK);
  EXPECT_STREQ(object.name, "glass");
  EXPECT_STREQ(object.texture, "glass.png");
  const BackToFrontOrder order(m);
  std::vector<uint32_t> expected(3 * order.triangle_count()), got(expected.size());
  for (double x : {-4.0, -0.5, 0.0, 0.5, 4.0})
    for (int ortho = 0; ortho < 2; ++ortho) {
      const View v = ortho ? orthographic(x, 0.3, -1) : perspective(x, 0.3, 2);
      order.indices(v, expected.data());
      lucent_view cv = {
          {v.eye[0], v.eye[1], v.eye[2]}, {v.direction[0], v.direction[1], v.direction[2]}, ortho};
      std::size_t written = 0;
      ASSERT_EQ(lucent_order_indices(model, &cv, got.data(), got.size(), &written), LUCENT_OK);
      EXPECT_EQ(written, got.size());
      EXPECT_EQ(got, expected) << "x " << x << " orthographic " << ortho;
    }
  lucent_model_free(model);
}

// Every hostile .lbsp of the fuzz corpus: a status and a message through the C API, by path and from
// memory (the ASan suite runs this too).
TEST(CApiHostileCorpus, EveryFileGivesAStatusAndAMessage) {
  const std::filesystem::path dir = std::filesystem::path(LUCENT_SOURCE_DIR) / "tests" / "corpus" / "lbsp";
  std::size_t files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    ++files;
    const std::string path = e.path().string();
    lucent_model* model = reinterpret_cast<lucent_model*>(&files);  // must be overwritten with NULL
    const lucent_status by_path = lucent_model_open(path.c_str(), &model);
    EXPECT_EQ(by_path, LUCENT_FORMAT_ERROR) << path;
    EXPECT_EQ(model, nullptr);
    EXPECT_GT(std::strlen(lucent_last_error()), 0u) << path;
    std::ifstream in(e.path(), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(lucent_model_from_memory(bytes.data(), bytes.size(), &model), LUCENT_FORMAT_ERROR) << path;
    EXPECT_NE(std::string(lucent_last_error()).find("lucent_model_from_memory: "), std::string::npos);
  }
  EXPECT_GE(files, 2u) << "the corpus in " << dir << " is missing";
}

}  // namespace
}  // namespace lucent::test
