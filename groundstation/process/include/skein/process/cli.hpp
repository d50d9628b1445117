#pragma once
// Command-line parsing of every program: exit code 2 for a bad command line (bad input), like
// that of a bad scenario, and numeric options held to what their type means.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>

#include "skein/protocol/exit_codes.hpp"

namespace skein {

namespace cli_detail {
// What is wrong with `text` given to a numeric option of CLI11 type `type` ("FLOAT", "UINT",
// "INT", with any checks appended), or "". CLI11 reads "nan" and "inf" into a double, which
// every range check then lets through (NaN compares false), and "-1" into an unsigned as 2^64-1.
inline std::string numberProblem(const std::string& type, const std::string& text) {
  const auto is = [&](const char* t) { return type.rfind(t, 0) == 0; };
  if (!is("FLOAT") && !is("UINT") && !is("INT")) return {};
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() && !std::isfinite(v)) return "expected a finite number";
  if (is("UINT") && text.find('-') != std::string::npos) return "expected a number >= 0";
  return {};
}
}  // namespace cli_detail

// Parses argv into `app`. Returns the exit code when the program is to stop: 0 after --help
// (printed), 2 after a bad command line (CLI11's message, or which value of which option is not a
// finite number or is negative for an unsigned one); std::nullopt to go on.
inline std::optional<int> parseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success) ? rc : kExitBadInput;
  }
  for (const CLI::Option* o : app.get_options()) {
    for (const std::string& value : o->results()) {
      const std::string why = cli_detail::numberProblem(o->get_type_name(), value);
      if (why.empty()) continue;
      std::fprintf(stderr, "%s %s: %s\nRun with --help for more information.\n", o->get_name().c_str(),
                   value.c_str(), why.c_str());
      return kExitBadInput;
    }
  }
  return std::nullopt;
}

}  // namespace skein
