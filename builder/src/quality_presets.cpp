// quality_preset: the named splitter settings of `lucent build --quality`. Each preset is a point on the
// curve of growth against build time that docs/performance.md measures on every mesh in data/meshes
// (lucent_build_bench --presets); the values below were chosen from that table, not derived.
#include <stdexcept>
#include <string>

#include "lucent/build.hpp"

namespace lucent {

const char* quality_name(Quality quality) {
  switch (quality) {
    case Quality::Fast:
      return "fast";
    case Quality::Default:
      return "default";
    case Quality::Best:
      return "best";
  }
  return "unknown";
}

Quality parse_quality(const std::string& name) {
  for (Quality q : {Quality::Fast, Quality::Default, Quality::Best})
    if (name == quality_name(q)) return q;
  throw std::invalid_argument("unknown quality '" + name + "' (fast, default or best)");
}

BuildOptions quality_preset(Quality quality, BuildOptions base) {
  const BuildOptions defaults;
  base.candidates = defaults.candidates;
  base.score_sample = defaults.score_sample;
  base.point_candidates = defaults.point_candidates;
  base.split_weight = defaults.split_weight;
  base.free_cut = defaults.free_cut;
  base.free_cut_inherit = defaults.free_cut_inherit;
  base.free_search = defaults.free_search;
  base.free_search_budget = defaults.free_search_budget;
  base.tries = defaults.tries;
  switch (quality) {
    case Quality::Fast:
      // Half the support planes, an eighth of the point planes, a quarter of the score sample and no
      // free-plane search: about half the side tests of the scoring, which is nearly all of a build.
      // Dropping the point planes altogether as well doubles the growth on some meshes (teapot_npm).
      base.candidates = 16;
      base.point_candidates = 32;
      base.score_sample = 256;
      base.free_search = 0;
      break;
    case Quality::Default:
      break;
    case Quality::Best:
      // Every subtree below 256 fragments built eight ways, the fewest vertices kept, and free cuts
      // preferred four times as much. Thirty-two ways lower the growth by another 2% for 3 to 4 times
      // this build time.
      base.tries = 8;
      base.free_cut = 800.0;
      break;
  }
  return base;
}

}  // namespace lucent
