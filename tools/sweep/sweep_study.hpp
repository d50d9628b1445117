#pragma once
// skein-sweep with several --qos files: one sweep per communication model into DIR/<model>/, and
// the study beside them: DIR/study.json, DIR/study.csv, DIR/report.md and DIR/plots/degradation
// (how safety and formation degrade from model to model).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sweep.hpp"

namespace skein::sweep {

struct StudyEntry {
  std::string model;     // the --qos file's stem
  std::string qos_path;
  nlohmann::json totals;  // its sweep.json
  int exit_code = 0;
};

nlohmann::json studyJson(const SweepSettings& s, const std::vector<StudyEntry>& entries);
std::string studyCsv(const std::vector<StudyEntry>& entries);
std::string studyMarkdown(const SweepSettings& s, const std::vector<StudyEntry>& entries,
                          const std::vector<std::string>& figures, const std::vector<std::string>& notes);
// DIR/plots/degradation.{png,svg}: per model, the unsafe and formed shares, the worst separation
// and the steady formation error. Returns the PNGs drawn (relative to DIR).
std::vector<std::string> drawStudyFigure(const std::filesystem::path& dir, const SweepSettings& s,
                                         const std::vector<StudyEntry>& entries, const std::string& gnuplot,
                                         std::vector<std::string>& failures);

}  // namespace skein::sweep
