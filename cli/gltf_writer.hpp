// cli/gltf_writer.hpp — `lucent export FILE.lbsp -o split.glb`: the split model as glTF 2.0.
#pragma once

#include <string>

#include "lucent/runtime.hpp"

namespace lucent::cli {

/// Writes `model` as glTF 2.0: binary for .glb, JSON with the buffer embedded for .gltf (see
/// gltf_writer.cpp for the layout). Written atomically; throws CliError(kExitIo).
void write_gltf(const BspModel& model, const std::string& path);

}  // namespace lucent::cli
