// fuzz/make_lbsp_seeds.cpp — writes small valid .lbsp files from generated scenes into the folder given
// as argv[1]: scripts/fuzz makes the lbsp seeds with the current builder, so that they always match
// the current file format (committed .lbsp seeds would go stale with every version bump).
#include <cstdio>
#include <string>

#include "lucent/build.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_lbsp_seeds FOLDER\n");
    return 1;
  }
  const struct {
    const char* name;
    const char* generator;
    const char* params;
  } seeds[] = {{"pinwheel", "pinwheel", "{}"},
               {"crossing", "crossing", "{}"},
               {"stack3", "stack", R"({"layers": 3})"},
               {"soup6", "soup", R"({"n": 6, "seed": 2})"},
               {"shells", "nested-shells", R"({"shells": 1, "segments": 4})"}};
  for (const auto& s : seeds) {
    lucent::Scene scene = lucent::generate_scene(s.generator, s.params);
    if (std::string(s.name) == "stack3") scene.objects.back().translucent = false;  // an opaque range too
    const lucent::BuildResult r = lucent::build_bsp(scene);
    lucent::write_lbsp(r.model, std::string(argv[1]) + "/" + s.name + ".lbsp");
  }
  return 0;
}
