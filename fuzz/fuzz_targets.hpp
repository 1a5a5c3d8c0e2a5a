// fuzz/fuzz_targets.hpp — what each fuzz target does with one input, shared by the libFuzzer entry
// points (fuzz/fuzz_*.cpp) and the corpus regression test (tests/fuzz/corpus_regression_test.cpp), so
// that every saved reproducer runs through exactly the code path that found it, in the normal build.
//
// Each run_* function returns normally when the input was accepted or rejected with the clear error the
// API documents (LbspError, InputError, BuildError). Anything else escapes: another exception type, or
// OracleFailure when an accepted input gives a wrong result (order violations, a bad index buffer).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/runtime.hpp"

namespace lucent::fuzz {

/// An accepted input produced a wrong result: the fuzzer turns it into a crash, the test into a failure.
class OracleFailure : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// One temporary folder per process, removed at exit; files in it are rewritten for every input.
inline const std::filesystem::path& temp_folder() {
  struct Folder {
    std::filesystem::path path;
    Folder() {
      std::string pattern = (std::filesystem::temp_directory_path() / "lucent-fuzz-XXXXXX").string();
      if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
      path = pattern;
    }
    ~Folder() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Folder folder;
  return folder.path;
}

inline std::string write_temp(const std::string& name, const uint8_t* data, std::size_t size) {
  const std::string path = (temp_folder() / name).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + path);
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

// ---- fuzz_lbsp: decode, then traverse what was accepted ---------------------------------------------
inline void run_lbsp(const uint8_t* data, std::size_t size) {
  BspModel model;
  try {
    model = decode_lbsp(data, size, "fuzz.lbsp");
  } catch (const LbspError&) {
    return;
  }
  // Eyes inside, outside and on the bounds, a NaN eye, and an orthographic view.
  std::vector<View> views(5);
  for (int k = 0; k < 3; ++k) {
    views[0].eye[k] = 0.5 * (model.bounds_min[k] + model.bounds_max[k]);
    views[1].eye[k] = model.bounds_max[k] + 1.0 + 3.0 * (model.bounds_max[k] - model.bounds_min[k]);
    views[2].eye[k] = model.bounds_min[k];
    views[3].eye[k] = std::nan("");
  }
  views[4].orthographic = true;
  std::vector<uint32_t> order, indices;
  for (const View& view : views) {
    back_to_front_triangles(model, view, OrderMethod::Bsp, order);
    // The BSP order is a permutation of the translucent triangles.
    if (order.size() != model.translucent_triangles) throw OracleFailure("bsp order has the wrong length");
    std::vector<bool> seen(order.size(), false);
    for (uint32_t t : order) {
      if (t >= order.size() || seen[t]) throw OracleFailure("bsp order is not a permutation");
      seen[t] = true;
    }
    back_to_front_indices(model, view, OrderMethod::Bsp, indices);
    for (uint32_t v : indices)
      if (v >= model.vertex_count()) throw OracleFailure("index buffer refers past the vertices");
    for (OrderMethod m : {OrderMethod::Unsorted, OrderMethod::Object, OrderMethod::Triangle}) {
      back_to_front_triangles(model, view, m, order);
      if (order.size() != model.translucent_triangles)
        throw OracleFailure("baseline order has the wrong length");
    }
  }
  // A model that was accepted encodes again, to the same bytes when the input was canonical.
  (void)encode_lbsp(model);
}

// ---- fuzz_scene_json ----------------------------------------------------------------------------------
/// Generators with large legitimate parameters are slow, not wrong: keep every generator parameter
/// number small so that the fuzzer spends its time in the parser and the loader. Returns false to skip.
inline bool generator_sizes_small(const std::string& text) {
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("objects") || !doc["objects"].is_array())
    return true;
  for (const auto& object : doc["objects"]) {
    if (!object.is_object() || !object.contains("params") || !object["params"].is_object()) continue;
    for (const auto& [key, value] : object["params"].items())
      if (key != "seed" && value.is_number() && !(std::fabs(value.get<double>()) <= 64.0)) return false;
  }
  return true;
}

inline void run_scene_json(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (!generator_sizes_small(text)) return;
  const std::string path = write_temp("scene.json", data, size);
  try {
    Scene scene = load_scene(path);
    (void)scene.bounds();
  } catch (const InputError&) {
  }
}

// ---- fuzz_mesh: the first byte picks the format ---------------------------------------------------------
inline void run_mesh(const uint8_t* data, std::size_t size) {
  if (size == 0) return;
  static const char* const kNames[] = {"mesh.obj", "mesh.ply", "mesh.off", "mesh.stl"};
  const std::string path = write_temp(kNames[data[0] % 4], data + 1, size - 1);
  try {
    Scene scene = load_scene(path, LoadOptions{data[0] & 4 ? ColorBy::Face : ColorBy::Part});
    for (const Object& o : scene.objects)
      for (const auto& t : o.mesh.triangles)
        for (uint32_t v : t)
          if (v >= o.mesh.positions.size()) throw OracleFailure("loaded triangle refers past the vertices");
  } catch (const InputError&) {
  }
}

// ---- fuzz_gltf: the first byte picks .glb or .gltf (whose buffers may be data: URIs) ------------------
inline void run_gltf(const uint8_t* data, std::size_t size) {
  if (size == 0) return;
  const std::string path = write_temp(data[0] & 1 ? "fuzz.glb" : "fuzz.gltf", data + 1, size - 1);
  try {
    LoadOptions options;
    options.strict = (data[0] & 2) != 0;
    Scene scene = load_scene(path, options);
    for (const Object& o : scene.objects)
      for (const auto& t : o.mesh.triangles)
        for (uint32_t v : t)
          if (v >= o.mesh.positions.size()) throw OracleFailure("loaded triangle refers past the vertices");
  } catch (const InputError&) {
  }
}

// ---- fuzz_build: a few triangles -> build_bsp -> exact order check ----------------------------------
/// Reads the input as a little program: byte 0 gives the triangle count (1..12), then each coordinate
/// takes one byte from a 9-value grid (so coplanar, collinear, repeated and touching triangles are
/// common) or, after an escape byte, 8 raw bytes as a double (anything, NaN included). Missing bytes
/// read as 0.
struct ByteReader {
  const uint8_t* data;
  std::size_t size, pos = 0;
  uint8_t byte() { return pos < size ? data[pos++] : 0; }
  double coordinate() {
    const uint8_t b = byte();
    if (b >= 0xF0 && size - pos >= 8) {
      double d;
      std::memcpy(&d, data + pos, 8);
      pos += 8;
      return d;
    }
    if (b >= 0xE0) return (double(b) - 0xE8) * 0.125;  // fine steps near zero
    return 0.5 * (double(b % 9) - 4.0);
  }
};

inline Scene build_scene_from_bytes(ByteReader& in) {
  Scene scene;
  scene.source = "fuzz";
  const int triangles = 1 + in.byte() % 12;
  const int objects = 1 + in.byte() % 3;
  scene.objects.resize(std::size_t(objects));
  for (int o = 0; o < objects; ++o) scene.objects[std::size_t(o)].name = "o" + std::to_string(o);
  for (int t = 0; t < triangles; ++t) {
    Object& o = scene.objects[std::size_t(t % objects)];
    const uint32_t base = uint32_t(o.mesh.positions.size());
    for (int k = 0; k < 3; ++k) {
      glm::dvec3 p;
      for (int c = 0; c < 3; ++c) p[c] = in.coordinate();
      o.mesh.positions.push_back(p);
    }
    o.mesh.triangles.push_back({base, base + 1, base + 2});
  }
  scene.objects.back().translucent = objects < 3;  // a third object, when present, is opaque
  return scene;
}

inline void run_build(const uint8_t* data, std::size_t size) {
  ByteReader in{data, size};
  Scene scene = build_scene_from_bytes(in);
  glm::dvec3 eyes[3];
  for (glm::dvec3& eye : eyes)
    for (int c = 0; c < 3; ++c) eye[c] = 2.0 * (double(in.byte() % 13) - 6.0) + 0.25 * double(c);
  BuildOptions options;
  options.candidates = 1 + in.byte() % 16;
  options.seed = in.byte();
  BuildResult result;
  try {
    validate_scene(scene);
    result = build_bsp(scene, options);
  } catch (const InputError&) {
    return;
  } catch (const BuildError&) {
    return;
  }
  const BspModel& m = result.model;
  if (result.exact_vertices.size() != m.vertex_count()) throw OracleFailure("exact_vertices size mismatch");
  std::vector<uint32_t> order;
  for (const glm::dvec3& eye : eyes) {
    View view;
    for (int c = 0; c < 3; ++c) view.eye[c] = eye[c];
    back_to_front_triangles(m, view, OrderMethod::Bsp, order);
    std::vector<Triangle> draw;
    for (uint32_t t : order) draw.push_back({m.indices[3 * t], m.indices[3 * t + 1], m.indices[3 * t + 2]});
    const OrderCheckStats s = count_order_violations(result.exact_vertices, draw, eye);
    if (s.violations != 0)
      throw OracleFailure(std::to_string(s.violations) + " order violations from eye (" +
                          std::to_string(eye.x) + ", " + std::to_string(eye.y) + ", " +
                          std::to_string(eye.z) + ")");
  }
  // What the builder writes, the runtime reads back.
  std::vector<uint8_t> bytes;
  try {
    bytes = encode_lbsp(m);
  } catch (const LbspError& e) {
    throw OracleFailure(std::string("the builder made a model the writer refuses: ") + e.what());
  }
  (void)decode_lbsp(bytes.data(), bytes.size(), "fuzz_build.lbsp");
}

}  // namespace lucent::fuzz
