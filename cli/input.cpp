// cli/input.cpp — INPUT arguments: scene files, bare meshes, generated scenes, .lbsp files.
#include "input.hpp"

#include <algorithm>
#include <cctype>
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

void reject_lbsp_input(const std::string& path, const std::string& command) {
  if (is_lbsp_path(path))
    throw CliError(kExitUsage, command + " takes a scene or mesh, not a .lbsp (" + path + ")");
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
  return load_scene(input, options);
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

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    if (end > start) out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

OrderMethod parse_method(const std::string& name) {
  try {
    return parse_order_method(name);
  } catch (const std::exception&) {
    throw CliError(kExitUsage, "unknown method '" + name + "' (use bsp, unsorted, object or triangle)");
  }
}

}  // namespace lucent::cli
