// cli/options.hpp — the command line of `lucent`: every option of every command, parsed in one place.
//
// options.cpp declares each option once (the groups that several commands share, one function each),
// binds it to the argument structs of commands.hpp and checks it with CLI11 validators, so a command
// receives its arguments converted and never parses option text itself. CLI11 is included by
// options.cpp only (it is slow to compile).
#pragma once

#include <optional>

#include "commands.hpp"

namespace lucent::cli {

/// The command that argv asks for, its arguments filled in. Returns nothing when the command line only
/// asked for --help or --version, which have then been printed. Throws CliError(kExitUsage) for a bad
/// command line; the message ends with where to find help, "(see lucent --help)".
std::optional<Command> parse_command_line(int argc, char** argv);

}  // namespace lucent::cli
