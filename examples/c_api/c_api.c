/* c_api: open a .lbsp through the C API, order it for an eye, print the first triangles; a bad file
 * prints the library's status and message.
 * usage: c_api FILE.lbsp [X Y Z] */
#include <stdio.h>
#include <stdlib.h>

#include "lucent/runtime.h"

int main(int argc, char** argv) {
  lucent_model* model = NULL;
  lucent_model_info info;
  lucent_vertex_data vertices;
  lucent_view view = {{0, 0, 0}, {0, 0, -1}, 0};
  uint32_t* order;
  size_t count, written = 0, t;
  lucent_status status;
  int k;

  if (argc != 2 && argc != 5) {
    fprintf(stderr, "usage: %s FILE.lbsp [X Y Z]\n", argv[0]);
    return 2;
  }
  status = lucent_model_open(argv[1], &model); /* once: map, validate, prepare the order */
  if (status != LUCENT_OK) {
    fprintf(stderr, "%s: %s\n", lucent_status_name(status), lucent_last_error());
    return 1;
  }
  lucent_model_get_info(model, &info);
  lucent_model_vertex_data(model, &vertices); /* upload these once: positions, indices (opaque last) */
  for (k = 0; k < 3; ++k) view.eye[k] = argc == 5 ? atof(argv[2 + k]) : info.bounds_max[k] + 1;

  count = 3 * (size_t)info.translucent_triangles;
  order = (uint32_t*)malloc(4 * (count ? count : 1)); /* the caller's buffer, reused every frame */
  status = lucent_order_indices(model, &view, order, count, &written); /* every frame */
  if (status != LUCENT_OK) {
    fprintf(stderr, "%s: %s\n", lucent_status_name(status), lucent_last_error());
    free(order);
    lucent_model_free(model);
    return 1;
  }
  printf("lucent %s: %llu vertices (%s), %llu translucent triangles, eye %g %g %g, far to near:\n",
         lucent_version(), (unsigned long long)info.vertices, vertices.zero_copy ? "zero-copy" : "copied",
         (unsigned long long)info.translucent_triangles, view.eye[0], view.eye[1], view.eye[2]);
  for (t = 0; t < written / 3 && t < 5; ++t)
    printf("  %u %u %u\n", order[3 * t], order[3 * t + 1], order[3 * t + 2]);
  free(order);
  lucent_model_free(model);
  return 0;
}
