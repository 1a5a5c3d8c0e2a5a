// cli/main.cpp — the `lucent` command line: parses the arguments (options.cpp), runs the command, and
// maps every error to one line `lucent: <message>` on stderr and an exit code (1 usage, 2 input, 3 build
// or render, 4 output, 5 `check --expect-zero` found violations).
#include <cstdio>
#include <exception>
#include <new>
#include <optional>
#include <string>
#include <variant>

#include "commands.hpp"
#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/render.hpp"
#include "lucent/runtime.hpp"
#include "options.hpp"

namespace {

using namespace lucent::cli;

int fail(int code, std::string message) {
  for (char& ch : message)
    if (ch == '\n' || ch == '\r') ch = ' ';
  std::fflush(stdout);
  std::fprintf(stderr, "lucent: %s\n", message.c_str());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::optional<Command> command = parse_command_line(argc, argv);
    if (!command) return kExitOk;  // --help or --version, printed
    return std::visit([](const auto& c) { return run(c); }, *command);
  } catch (const CliError& e) {
    return fail(e.code(), e.what());
  } catch (const lucent::InputError& e) {
    return fail(kExitInput, e.what());
  } catch (const lucent::LbspError& e) {
    return fail(kExitInput, e.what());
  } catch (const lucent::BuildError& e) {
    return fail(kExitBuild, e.what());
  } catch (const lucent::RenderError& e) {
    return fail(kExitBuild, e.what());
  } catch (const std::bad_alloc&) {
    return fail(kExitBuild, "out of memory");
  } catch (const std::exception& e) {
    return fail(kExitBuild, e.what());
  }
}
