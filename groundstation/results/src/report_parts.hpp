#pragma once
// The pieces of DIR/report.md (not installed): reading the summary's values as text
// (report.cpp), the verdicts against the paper's claims (report_verdicts.cpp) and those about the
// reference's sharpest turn (report_turn.cpp).
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "plot_internal.hpp"

namespace skein::plots::report {

using nlohmann::json;

// j[key] is a number.
bool isNum(const json& j, const char* key);
// j[key] printed with `f`, or "-" when it is no number.
std::string num(const json& j, const char* key, const char* f = "%.1f");
// j[key] as an integer, or "-".
std::string integer(const json& j, const char* key);
// j[key] when it is a string, else `none`.
std::string str(const json& j, const char* key, const std::string& none = "-");
// The summary's "uavs" array (empty when it has none).
const json& uavsOf(const json& summary);
// "**PASS**" or "**FAIL**".
std::string verdict(bool pass);

// The "## Verdict against the paper" lines, one per claim.
void verdicts(std::ostringstream& os, const RunData& d, const PlotOptions& o);
// Those about the sharpest turn of the reference (roll saturates, errors grow then recover), or a
// note on the turn when the run is not a sharp-turn run; nothing without a turn.
void turnVerdicts(std::ostringstream& os, const RunData& d, const PlotOptions& o);

// "## Communication" (report_communication.cpp): plan ages, plans lost, prediction errors.
void communicationSection(std::ostringstream& os, const json& summary);

}  // namespace skein::plots::report
