#pragma once
// What the integration tests of the distributed system share (test_dds_*.cpp): the DdsRun fixture
// (its own output folder, the programs' command lines, a run to completion), log.csv comparison
// with skein-sim's, and the scenarios the tests write. Every test has its own DDS domain, checks
// outcomes from summary.json / log.csv / run_status.json (never from log text, never timings),
// and kills every process it started, whatever happens (process.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "process.hpp"
#include "skein/eval/log_columns.hpp"
#include "skein/results/run_output.hpp"

namespace skein::test {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using skein::readJsonFile;

// SKEIN_TEST_BIN_DIR runs the tests against other builds of the programs (e.g. an older one).
inline const std::string kBin = std::getenv("SKEIN_TEST_BIN_DIR") ? std::getenv("SKEIN_TEST_BIN_DIR") : SKEIN_BIN_DIR;
inline const std::string kSource = SKEIN_SOURCE_DIR;
inline std::string bin(const char* name) { return kBin + "/" + name; }
inline std::string source(const std::string& rel) { return kSource + "/" + rel; }
inline const std::string kArrow = source("deploy/scenarios/paper_arrow.yaml");
inline std::string qos(const char* name) { return source(std::string("deploy/qos/") + name + ".xml"); }

using Row = std::map<std::string, std::string>;
using Log = std::map<std::pair<long, int>, Row>;  // (step, id) -> columns
using skein::LogColumn;
using skein::columnName;

inline const std::string& cell(const Row& row, LogColumn c) { return row.at(columnName(c)); }

inline Log readLog(const fs::path& path) {
  std::ifstream in(path);
  Log out;
  std::string line;
  if (!std::getline(in, line)) return out;
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string col;
    while (std::getline(ss, col, ',')) header.push_back(col);
  }
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string text;
    while (std::getline(ss, text, ',')) cells.push_back(text);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    Row row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    out[{std::stol(cell(row, LogColumn::kStep)), std::stoi(cell(row, LogColumn::kId))}] = row;
  }
  return out;
}

// Lines of a file (log.csv: its header and rows); 0 if it is not there.
inline std::size_t lineCount(const fs::path& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n;
}

// Waits until `path` has `n` lines (a run under way: kill it mid-run); false after `limit`.
inline bool waitForLineCount(const fs::path& path, std::size_t n,
                             std::chrono::seconds limit = std::chrono::seconds(90)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (lineCount(path) >= n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// Largest |dx|, |dy| between two logs over the same (step, id) rows.
inline double maxPositionDifference(const Log& a, const Log& b) {
  double worst = 0;
  for (const auto& [key, row] : a) {
    const auto it = b.find(key);
    if (it == b.end()) return INFINITY;
    auto d = [&](LogColumn c) {
      return std::abs(std::stod(cell(row, c)) - std::stod(cell(it->second, c)));
    };
    worst = std::max({worst, d(LogColumn::kX), d(LogColumn::kY)});
  }
  return a.size() == b.size() ? worst : INFINITY;
}

// Rows whose state or command differ in any bit between two logs (log.csv writes doubles
// round-trip exact, so equal text is equal bits); every row of a must be in b.
inline int bitwiseDifferences(const Log& a, const Log& b) {
  int diff = a.size() == b.size() ? 0 : 1;
  for (const auto& [key, row] : a) {
    const auto it = b.find(key);
    if (it == b.end()) return diff + 1;
    using C = LogColumn;
    for (const LogColumn c : {C::kX, C::kY, C::kHeading, C::kSpeed, C::kRoll, C::kCmdSpeed,
                              C::kCmdRoll, C::kDistanceError, C::kSafetyRows, C::kSafetyFallback})
      if (cell(row, c) != cell(it->second, c)) {
        ++diff;
        break;
      }
  }
  return diff;
}

// paper_arrow with controller.avoidance: paper (the paper's method).
inline std::string paperModeArrow() {
  std::ifstream in(kArrow);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string key = "avoidance: safe";
  const auto at = text.find(key);
  if (at != std::string::npos) text.replace(at, key.size(), "avoidance: paper");
  return text;
}

// Four UAVs that start inside each other's protection zones (2 d_D = 400 m), each pair abreast
// with its slots swapped, so that they cross to reach them: their plans matter (safe mode's
// separating planes), and nobody collides.
// Two formations (groups) of two UAVs head on, their slots 100 m apart as they pass at t = 40 s:
// group 1's agents fly a reference the ticks do not carry (the mission's group_references).
inline std::string headOnGroupsScenario() {
  return "name: head_on_groups\nduration_s: 60\ndt_s: 0.5\nhorizon: 5\nseed: 3\n"
         "reference: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150}\n"
         "groups:\n"
         "  - reference: {x_m: 12000, y_m: 100, heading_deg: 270, speed_mps: 150}\n"
         "uavs:\n"
         "  - {id: 1, offset_m: [-250, 0], initial: {x_m: 0, y_m: 250, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n"
         "  - {id: 2, offset_m: [250, 0], initial: {x_m: 0, y_m: -250, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n"
         "  - {id: 3, group: 1, offset_m: [-250, 0],\n"
         "     initial: {x_m: 12000, y_m: -150, heading_deg: 270, speed_mps: 150, roll_deg: 0}}\n"
         "  - {id: 4, group: 1, offset_m: [250, 0],\n"
         "     initial: {x_m: 12000, y_m: 350, heading_deg: 270, speed_mps: 150, roll_deg: 0}}\n";
}

inline std::string interactingScenario() {
  return "name: interacting\nduration_s: 60\ndt_s: 0.5\nhorizon: 5\nseed: 3\n"
         "reference: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150}\n"
         "uavs:\n"
         "  - {id: 1, offset_m: [300, 0], initial: {x_m: -1000, y_m: 100, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n"
         "  - {id: 2, offset_m: [-300, 0], initial: {x_m: -1000, y_m: -150, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n"
         "  - {id: 3, offset_m: [300, -600], initial: {x_m: -1300, y_m: 150, heading_deg: 80, speed_mps: 160, roll_deg: 0}}\n"
         "  - {id: 4, offset_m: [-300, -600], initial: {x_m: -1300, y_m: -120, heading_deg: 100, speed_mps: 160, roll_deg: 0}}\n";
}

// n UAVs abreast, already in their slots, 500 m apart.
inline std::string manyUavScenario(int n, double duration_s) {
  std::ostringstream os;
  os << "name: many\nduration_s: " << duration_s << "\ndt_s: 0.5\nhorizon: 5\n"
     << "reference: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150}\nuavs:\n";
  for (int i = 0; i < n; ++i) {
    const double right = 500.0 * (i - (n - 1) / 2.0);
    os << "  - {id: " << i + 1 << ", offset_m: [" << right << ", 0], initial: {x_m: 0, y_m: " << -right
       << ", heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n";
  }
  return os.str();
}

class DdsRun : public ::testing::Test {
 public:
  // paper_arrow for longer (default 4000 s: 8000 lockstep steps, several seconds): long enough
  // to act mid-run.
  std::string longArrow(const std::string& duration_s = "4000") {
    std::ifstream in(kArrow);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto pos = text.find("duration_s: 200");
    EXPECT_NE(pos, std::string::npos);
    if (pos != std::string::npos) text.replace(pos, 15, "duration_s: " + duration_s);
    return write("long.yaml", text).string();
  }

 protected:
  fs::path dir;

  void SetUp() override {
    ::prctl(PR_SET_CHILD_SUBREAPER, 1);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::temp_directory_path() /
          ("skein_dds_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    // Every process a test started is gone at its end (children are RAII-killed before this).
    const int left = skein::test::sweepOrphans();
    EXPECT_EQ(left, 0) << "processes were left behind";
    if (!HasFailure()) fs::remove_all(dir);
    else std::fprintf(stderr, "kept %s for inspection\n", dir.c_str());
  }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir / name;
    std::ofstream(p) << text;
    return p;
  }
  std::string log(const std::string& name) const { return (dir / (name + ".log")).string(); }

  std::vector<std::string> ground(int domain, const std::string& out, std::vector<std::string> extra,
                                  const std::string& scenario = kArrow) {
    std::vector<std::string> a = {bin("skein-ground"), "--scenario", scenario, "--out", (dir / out).string(),
                                  "--domain", std::to_string(domain)};
    if (std::find(extra.begin(), extra.end(), "--plots") == extra.end()) a.push_back("--no-plots");
    extra.erase(std::remove(extra.begin(), extra.end(), "--plots"), extra.end());
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  std::vector<std::string> agent(int domain, int id, std::vector<std::string> extra = {}, bool quiet = true) {
    std::vector<std::string> a = {bin("skein-agent"), "--id", std::to_string(id), "--domain",
                                  std::to_string(domain)};
    if (quiet) a.push_back("--quiet");
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  static std::string agentLogs(const std::vector<const Process*>& ps) {
    std::string out;
    for (const Process* p : ps) out += "\n--- agent log:\n" + p->output();
    return out;
  }
  // Waits until every process's log holds `text` (a loaded machine may take seconds to start a
  // run: no fixed sleep before acting mid-run). False after `limit`.
  static bool waitForLogs(const std::vector<const Process*>& ps, const std::string& text,
                          std::chrono::seconds limit = 90s) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    for (const Process* p : ps)
      while (p->output().find(text) == std::string::npos) {
        if (std::chrono::steady_clock::now() >= deadline) return false;
        std::this_thread::sleep_for(50ms);
      }
    return true;
  }
  // Runs to completion; a run still going after `limit` (below ctest's TIMEOUT, so that this
  // says why) fails the test with the stacks of the process and its children when gdb is there.
  // skein-sim and a spawned lockstep DDS run of `scenario` on `domain` (paper_delay, delay seed
  // 5), into dir/sim and dir/dds: whether both exited 0.
  ::testing::AssertionResult simAndGroundOf(const std::string& scenario, int domain,
                                            const char* model = "paper_delay") {
    const int sim = run({bin("skein-sim"), "--scenario", scenario, "--qos", qos(model), "--delay-seed",
                         "5", "--out", (dir / "sim").string(), "--quiet", "--no-plots"},
                        "sim");
    if (sim != 0) return ::testing::AssertionFailure() << "skein-sim exited " << sim;
    const int g = run(ground(domain, "dds", {"--spawn", "--quiet", "--qos", qos(model), "--delay-seed", "5"},
                             scenario),
                      "ground");
    if (g != 0) return ::testing::AssertionFailure() << "skein-ground exited " << g;
    return ::testing::AssertionSuccess();
  }
  int run(const std::vector<std::string>& argv, const std::string& name, std::chrono::seconds limit = 150s) {
    Process p(argv, log(name));
    const auto code = p.wait(limit);
    if (!code && fs::exists("/usr/bin/gdb")) {
      std::vector<pid_t> pids = skein::test::childrenOf(p.pid());
      pids.insert(pids.begin(), p.pid());
      std::fprintf(stderr, "%s did not finish in %lld s; stacks of it and its children (gdb):\n", name.c_str(),
                   static_cast<long long>(limit.count()));
      for (std::size_t i = 0; i < pids.size() && i < 8; ++i) {  // the first few: within ctest's limit
        const std::string file = log(name + "_stacks_" + std::to_string(pids[i]));
        skein::process::SpawnOptions to_file;
        to_file.output_file = file;
        skein::process::Child gdb = skein::process::spawn(
            {"/usr/bin/gdb", "-p", std::to_string(pids[i]), "-batch", "-ex", "thread apply all bt 20"}, to_file);
        const auto done = gdb.waitFor(15s);
        const int rc = (done ? *done : gdb.terminate(2s)).code();
        std::ifstream in(file);
        std::string stacks, line;
        while (std::getline(in, line))
          if (line.rfind("#", 0) == 0 || line.rfind("Thread", 0) == 0) stacks += line + "\n";
        std::fprintf(stderr, "--- pid %d (gdb exit %d)\n%s", pids[i], rc, stacks.substr(0, 12000).c_str());
      }
    }
    EXPECT_TRUE(code.has_value()) << name << " did not finish:\n" << p.output();
    if (code && *code != 0) std::fprintf(stderr, "%s exited %d:\n%s\n", name.c_str(), *code, p.output().c_str());
    return code.value_or(-1);
  }
  std::string output(const std::string& name) const {
    std::ifstream in(log(name));
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
};

inline void expectExact(const nlohmann::json& status) {
  ASSERT_TRUE(status.is_object());
  for (const auto& [id, a] : status["agents"].items()) {
    EXPECT_EQ(a["missing_plans"], 0) << "UAV " << id << " flew without a neighbour's plan";
    EXPECT_EQ(a["local_references"], 0) << "UAV " << id;
    EXPECT_EQ(a["invalid_samples"], 0) << "UAV " << id;
  }
}

}  // namespace skein::test
