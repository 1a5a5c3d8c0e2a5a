// embed_order: load a .lbsp, prepare its order once, order it for an eye, print the first triangles.
// usage: embed_order FILE.lbsp [X Y Z]
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "lucent/runtime.hpp"

int main(int argc, char** argv) {
  if (argc != 2 && argc != 5) {
    std::fprintf(stderr, "usage: %s FILE.lbsp [X Y Z]\n", argv[0]);
    return 2;
  }
  try {
    const lucent::BspModel model = lucent::read_lbsp(argv[1]);  // throws lucent::LbspError on a bad file
    const lucent::BackToFrontOrder order(model);  // once: the flat tree; keeps a pointer to model
    std::vector<uint32_t> indices(3 * order.triangle_count());  // caller-owned, reused every frame

    lucent::View view;  // perspective eye point in world space (or orthographic + direction)
    for (int k = 0; k < 3; ++k) view.eye[k] = argc == 5 ? std::atof(argv[2 + k]) : model.bounds_max[k] + 1;
    order.indices(view, indices.data());  // every frame: exact far-to-near order, no allocation

    // Opaque triangles first (depth writes on), then these with blending on and depth writes off:
    // glBufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0, 4 * indices.size(), indices.data());
    // glDrawElements(GL_TRIANGLES, GLsizei(indices.size()), GL_UNSIGNED_INT, nullptr);
    std::printf("%zu translucent triangles, eye %g %g %g, far to near:\n", order.triangle_count(),
                view.eye[0], view.eye[1], view.eye[2]);
    for (std::size_t t = 0; t < order.triangle_count() && t < 5; ++t)
      std::printf("  %u %u %u\n", indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]);
  } catch (const lucent::LbspError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
