/* lucent/runtime.h — the C API of the sorted-draw runtime (lucent_runtime), for C, Rust or Python FFI.
 *
 * The same library as lucent/runtime.hpp, behind opaque handles, status codes and plain structs: no
 * exception crosses this interface, and every output buffer is the caller's.
 *
 * Once, at load:
 *   lucent_model* model;
 *   if (lucent_model_open("scene.lbsp", &model) != LUCENT_OK) { puts(lucent_last_error()); ... }
 *   lucent_model_info info;  lucent_model_get_info(model, &info);
 *   lucent_vertex_data v;    lucent_model_vertex_data(model, &v);   upload v.positions, v.indices, ...
 *   uint32_t* order = malloc(4 * 3 * info.translucent_triangles);   the caller's buffer, reused
 * Every frame:
 *   lucent_view view = {{x, y, z}, {0, 0, -1}, 0};
 *   lucent_order_indices(model, &view, order, 3 * info.translucent_triangles, &written);
 *   draw the opaque triangles (depth writes on), then `order` (blending on, depth writes off).
 * At the end:
 *   lucent_model_free(model);
 *
 * Loading. lucent_model_open memory-maps the file (a read into an aligned buffer where the system cannot
 * map it) and validates all of it exactly as read_lbsp does: every count, checksum, index, range and
 * value, and that the nodes form a tree. A file that fails gives LUCENT_FORMAT_ERROR, never a crash.
 * The vertex sections are used in place (zero-copy, see lucent_vertex_data); the tree and the per-triangle
 * data are decoded into the handle, which also prepares the per-frame order (BackToFrontOrder) once.
 * Files built with a split budget (`lucent build --max-growth`) are ordered too, exactly as the C++
 * runtime orders them: their unresolved leaves by centroid depth for each view, from a copy of the
 * positions that the handle keeps for them (12 bytes per vertex).
 *
 * Errors. Every function that can fail returns a lucent_status; on failure it writes nothing to its
 * outputs except where documented (LUCENT_BUFFER_TOO_SMALL writes the size needed), and
 * lucent_last_error() returns a message naming the problem (and the file), kept per thread until the
 * next failing call on that thread. lucent_status_name() names a status.
 *
 * Memory. A handle owns its data until lucent_model_free. Pointers it hands out (vertex data, object
 * names) stay valid, unchanged, until then. Orders are written into buffers the caller allocates; the
 * library allocates nothing per frame (after a thread's first call on the largest tree it orders).
 *
 * Threading. A handle is immutable after it is made: any number of threads may call lucent_order_* and
 * the getters on the same handle at once. lucent_model_free must not race with other calls on that
 * handle. lucent_last_error() is per thread.
 *
 * Coordinates. Positions are floats relative to info.origin (double), so scenes far from the origin keep
 * their precision; views are in world coordinates (double). The sign tests of the order are exact.
 */
#ifndef LUCENT_RUNTIME_H
#define LUCENT_RUNTIME_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** What a call did. Values are stable: they are part of the ABI. */
typedef enum lucent_status {
  LUCENT_OK = 0,
  LUCENT_INVALID_ARGUMENT = 1, /**< a null pointer where one is required, an index out of range */
  LUCENT_IO_ERROR = 2,         /**< the file cannot be opened or read, or is not a regular file */
  LUCENT_FORMAT_ERROR = 3,     /**< not a valid .lbsp: malformed, truncated, corrupted, or over a limit */
  LUCENT_BUFFER_TOO_SMALL = 4, /**< the caller's buffer holds fewer values than needed (*written: needed) */
  LUCENT_OUT_OF_MEMORY = 5,
  LUCENT_INTERNAL_ERROR = 6 /**< a bug in the library; the message says what */
} lucent_status;

/** A loaded, validated model with its per-frame order prepared. Opaque. */
typedef struct lucent_model lucent_model;

/** Counts and header values of a model. */
typedef struct lucent_model_info {
  uint64_t vertices;
  uint64_t triangles;             /**< all triangles: translucent first, then opaque */
  uint64_t translucent_triangles; /**< triangles [0, translucent_triangles) are the ordered ones */
  uint64_t nodes;
  uint64_t objects;
  double origin[3]; /**< positions are relative to this */
  double bounds_min[3];
  double bounds_max[3]; /**< world-space bounds of all vertices */
} lucent_model_info;

/** Views of a model's vertex and index data, owned by the model (valid until lucent_model_free).
 * Where `zero_copy` is 1 they point straight into the file's mapping (or the caller's borrowed memory):
 * nothing was copied. Optional attributes the file lacks are NULL. */
typedef struct lucent_vertex_data {
  const float* positions;  /**< 3 floats per vertex, relative to info.origin */
  const float* normals;    /**< 3 floats per vertex, or NULL */
  const uint8_t* colors;   /**< 4 bytes (RGBA8) per vertex, or NULL */
  const float* uvs;        /**< 2 floats per vertex, or NULL */
  const uint32_t* indices; /**< 3 vertex indices per triangle (all triangles; opaque ones last) */
  int zero_copy;           /**< 1: every pointer above is into the file's bytes; 0: some are copies */
} lucent_vertex_data;

/** How the triangles of an object are blended (the values of lucent::BlendMode), as GL blend factors. */
typedef enum lucent_blend {
  LUCENT_BLEND_OVER = 0,          /**< (SRC_ALPHA, ONE_MINUS_SRC_ALPHA) */
  LUCENT_BLEND_PREMULTIPLIED = 1, /**< (ONE, ONE_MINUS_SRC_ALPHA), colour premultiplied by alpha */
  LUCENT_BLEND_TRANSMIT = 2,      /**< (ONE, SRC_ALPHA) */
  LUCENT_BLEND_ADDITIVE = 3       /**< (SRC_ALPHA, ONE): order independent */
} lucent_blend;

/** One object's material (triangles carry their object's index, see lucent_model_triangle_objects). */
typedef struct lucent_object_info {
  const char* name;    /**< NUL-terminated, owned by the model */
  const char* texture; /**< path as given at build time, "" when none; owned by the model */
  float base_rgba[4];
  int blend;       /**< a lucent_blend value */
  int translucent; /**< 1: its triangles are in the order; 0: opaque */
} lucent_object_info;

/** Where the viewer is, in world coordinates: a perspective eye point, or with orthographic = 1 a view
 * direction (eye unused). */
typedef struct lucent_view {
  double eye[3];
  double direction[3];
  int orthographic;
} lucent_view;

/** The library's version, "MAJOR.MINOR.PATCH". */
const char* lucent_version(void);
/** The enumerator's name without the prefix ("OK", "FORMAT_ERROR", ...); "UNKNOWN" for other values. */
const char* lucent_status_name(lucent_status status);
/** This thread's message for its last failing call ("" when none failed yet). Valid until this thread's
 * next call into the library. */
const char* lucent_last_error(void);

/* ---- Once: loading ---------------------------------------------------------------------------- */

/** Maps (or reads) and validates the .lbsp at `path` (NUL-terminated, the system's encoding), and
 * prepares its order. On success *out is a new handle; on failure *out is set to NULL. */
lucent_status lucent_model_open(const char* path, lucent_model** out);
/** The same from `size` bytes at `data`, which are copied (the caller may free them on return). */
lucent_status lucent_model_from_memory(const void* data, size_t size, lucent_model** out);
/** The same without a copy: the caller keeps the `size` bytes at `data` alive and unchanged until
 * lucent_model_free. Vertex data is zero-copy when `data` is 4-byte aligned on a little-endian host. */
lucent_status lucent_model_borrow_memory(const void* data, size_t size, lucent_model** out);
/** Frees a handle and everything it handed out. NULL is allowed and does nothing. */
void lucent_model_free(lucent_model* model);

/* ---- Getters (any time, any thread) ----------------------------------------------------------- */

lucent_status lucent_model_get_info(const lucent_model* model, lucent_model_info* out);
lucent_status lucent_model_vertex_data(const lucent_model* model, lucent_vertex_data* out);
/** Object `index` (< info.objects). */
lucent_status lucent_model_object(const lucent_model* model, uint64_t index, lucent_object_info* out);
/** Per triangle, the index of its object: info.triangles values, owned by the model. */
lucent_status lucent_model_triangle_objects(const lucent_model* model, const uint32_t** out);

/* ---- Every frame: the order -------------------------------------------------------------------- */

/** The translucent triangles far to near for `view`, as an index buffer (3 vertex indices per triangle,
 * ready for GL_ELEMENT_ARRAY_BUFFER), into out[0, 3 * info.translucent_triangles). `capacity` is the
 * number of uint32_t values `out` holds. *written (when not NULL) receives the number of values needed,
 * also when the buffer is too small (LUCENT_BUFFER_TOO_SMALL; nothing written). `out` may be NULL with
 * capacity 0 to ask the size. Exact (the same order as lucent::BackToFrontOrder::indices). */
lucent_status lucent_order_indices(const lucent_model* model, const lucent_view* view, uint32_t* out,
                                   size_t capacity, size_t* written);
/** The same order as translucent triangle ids (info.translucent_triangles values). */
lucent_status lucent_order_triangles(const lucent_model* model, const lucent_view* view, uint32_t* out,
                                     size_t capacity, size_t* written);

#ifdef __cplusplus
}
#endif

#endif /* LUCENT_RUNTIME_H */
