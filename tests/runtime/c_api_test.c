/* The C API of lucent_runtime, used from C (this file is compiled as C11, not C++).
 *
 * usage: c_api_test MODEL.lbsp [HOSTILE.lbsp ...]
 * MODEL.lbsp is a valid file (CTest builds one with `lucent build`, and one with `--max-growth`, whose
 * unresolved leaf the order sorts by centroid depth per view); every HOSTILE file must be refused
 * with a status and a message. Besides those files, the test makes its own hostile inputs from the
 * model: every truncation and every single flipped byte (each is caught by a length or checksum check).
 * Prints "N passed, M failed" and exits non-zero when any check failed. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lucent/runtime.h"

static int passed = 0, failed = 0;

#define CHECK(cond)                                                      \
  do {                                                                   \
    if (cond) {                                                          \
      ++passed;                                                          \
    } else {                                                             \
      ++failed;                                                          \
      fprintf(stderr, "%s:%d: failed: %s\n", __FILE__, __LINE__, #cond); \
    }                                                                    \
  } while (0)

static unsigned char* read_all(const char* path, size_t* size) {
  FILE* f = fopen(path, "rb");
  unsigned char* data = NULL;
  long n;
  if (!f) return NULL;
  if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0) {
    data = (unsigned char*)malloc(n > 0 ? (size_t)n : 1);
    if (data && fread(data, 1, (size_t)n, f) != (size_t)n) {
      free(data);
      data = NULL;
    }
    *size = (size_t)n;
  }
  fclose(f);
  return data;
}

/* A refused input: no handle, a failure status, and a message. */
static void check_refused(lucent_status status, const lucent_model* model) {
  CHECK(status != LUCENT_OK);
  CHECK(model == NULL);
  CHECK(strlen(lucent_last_error()) > 0);
}

/* The order is a permutation of the translucent triangles, and its index buffer is those triangles'
 * indices in that order. */
static void check_order(const lucent_model* model, const lucent_view* view) {
  lucent_model_info info;
  lucent_vertex_data v;
  size_t n, written = 0, i;
  uint32_t *ids, *indices;
  unsigned char* seen;
  CHECK(lucent_model_get_info(model, &info) == LUCENT_OK);
  CHECK(lucent_model_vertex_data(model, &v) == LUCENT_OK);
  n = (size_t)info.translucent_triangles;
  ids = (uint32_t*)malloc(4 * (n + 1));
  indices = (uint32_t*)malloc(12 * (n + 1));
  seen = (unsigned char*)calloc(n + 1, 1);
  CHECK(lucent_order_triangles(model, view, ids, n, &written) == LUCENT_OK);
  CHECK(written == n);
  CHECK(lucent_order_indices(model, view, indices, 3 * n, &written) == LUCENT_OK);
  CHECK(written == 3 * n);
  for (i = 0; i < n; ++i) {
    const uint32_t t = ids[i];
    if (t >= n || seen[t]) {
      CHECK(t < n && !seen[t]);
      break;
    }
    seen[t] = 1;
    CHECK(memcmp(indices + 3 * i, v.indices + 3 * (size_t)t, 12) == 0);
  }
  free(ids);
  free(indices);
  free(seen);
}

int main(int argc, char** argv) {
  lucent_model *model = NULL, *copy = NULL, *bad = NULL;
  lucent_model_info info, copy_info;
  lucent_vertex_data v;
  lucent_object_info object;
  lucent_view view = {{0.3, -0.2, 9.0}, {0, 0, -1}, 0};
  unsigned char* bytes;
  size_t size = 0, needed = 0, i;
  uint32_t one = 0;
  const uint32_t* triangle_objects = NULL;
  int a;

  if (argc < 2) {
    fprintf(stderr, "usage: %s MODEL.lbsp [HOSTILE.lbsp ...]\n", argv[0]);
    return 2;
  }
  CHECK(strcmp(lucent_status_name(LUCENT_FORMAT_ERROR), "FORMAT_ERROR") == 0);
  CHECK(strlen(lucent_version()) >= 5);

  /* Loading a valid file, by mapping and from memory: the same model. */
  CHECK(lucent_model_open(argv[1], &model) == LUCENT_OK);
  if (!model) {
    fprintf(stderr, "%s\n", lucent_last_error());
    printf("%d passed, %d failed\n", passed, failed + 1);
    return 1;
  }
  CHECK(lucent_model_get_info(model, &info) == LUCENT_OK);
  CHECK(info.translucent_triangles > 0 && info.translucent_triangles <= info.triangles);
  CHECK(lucent_model_vertex_data(model, &v) == LUCENT_OK);
  CHECK(v.positions != NULL && v.indices != NULL);
  CHECK(v.zero_copy == 1); /* a mapping is page-aligned, and this host is little-endian */
  CHECK(lucent_model_object(model, 0, &object) == LUCENT_OK && object.name != NULL);
  CHECK(lucent_model_object(model, info.objects, &object) == LUCENT_INVALID_ARGUMENT);
  CHECK(lucent_model_triangle_objects(model, &triangle_objects) == LUCENT_OK && triangle_objects != NULL);

  bytes = read_all(argv[1], &size);
  CHECK(bytes != NULL);
  CHECK(lucent_model_from_memory(bytes, size, &copy) == LUCENT_OK);
  CHECK(lucent_model_get_info(copy, &copy_info) == LUCENT_OK);
  CHECK(memcmp(&info, &copy_info, sizeof info) == 0);

  /* Orders: perspective and orthographic, checked for shape; the two handles agree. */
  check_order(model, &view);
  view.orthographic = 1;
  check_order(model, &view);
  view.orthographic = 0;
  {
    const size_t n = 3 * (size_t)info.translucent_triangles;
    uint32_t* x = (uint32_t*)malloc(4 * n);
    uint32_t* y = (uint32_t*)malloc(4 * n);
    CHECK(lucent_order_indices(model, &view, x, n, NULL) == LUCENT_OK);
    CHECK(lucent_order_indices(copy, &view, y, n, NULL) == LUCENT_OK);
    CHECK(memcmp(x, y, 4 * n) == 0);
    free(x);
    free(y);
  }

  /* Caller errors: a size query, a short buffer, null arguments. */
  CHECK(lucent_order_indices(model, &view, NULL, 0, &needed) == LUCENT_BUFFER_TOO_SMALL);
  CHECK(needed == 3 * info.translucent_triangles);
  CHECK(lucent_order_indices(model, &view, &one, 1, &needed) == LUCENT_BUFFER_TOO_SMALL);
  CHECK(strlen(lucent_last_error()) > 0);
  CHECK(lucent_order_indices(NULL, &view, &one, 1, NULL) == LUCENT_INVALID_ARGUMENT);
  CHECK(lucent_order_indices(model, NULL, &one, 1, NULL) == LUCENT_INVALID_ARGUMENT);
  CHECK(lucent_model_get_info(NULL, &info) == LUCENT_INVALID_ARGUMENT);
  CHECK(lucent_model_open(NULL, &bad) == LUCENT_INVALID_ARGUMENT && bad == NULL);
  check_refused(lucent_model_open("no/such/file.lbsp", &bad), bad);
  CHECK(lucent_model_open("no/such/file.lbsp", &bad) == LUCENT_IO_ERROR);
  check_refused(lucent_model_open(".", &bad), bad); /* a folder */
  check_refused(lucent_model_from_memory(NULL, 0, &bad), bad);

  /* Hostile input made here: every truncation, and every byte flipped. */
  for (i = 0; i < size; ++i) {
    lucent_status s = lucent_model_from_memory(bytes, i, &bad);
    check_refused(s, bad);
    lucent_model_free(bad);
  }
  for (i = 0; i < size; ++i) {
    lucent_status s;
    bytes[i] ^= 0x5a;
    s = lucent_model_borrow_memory(bytes, size, &bad);
    bytes[i] ^= 0x5a;
    check_refused(s, bad);
    CHECK(s == LUCENT_FORMAT_ERROR);
    lucent_model_free(bad);
  }

  /* Hostile files given on the command line (the fuzz corpus). */
  for (a = 2; a < argc; ++a) {
    lucent_status s = lucent_model_open(argv[a], &bad);
    check_refused(s, bad);
    lucent_model_free(bad);
  }

  lucent_model_free(copy);
  lucent_model_free(model);
  lucent_model_free(NULL);
  free(bytes);
  printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
