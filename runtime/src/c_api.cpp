// c_api.cpp — lucent/runtime.h over the C++ runtime: handles, status codes, per-thread messages.
//
// Every entry point catches every exception (LbspIoError -> IO_ERROR, LbspError -> FORMAT_ERROR,
// std::bad_alloc -> OUT_OF_MEMORY, anything else -> INTERNAL_ERROR) and stores its message in this
// thread's last_error, so no exception ever crosses into C.
#include "lucent/runtime.h"

#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "lucent/runtime.hpp"

#ifndef LUCENT_VERSION_STRING
#error "LUCENT_VERSION_STRING must be defined by runtime/CMakeLists.txt"
#endif

struct lucent_model {
  std::vector<uint8_t> owned;  // the bytes of lucent_model_from_memory (MappedLbsp borrows them)
  lucent::MappedLbsp file;
  lucent::BackToFrontOrder order;
};

namespace {

thread_local std::string last_error;

lucent_status fail(lucent_status status, const std::string& message) {
  try {
    last_error = message;
  } catch (...) {
    last_error.clear();  // no memory for the message: the status still says what happened
  }
  return status;
}

lucent_status null_argument(const char* function, const char* argument) {
  return fail(LUCENT_INVALID_ARGUMENT, std::string(function) + ": " + argument + " is NULL");
}

// Runs `body` (which returns a status) and turns every exception into a status and a message.
template <typename Body>
lucent_status guarded(const char* function, Body&& body) {
  try {
    return body();
  } catch (const lucent::LbspIoError& e) {
    return fail(LUCENT_IO_ERROR, e.what());
  } catch (const lucent::LbspError& e) {
    return fail(LUCENT_FORMAT_ERROR, e.what());
  } catch (const std::bad_alloc&) {
    return fail(LUCENT_OUT_OF_MEMORY, std::string(function) + ": out of memory");
  } catch (const std::exception& e) {
    return fail(LUCENT_INTERNAL_ERROR, std::string(function) + ": " + e.what());
  } catch (...) {
    return fail(LUCENT_INTERNAL_ERROR, std::string(function) + ": unknown exception");
  }
}

// Validated bytes to a handle: the order's own limits (BackToFrontOrder throws std::invalid_argument
// above 2^31 nodes or 2^30 translucent triangles) are format limits for a caller.
lucent_status make_model(const char* function, lucent_model* model, lucent_model** out) {
  try {
    model->order = lucent::BackToFrontOrder(model->file.model());
  } catch (const std::invalid_argument& e) {
    delete model;
    return fail(LUCENT_FORMAT_ERROR, std::string(function) + ": " + e.what());
  } catch (...) {
    delete model;
    throw;
  }
  *out = model;
  return LUCENT_OK;
}

lucent::View to_view(const lucent_view& v) {
  lucent::View view;
  for (int k = 0; k < 3; ++k) {
    view.eye[k] = v.eye[k];
    view.direction[k] = v.direction[k];
  }
  view.orthographic = v.orthographic != 0;
  return view;
}

template <typename Write>
lucent_status order(const char* function, const lucent_model* model, const lucent_view* view, uint32_t* out,
                    size_t capacity, size_t* written, size_t per_triangle, Write&& write) {
  if (!model) return null_argument(function, "model");
  if (!view) return null_argument(function, "view");
  const size_t needed = per_triangle * model->order.triangle_count();
  if (written) *written = needed;
  if (capacity < needed)
    return fail(LUCENT_BUFFER_TOO_SMALL, std::string(function) + ": the buffer holds " +
                                             std::to_string(capacity) + " values, the order needs " +
                                             std::to_string(needed));
  if (needed > 0 && !out) return null_argument(function, "out");
  return guarded(function, [&] {
    if (needed > 0) write(to_view(*view), out);
    return LUCENT_OK;
  });
}

}  // namespace

extern "C" {

const char* lucent_version(void) {
  return LUCENT_VERSION_STRING;
}

const char* lucent_status_name(lucent_status status) {
  switch (status) {
    case LUCENT_OK:
      return "OK";
    case LUCENT_INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case LUCENT_IO_ERROR:
      return "IO_ERROR";
    case LUCENT_FORMAT_ERROR:
      return "FORMAT_ERROR";
    case LUCENT_BUFFER_TOO_SMALL:
      return "BUFFER_TOO_SMALL";
    case LUCENT_OUT_OF_MEMORY:
      return "OUT_OF_MEMORY";
    case LUCENT_INTERNAL_ERROR:
      return "INTERNAL_ERROR";
  }
  return "UNKNOWN";
}

const char* lucent_last_error(void) {
  return last_error.c_str();
}

lucent_status lucent_model_open(const char* path, lucent_model** out) {
  if (!out) return null_argument("lucent_model_open", "out");
  *out = nullptr;
  if (!path) return null_argument("lucent_model_open", "path");
  return guarded("lucent_model_open", [&] {
    auto* model = new lucent_model;
    try {
      model->file = lucent::MappedLbsp::open(path);
    } catch (...) {
      delete model;
      throw;
    }
    return make_model("lucent_model_open", model, out);
  });
}

lucent_status lucent_model_from_memory(const void* data, size_t size, lucent_model** out) {
  if (!out) return null_argument("lucent_model_from_memory", "out");
  *out = nullptr;
  if (!data && size > 0) return null_argument("lucent_model_from_memory", "data");
  return guarded("lucent_model_from_memory", [&] {
    auto* model = new lucent_model;
    try {
      const auto* bytes = static_cast<const uint8_t*>(data);
      model->owned.assign(bytes, bytes + size);
      model->file = lucent::MappedLbsp::borrow(model->owned.data(), size, "lucent_model_from_memory");
    } catch (...) {
      delete model;
      throw;
    }
    return make_model("lucent_model_from_memory", model, out);
  });
}

lucent_status lucent_model_borrow_memory(const void* data, size_t size, lucent_model** out) {
  if (!out) return null_argument("lucent_model_borrow_memory", "out");
  *out = nullptr;
  if (!data && size > 0) return null_argument("lucent_model_borrow_memory", "data");
  return guarded("lucent_model_borrow_memory", [&] {
    auto* model = new lucent_model;
    try {
      model->file = lucent::MappedLbsp::borrow(data, size, "lucent_model_borrow_memory");
    } catch (...) {
      delete model;
      throw;
    }
    return make_model("lucent_model_borrow_memory", model, out);
  });
}

void lucent_model_free(lucent_model* model) {
  delete model;
}

lucent_status lucent_model_get_info(const lucent_model* model, lucent_model_info* out) {
  if (!model) return null_argument("lucent_model_get_info", "model");
  if (!out) return null_argument("lucent_model_get_info", "out");
  const lucent::BspModel& m = model->file.model();
  lucent_model_info info{};
  info.vertices = model->file.vertex_count();
  info.triangles = m.triangle_count();
  info.translucent_triangles = m.translucent_triangles;
  info.nodes = m.nodes.size();
  info.objects = m.objects.size();
  for (int k = 0; k < 3; ++k) {
    info.origin[k] = m.origin[k];
    info.bounds_min[k] = m.bounds_min[k];
    info.bounds_max[k] = m.bounds_max[k];
  }
  *out = info;
  return LUCENT_OK;
}

lucent_status lucent_model_vertex_data(const lucent_model* model, lucent_vertex_data* out) {
  if (!model) return null_argument("lucent_model_vertex_data", "model");
  if (!out) return null_argument("lucent_model_vertex_data", "out");
  const lucent::MappedLbsp& f = model->file;
  out->positions = f.positions();
  out->normals = f.normals();
  out->colors = f.colors();
  out->uvs = f.uvs();
  out->indices = f.indices();
  out->zero_copy = f.zero_copy() ? 1 : 0;
  return LUCENT_OK;
}

lucent_status lucent_model_object(const lucent_model* model, uint64_t index, lucent_object_info* out) {
  if (!model) return null_argument("lucent_model_object", "model");
  if (!out) return null_argument("lucent_model_object", "out");
  const std::vector<lucent::BspObject>& objects = model->file.model().objects;
  if (index >= objects.size())
    return fail(LUCENT_INVALID_ARGUMENT, "lucent_model_object: index " + std::to_string(index) +
                                             " is out of range (object count " +
                                             std::to_string(objects.size()) + ")");
  const lucent::BspObject& o = objects[index];
  out->name = o.name.c_str();
  out->texture = o.texture.c_str();
  for (int k = 0; k < 4; ++k) out->base_rgba[k] = o.base_rgba[k];
  out->blend = o.blend;
  out->translucent = o.translucent ? 1 : 0;
  return LUCENT_OK;
}

lucent_status lucent_model_triangle_objects(const lucent_model* model, const uint32_t** out) {
  if (!model) return null_argument("lucent_model_triangle_objects", "model");
  if (!out) return null_argument("lucent_model_triangle_objects", "out");
  const std::vector<uint32_t>& ids = model->file.model().triangle_object;
  *out = ids.empty() ? nullptr : ids.data();
  return LUCENT_OK;
}

lucent_status lucent_order_indices(const lucent_model* model, const lucent_view* view, uint32_t* out,
                                   size_t capacity, size_t* written) {
  return order("lucent_order_indices", model, view, out, capacity, written, 3,
               [&](const lucent::View& v, uint32_t* o) { model->order.indices(v, o); });
}

lucent_status lucent_order_triangles(const lucent_model* model, const lucent_view* view, uint32_t* out,
                                     size_t capacity, size_t* written) {
  return order("lucent_order_triangles", model, view, out, capacity, written, 1,
               [&](const lucent::View& v, uint32_t* o) { model->order.triangles(v, o); });
}

}  // extern "C"
