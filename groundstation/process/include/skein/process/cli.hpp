#pragma once
// Command-line parsing of the programs whose exit code for a bad command line is 2 (bad input),
// like that of a bad scenario.
#include <CLI/CLI.hpp>

#include <optional>

#include "skein/protocol/exit_codes.hpp"

namespace skein {

// Parses argv into `app`. Returns the exit code when the program is to stop: 0 after --help
// (printed), 2 after a bad command line (CLI11's message printed); std::nullopt to go on.
inline std::optional<int> parseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success) ? rc : kExitBadInput;
  }
  return std::nullopt;
}

}  // namespace skein
