// cli/output_file.hpp — the CLI's outputs, written through lucent::AtomicFile (lucent/atomic_file.hpp):
// a failed or killed command leaves the previous output or none, never a partial file. Here the
// AtomicFileError of the runtime becomes CliError(kExitIo) with the message "cannot write PATH: REASON".
#pragma once

#include <cstddef>
#include <string>

#include "lucent/atomic_file.hpp"

namespace lucent::cli {

/// CliError(kExitIo) "cannot write PATH: REASON" for an output that could not be written.
[[noreturn]] void throw_output_error(const AtomicFileError& error);

/// Fails early (CliError kExitIo) when `path` cannot be created: its folder is missing or not a folder,
/// or the path names a folder. Commands call it before expensive work.
void check_output_path(const std::string& path);

/// Writes `bytes` to `path` atomically. Throws CliError(kExitIo).
void write_file_atomically(const std::string& path, const void* bytes, std::size_t size);

}  // namespace lucent::cli
