// cli/input.cpp — INPUT arguments: scene files, bare meshes, generated scenes, .lbsp files.
#include "input.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "commands.hpp"

namespace lucent::cli {

namespace fs = std::filesystem;

bool is_lbsp_path(const std::string& path) {
  if (path.size() < 5) return false;
  std::string ext = path.substr(path.size() - 5);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".lbsp";
}

namespace {
void require_file(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw CliError(kExitInput, path + ": no such file");
  if (fs::is_directory(path, ec)) throw CliError(kExitInput, path + ": is a folder, not a file");
}
}  // namespace

Scene load_input_scene(const std::string& input, const LoadOptions& options) {
  if (input.rfind("gen:", 0) == 0) {
    std::string rest = input.substr(4);
    std::size_t colon = rest.find(':');
    std::string name = rest.substr(0, colon);
    std::string params = colon == std::string::npos ? "{}" : rest.substr(colon + 1);
    return generate_scene(name, params);
  }
  require_file(input);
  Scene scene = load_scene(input, options);
  for (const std::string& w : scene.warnings) std::fprintf(stderr, "lucent: warning: %s\n", w.c_str());
  return scene;
}

void set_object_settings(const Scene& scene, RenderSettings& settings) {
  settings.alpha_cutoff.clear();
  settings.cull_back_objects.clear();
  settings.texture_wrap.clear();
  for (const Object& o : scene.objects) {
    settings.alpha_cutoff.push_back(o.material.alpha_cutoff);
    settings.cull_back_objects.push_back(o.material.double_sided ? 0 : 1);
    settings.texture_wrap.push_back({o.material.wrap_s, o.material.wrap_t});
  }
}

BspModel read_model(const std::string& path) {
  require_file(path);
  return read_lbsp(path);
}

int lbsp_version(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char head[8] = {};
  if (!in.read(reinterpret_cast<char*>(head), sizeof head) || std::memcmp(head, "LBSP", 4) != 0) return -1;
  return int(uint32_t(head[4]) | uint32_t(head[5]) << 8 | uint32_t(head[6]) << 16 | uint32_t(head[7]) << 24);
}

}  // namespace lucent::cli
