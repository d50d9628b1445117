#include "skein/results/run_output.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "skein/results/run_files.hpp"

namespace skein {

namespace {
double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

nlohmann::json writeSummary(const std::filesystem::path& dir, const Scenario& scenario,
                            const std::vector<StepRecord>& records, const RunInfo& info,
                            const nlohmann::json& extra) {
  nlohmann::json summary = buildSummary(scenario, records, info);
  for (const auto& [key, value] : extra.items()) summary[key] = value;
  writeFileAtomically(dir / "summary.json", summary.dump(2) + "\n");
  return summary;
}

nlohmann::json readJsonFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return j.is_discarded() ? nlohmann::json(nullptr) : j;
}

ProgressLine::ProgressLine(const char* label, bool quiet, const char* unit)
    : label_(label), quiet_(quiet), unit_(unit), start_s_(nowSeconds()) {}

void ProgressLine::update(std::int64_t done, std::int64_t total, const std::string& note) {
  if (quiet_) return;
  const double now = nowSeconds();
  // Only runs that last long enough get a progress line (no flicker on fast runs).
  if (now - start_s_ < 1.0 && done < total) return;
  if (last_print_s_ >= 0 && now - last_print_s_ < 0.5 && done < total) return;
  last_print_s_ = now;
  printed_ = true;
  const int pct = total > 0 ? static_cast<int>(100 * done / total) : 100;
  std::fprintf(stderr, "\r%s: %s %lld/%lld (%3d%%) %.1f s%s%s", label_, unit_,
               static_cast<long long>(done), static_cast<long long>(total), pct, now - start_s_,
               note.empty() ? "" : ", ", note.c_str());
  std::fflush(stderr);
}

void ProgressLine::finish() {
  if (printed_ && !quiet_) std::fprintf(stderr, "\n");
}

}  // namespace skein
