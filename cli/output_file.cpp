// cli/output_file.cpp — lucent::AtomicFile with the CLI's error type.
#include "output_file.hpp"

#include "commands.hpp"

namespace lucent::cli {

void throw_output_error(const AtomicFileError& error) {
  throw CliError(kExitIo, "cannot write " + error.path() + ": " + error.reason());
}

void check_output_path(const std::string& path) {
  try {
    lucent::check_output_path(path);
  } catch (const AtomicFileError& e) {
    throw_output_error(e);
  }
}

void write_file_atomically(const std::string& path, const void* bytes, std::size_t size) {
  try {
    lucent::write_file_atomically(path, bytes, size);
  } catch (const AtomicFileError& e) {
    throw_output_error(e);
  }
}

}  // namespace lucent::cli
