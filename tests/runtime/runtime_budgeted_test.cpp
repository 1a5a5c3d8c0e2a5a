// A file built with a split budget (unresolved leaves, ordered by centroid depth per view) gives the
// same orders through every way of loading it: read_lbsp, MappedLbsp (mapped and borrowed), and the C
// API, as BackToFrontOrder, OrderUpdate and lucent_order_indices / lucent_order_triangles.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "lucent/runtime.h"
#include "lucent/runtime.hpp"
#include "runtime_temp_folder.hpp"
#include "scene_test_models.hpp"
#include "support/view_paths.hpp"

namespace lucent::test {
namespace {

using BudgetedFileTest = TempFolderTest;

// Views around and through the model, perspective and orthographic.
std::vector<View> views_of(const BspModel& m) {
  std::vector<View> views;
  for (View v : orbit_views(m, {24, 15.0})) {
    views.push_back(v);
    v.orthographic = true;
    for (int k = 0; k < 3; ++k) v.direction[k] = 0.5 * (m.bounds_min[k] + m.bounds_max[k]) - v.eye[k];
    views.push_back(v);
  }
  for (const View& v : walk_views(m, 11)) views.push_back(v);
  return views;
}

TEST_F(BudgetedFileTest, EveryLoaderGivesTheReadModelsOrder) {
  const std::string path = (dir_ / "budget.lbsp").string();
  write_lbsp(budgeted_mesh("pig.off", 1.2), path);
  const BspModel read = read_lbsp(path);
  ASSERT_GT(unresolved_nodes(read), 0u);
  const std::vector<uint8_t> bytes = encode_lbsp(read);
  const MappedLbsp mapped = MappedLbsp::open(path),
                   borrowed = MappedLbsp::borrow(bytes.data(), bytes.size(), "b");
  EXPECT_TRUE(mapped.zero_copy());                      // the views still point into the file
  EXPECT_EQ(mapped.model().positions, read.positions);  // the copy the centroid sort reads
  lucent_model* c_model = nullptr;
  ASSERT_EQ(lucent_model_open(path.c_str(), &c_model), LUCENT_OK) << lucent_last_error();

  const BackToFrontOrder expected(read), from_mapped(mapped.model()), from_borrowed(borrowed.model());
  OrderUpdate update(mapped.model());
  const std::size_t n = expected.triangle_count();
  std::vector<uint32_t> want(3 * n), got(3 * n), kept(3 * n), want_ids(n), got_ids(n);
  const std::vector<View> views = views_of(read);
  update.reset(views[0], kept.data());
  for (std::size_t f = 0; f < views.size(); ++f) {
    SCOPED_TRACE("view " + std::to_string(f));
    const View& v = views[f];
    expected.indices(v, want.data());
    from_mapped.indices(v, got.data());
    EXPECT_EQ(got, want);
    from_borrowed.indices(v, got.data());
    EXPECT_EQ(got, want);
    update.update(v, kept.data());
    EXPECT_EQ(kept, want);
    const lucent_view cv = {{v.eye[0], v.eye[1], v.eye[2]},
                            {v.direction[0], v.direction[1], v.direction[2]},
                            v.orthographic ? 1 : 0};
    std::size_t written = 0;
    ASSERT_EQ(lucent_order_indices(c_model, &cv, got.data(), got.size(), &written), LUCENT_OK)
        << lucent_last_error();
    EXPECT_EQ(got, want);
    expected.triangles(v, want_ids.data());
    ASSERT_EQ(lucent_order_triangles(c_model, &cv, got_ids.data(), n, &written), LUCENT_OK);
    EXPECT_EQ(got_ids, want_ids);
    if (HasFailure()) break;
  }
  lucent_model_free(c_model);
}

}  // namespace
}  // namespace lucent::test
