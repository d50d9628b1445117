// The distributed system as users run it: skein-ground and skein-agent processes over Fast DDS on
// loopback. Every test has its own DDS domain and output folder, checks outcomes from
// summary.json / log.csv / run_status.json (never from log text, never timings), and kills every
// process it started, whatever happens (process.hpp). Log lines only tell a test when a run is
// under way (the "ready" lines), so that it acts mid-run without a fixed sleep.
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
#include "skein/log_columns.hpp"
#include "skein/run_output.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using skein::readJsonFile;
using skein::test::Process;

namespace {

const std::string kBin = SKEIN_BIN_DIR;
const std::string kSource = SKEIN_SOURCE_DIR;
std::string bin(const char* name) { return kBin + "/" + name; }
std::string source(const std::string& rel) { return kSource + "/" + rel; }
const std::string kArrow = source("deploy/scenarios/paper_arrow.yaml");
std::string qos(const char* name) { return source(std::string("deploy/qos/") + name + ".xml"); }

using Row = std::map<std::string, std::string>;
using Log = std::map<std::pair<long, int>, Row>;  // (step, id) -> columns
using skein::LogColumn;
using skein::columnName;

const std::string& cell(const Row& row, LogColumn c) { return row.at(columnName(c)); }

Log readLog(const fs::path& path) {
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

// Largest |dx|, |dy| between two logs over the same (step, id) rows.
double maxPositionDifference(const Log& a, const Log& b) {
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
int bitwiseDifferences(const Log& a, const Log& b) {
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
std::string paperModeArrow() {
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
std::string interactingScenario() {
  return "name: interacting\nduration_s: 60\ndt_s: 0.5\nhorizon: 5\nseed: 3\n"
         "reference: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150}\n"
         "uavs:\n"
         "  - {id: 1, offset_m: [300, 0], initial: {x_m: -1000, y_m: 100, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n"
         "  - {id: 2, offset_m: [-300, 0], initial: {x_m: -1000, y_m: -150, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n"
         "  - {id: 3, offset_m: [300, -600], initial: {x_m: -1300, y_m: 150, heading_deg: 80, speed_mps: 160, roll_deg: 0}}\n"
         "  - {id: 4, offset_m: [-300, -600], initial: {x_m: -1300, y_m: -120, heading_deg: 100, speed_mps: 160, roll_deg: 0}}\n";
}

// n UAVs abreast, already in their slots, 500 m apart.
std::string manyUavScenario(int n, double duration_s) {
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

void expectExact(const nlohmann::json& status) {
  ASSERT_TRUE(status.is_object());
  for (const auto& [id, a] : status["agents"].items()) {
    EXPECT_EQ(a["missing_plans"], 0) << "UAV " << id << " flew without a neighbour's plan";
    EXPECT_EQ(a["local_references"], 0) << "UAV " << id;
    EXPECT_EQ(a["invalid_samples"], 0) << "UAV " << id;
  }
}

}  // namespace

// (a) The demo command (deploy/demo.sh): lockstep, paper_delay, fixed seed, vs skein-sim with the
// same profile and seed: every UAV's x and y at every step within 1e-6 m. Plans relayed in the
// ticks (the lockstep default).
TEST_F(DdsRun, LockstepPaperArrowMatchesSkeinSim) {
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", kArrow, "--qos", qos("paper_delay"), "--delay-seed", "7",
                 "--out", (dir / "sim").string(), "--quiet", "--no-plots"},
                "sim"),
            0);
  ASSERT_EQ(run(ground(11, "dds", {"--spawn", "--clock", "lockstep", "--qos", qos("paper_delay"),
                                   "--delay-seed", "7", "--plots"}),
                "ground"),
            0);
  EXPECT_EQ(readJsonFile(dir / "dds/run_status.json")["plan_exchange"], "relayed");
  const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / "dds/log.csv");
  ASSERT_EQ(sim.size(), 2000u);
  ASSERT_EQ(dds.size(), sim.size());
  EXPECT_LE(maxPositionDifference(sim, dds), 1e-6);
  EXPECT_EQ(bitwiseDifferences(sim, dds), 0) << "safe mode, lockstep: bit for bit skein-sim's run";
  for (const auto& [key, row] : sim)  // the same delay draws: the same plan ages
    ASSERT_EQ(cell(row, LogColumn::kPlanAgeSteps), cell(dds.at(key), LogColumn::kPlanAgeSteps))
        << key.first << "/" << key.second;
  const auto summary = readJsonFile(dir / "dds/summary.json");
  EXPECT_EQ(summary["mode"], "dds");
  EXPECT_EQ(summary["clock"], "lockstep");
  EXPECT_EQ(summary["qos_profile"], "paper_delay");
  EXPECT_EQ(readJsonFile(dir / "sim/summary.json")["qos_profile"], "paper_delay");
  EXPECT_EQ(summary["steps"], 400);
  const auto status = readJsonFile(dir / "dds/run_status.json");
  EXPECT_EQ(status["completed"], true);
  expectExact(status);
  // The run's timings are recorded (their values are not checked: no timing in tests): a step
  // latency per step, and the plan delivery latencies the five agents measured (each gets 4
  // plans a step, at most 8000 in all; an agent's last status may be a heartbeat of before its
  // last steps).
  const auto& t = status["timings"];
  EXPECT_GT(t["startup_s"].get<double>(), 0);
  EXPECT_GT(t["steps_wall_s"].get<double>(), 0);
  EXPECT_GT(t["step_latency_us"]["p50"].get<double>(), 0);
  EXPECT_GE(t["step_latency_us"]["p99"].get<double>(), t["step_latency_us"]["p50"].get<double>());
  EXPECT_EQ(t["delivery_latency_us"]["agents"], 5);
  EXPECT_GT(t["delivery_latency_us"]["samples"].get<long>(), 0);
  EXPECT_LE(t["delivery_latency_us"]["samples"].get<long>(), 5 * 4 * 400);
  EXPECT_GE(t["delivery_latency_us"]["p99"].get<double>(), t["delivery_latency_us"]["p50"].get<double>());
  EXPECT_EQ(summary["dds"]["step_latency_us"], t["step_latency_us"]);
  EXPECT_EQ(summary["dds"]["plan_exchange"], "relayed");
  // The harness prints the result table (stdout) and makes the run's figures and report.
  EXPECT_NE(output("ground").find("min separation"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "dds/report.md"));
}

// Paper mode (controller.avoidance: paper) in lockstep: bit for bit skein-sim's run too.
TEST_F(DdsRun, LockstepPaperModeMatchesSkeinSimBitwise) {
  const auto scenario = write("paper_mode.yaml", paperModeArrow()).string();
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", scenario, "--qos", qos("paper_delay"), "--delay-seed", "7",
                 "--out", (dir / "sim").string(), "--no-plots"},
                "sim"),
            0);
  ASSERT_NE(output("sim").find("avoidance paper"), std::string::npos) << output("sim");
  ASSERT_EQ(run(ground(33, "dds", {"--spawn", "--quiet", "--qos", qos("paper_delay"), "--delay-seed", "7"},
                       scenario),
                "ground"),
            0);
  const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / "dds/log.csv");
  ASSERT_EQ(sim.size(), 2000u);
  EXPECT_EQ(bitwiseDifferences(sim, dds), 0);
  expectExact(readJsonFile(dir / "dds/run_status.json"));
}

// The same with every plan sent directly from agent to agent (skein_plan): the same run.
TEST_F(DdsRun, LockstepDirectPlansMatchSkeinSim) {
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", kArrow, "--qos", qos("paper_delay"), "--delay-seed", "7",
                 "--out", (dir / "sim").string(), "--quiet", "--no-plots"},
                "sim"),
            0);
  ASSERT_EQ(run(ground(31, "dds", {"--spawn", "--quiet", "--qos", qos("paper_delay"), "--delay-seed", "7",
                                   "--plan-exchange", "direct"}),
                "ground"),
            0);
  const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / "dds/log.csv");
  ASSERT_EQ(dds.size(), sim.size());
  EXPECT_LE(maxPositionDifference(sim, dds), 1e-6);
  for (const auto& [key, row] : sim)
    ASSERT_EQ(cell(row, LogColumn::kPlanAgeSteps), cell(dds.at(key), LogColumn::kPlanAgeSteps))
        << key.first << "/" << key.second;
  const auto status = readJsonFile(dir / "dds/run_status.json");
  EXPECT_EQ(status["plan_exchange"], "direct");
  expectExact(status);
  EXPECT_EQ(status["timings"]["delivery_latency_us"]["agents"], 5);
}

// (a') Where the neighbours' plans change the trajectories (so that a wrong plan, delay or drop
// would show): lossy profile (delay and drops), fixed seed; plans relayed and direct.
TEST_F(DdsRun, LockstepInteractingUavsMatchSkeinSim) {
  const auto scenario = write("interacting.yaml", interactingScenario()).string();
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", scenario, "--qos", qos("lossy"), "--delay-seed", "11", "--out",
                 (dir / "sim").string(), "--quiet", "--no-plots"},
                "sim"),
            0);
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", scenario, "--qos", qos("ideal"), "--out",
                 (dir / "sim_ideal").string(), "--quiet", "--no-plots"},
                "sim_ideal"),
            0);
  // The test has teeth: the communication model moves these UAVs by more than a metre.
  EXPECT_GT(maxPositionDifference(readLog(dir / "sim/log.csv"), readLog(dir / "sim_ideal/log.csv")), 1.0);
  for (const std::string exchange : {"relayed", "direct"}) {
    SCOPED_TRACE(exchange);
    const std::string out = "dds_" + exchange;
    ASSERT_EQ(run(ground(12, out, {"--spawn", "--qos", qos("lossy"), "--delay-seed", "11", "--quiet",
                                   "--plan-exchange", exchange},
                         scenario),
                  "ground_" + exchange),
              0);
    const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / out / "log.csv");
    ASSERT_EQ(sim.size(), 4u * 120u);
    EXPECT_LE(maxPositionDifference(sim, dds), 1e-6);
    const auto summary = readJsonFile(dir / out / "summary.json");
    int avoiding = 0;
    for (const auto& u : summary["uavs"]) avoiding += u["avoidance_steps"].get<int>();
    EXPECT_GT(avoiding, 0);
    EXPECT_EQ(summary["collisions"], 0);
    const auto status = readJsonFile(dir / out / "run_status.json");
    EXPECT_EQ(status["plan_exchange"], exchange);
    expectExact(status);
    long dropped = 0;
    for (const auto& [id, a] : status["agents"].items()) dropped += a["dropped_plans"].get<long>();
    EXPECT_GT(dropped, 0) << "lossy.xml drops plans";
  }
}

// Lockstep slower than real time: one agent is stopped (SIGSTOP) for 4 s mid-run, longer than the
// plans' 3 s lifespan (direct plans: those have one). Nothing expires silently: the run is still
// the simulator's, step by step.
TEST_F(DdsRun, LockstepSurvivesAPauseLongerThanThePlanLifespan) {
  const auto scenario = longArrow("1000");  // 2000 steps
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", scenario, "--qos", qos("paper_delay"), "--out",
                 (dir / "sim").string(), "--quiet", "--no-plots"},
                "sim"),
            0);
  std::vector<std::unique_ptr<Process>> agents;
  for (int id = 1; id <= 5; ++id)
    agents.push_back(std::make_unique<Process>(agent(30, id, {"--qos", qos("paper_delay")}),
                                               log("agent" + std::to_string(id))));
  Process g(ground(30, "dds", {"--quiet", "--qos", qos("paper_delay"), "--plan-exchange", "direct", "--plan-timeout-s", "60",
                               "--heartbeat-timeout-s", "60", "--step-timeout-s", "60"},
                   scenario),
            log("ground"));
  std::this_thread::sleep_for(2s);
  agents[2]->signal(SIGSTOP);
  std::this_thread::sleep_for(4s);
  agents[2]->signal(SIGCONT);
  ASSERT_EQ(g.wait(120s), std::optional<int>(0)) << g.output();
  for (auto& a : agents) EXPECT_EQ(a->wait(30s), std::optional<int>(0)) << a->output();
  EXPECT_LE(maxPositionDifference(readLog(dir / "sim/log.csv"), readLog(dir / "dds/log.csv")), 1e-6);
  expectExact(readJsonFile(dir / "dds/run_status.json"));
}

// (b) Swapping the QoS file is the only change: fixed2 -> every plan used is 3 steps old.
TEST_F(DdsRun, Fixed2ProfileUsesPlansExactlyThreeStepsOld) {
  ASSERT_EQ(run(ground(13, "out", {"--spawn", "--qos", qos("fixed2"), "--quiet"}), "ground"), 0);
  const auto s = readJsonFile(dir / "out/summary.json");
  EXPECT_EQ(s["qos_profile"], "fixed2");
  for (const auto& u : s["uavs"]) {
    SCOPED_TRACE("UAV " + std::to_string(u["id"].get<int>()));
    ASSERT_EQ(u["plan_age_steps"].size(), 1u) << u["plan_age_steps"].dump();
    EXPECT_TRUE(u["plan_age_steps"].contains("3")) << u["plan_age_steps"].dump();
  }
}

TEST_F(DdsRun, IdealProfileUsesPlansExactlyOneStepOld) {
  ASSERT_EQ(run(ground(14, "out", {"--spawn", "--qos", qos("ideal"), "--quiet"}), "ground"), 0);
  const auto s = readJsonFile(dir / "out/summary.json");
  EXPECT_EQ(s["qos_profile"], "ideal");
  for (const auto& u : s["uavs"]) {
    SCOPED_TRACE("UAV " + std::to_string(u["id"].get<int>()));
    ASSERT_EQ(u["plan_age_steps"].size(), 1u) << u["plan_age_steps"].dump();
    EXPECT_TRUE(u["plan_age_steps"].contains("1")) << u["plan_age_steps"].dump();
  }
}

TEST_F(DdsRun, LossyProfileHasNoCollisions) {
  ASSERT_EQ(run(ground(15, "out", {"--spawn", "--qos", qos("lossy"), "--quiet"}), "ground"), 0);
  const auto s = readJsonFile(dir / "out/summary.json");
  EXPECT_EQ(s["qos_profile"], "lossy");
  EXPECT_EQ(s["collisions"], 0);
  EXPECT_EQ(s["steps"], 400);
  const auto status = readJsonFile(dir / "out/run_status.json");
  long dropped = 0;
  for (const auto& [id, a] : status["agents"].items()) dropped += a["dropped_plans"].get<long>();
  EXPECT_GT(dropped, 0);
}

// (c) Realtime: agents on their own clocks, 10x faster than real time (about 20 s).
TEST_F(DdsRun, RealtimePaperArrowAtTimeScale10) {
  ASSERT_EQ(run(ground(16, "out", {"--spawn", "--clock", "realtime", "--time-scale", "10",
                                   "--qos", qos("paper_delay"), "--quiet"}),
                "ground"),
            0);
  const auto s = readJsonFile(dir / "out/summary.json");
  EXPECT_EQ(s["clock"], "realtime");
  EXPECT_EQ(s["mode"], "dds");
  EXPECT_EQ(s["steps"], 400);
  EXPECT_EQ(s["collisions"], 0);
  EXPECT_EQ(s["obstacle_incursions"], 0);
  EXPECT_EQ(s["bound_violations"], 0);
  for (const auto& u : s["uavs"]) {
    SCOPED_TRACE("UAV " + std::to_string(u["id"].get<int>()));
    ASSERT_TRUE(u["formation_time_s"].is_number()) << u.dump();
    EXPECT_LE(u["formation_time_s"].get<double>(), 110.0);
  }
}

// (d) Agents started before the ground station, and after it: both complete.
TEST_F(DdsRun, AgentsStartedBeforeTheGroundStation) {
  std::vector<std::unique_ptr<Process>> agents;
  for (int id = 1; id <= 5; ++id)
    agents.push_back(std::make_unique<Process>(agent(17, id), log("agent" + std::to_string(id))));
  std::this_thread::sleep_for(1s);  // not a timing assert: the agents are just up first
  ASSERT_EQ(run(ground(17, "out", {"--quiet"}), "ground"), 0);
  for (auto& a : agents) EXPECT_EQ(a->wait(30s), std::optional<int>(0)) << a->output();
  EXPECT_EQ(readJsonFile(dir / "out/summary.json")["steps"], 400);
}

// (direct plans: the agents' plan endpoints match each other while the ground station waits)
TEST_F(DdsRun, GroundStationStartedBeforeTheAgents) {
  Process g(ground(18, "out", {"--quiet", "--plan-exchange", "direct"}), log("ground"));
  std::this_thread::sleep_for(1s);
  std::vector<std::unique_ptr<Process>> agents;
  for (int id = 1; id <= 5; ++id)
    agents.push_back(std::make_unique<Process>(agent(18, id), log("agent" + std::to_string(id))));
  EXPECT_EQ(g.wait(120s), std::optional<int>(0)) << g.output();
  for (auto& a : agents) EXPECT_EQ(a->wait(30s), std::optional<int>(0)) << a->output();
  EXPECT_EQ(readJsonFile(dir / "out/summary.json")["steps"], 400);
  EXPECT_EQ(readJsonFile(dir / "out/run_status.json")["completed"], true);
}

// (e) SIGKILL one spawned agent mid-run: the ground station ends non-zero naming it, and no
// process is left.
TEST_F(DdsRun, SpawnedAgentKilledMidRunIsNamedAndNothingIsLeft) {
  Process g(ground(19, "out", {"--spawn", "--clock", "realtime", "--time-scale", "4"}), log("ground"));
  ASSERT_TRUE(waitForLogs({&g}, "UAVs ready in")) << g.output();
  std::this_thread::sleep_for(2s);  // the run lasts 50 s; this is somewhere in it
  pid_t victim = -1;
  std::vector<pid_t> agents;
  for (pid_t p : skein::test::childrenOf(g.pid())) {
    std::ifstream cmd("/proc/" + std::to_string(p) + "/cmdline");
    std::string args((std::istreambuf_iterator<char>(cmd)), std::istreambuf_iterator<char>());
    agents.push_back(p);
    if (args.find(std::string("--id\0" "3\0", 7)) != std::string::npos) victim = p;
  }
  ASSERT_EQ(agents.size(), 5u);
  ASSERT_GT(victim, 0);
  ::kill(victim, SIGKILL);
  const auto code = g.wait(60s);
  ASSERT_TRUE(code.has_value()) << g.output();
  EXPECT_NE(*code, 0);
  const auto status = readJsonFile(dir / "out/run_status.json");
  EXPECT_EQ(status["completed"], false);
  EXPECT_EQ(status["lost_ids"], nlohmann::json::array({3})) << status.dump();
  for (pid_t p : agents) EXPECT_TRUE(skein::test::gone(p)) << "agent pid " << p << " left behind";
}

// (e') The same for agents started elsewhere (no --spawn), in lockstep: found by its silence
// (heartbeats). A long scenario (8000 steps) so that the kill lands mid-run.
TEST_F(DdsRun, ExternalAgentKilledMidRunIsFoundByItsSilence) {
  const auto scenario = longArrow();
  std::vector<std::unique_ptr<Process>> agents;
  std::vector<const Process*> logs;
  for (int id = 1; id <= 5; ++id) {
    agents.push_back(std::make_unique<Process>(agent(20, id, {}, false), log("agent" + std::to_string(id))));
    logs.push_back(agents.back().get());
  }
  Process g(ground(20, "out", {"--quiet"}, scenario), log("ground"));
  ASSERT_TRUE(waitForLogs(logs, "(plans relayed by the ground station)")) << g.output() << agentLogs(logs);
  std::this_thread::sleep_for(1s);  // 8000 steps: well inside the run
  ASSERT_TRUE(g.running()) << g.output();
  agents[1]->signal(SIGKILL);  // UAV 2
  const auto code = g.wait(60s);
  ASSERT_TRUE(code.has_value()) << g.output();
  EXPECT_NE(*code, 0);
  const auto status = readJsonFile(dir / "out/run_status.json");
  EXPECT_EQ(status["completed"], false);
  EXPECT_EQ(status["lost_ids"], nlohmann::json::array({2})) << status.dump();
  // The others end by themselves (the stop tick, or the ground station's liveliness).
  for (int i : {0, 2, 3, 4}) {
    const auto c = agents[i]->wait(30s);
    EXPECT_TRUE(c.has_value()) << "UAV " << i + 1 << " did not exit:\n" << agents[i]->output();
  }
}

// The ground station SIGKILLed: its agents notice its silence and exit non-zero by themselves.
TEST_F(DdsRun, AgentsNoticeALostGroundStation) {
  const auto scenario = longArrow();
  std::vector<std::unique_ptr<Process>> agents;
  std::vector<const Process*> logs;
  for (int id = 1; id <= 5; ++id) {
    agents.push_back(std::make_unique<Process>(agent(27, id, {}, false), log("agent" + std::to_string(id))));
    logs.push_back(agents.back().get());
  }
  Process g(ground(27, "out", {"--quiet"}, scenario), log("ground"));
  ASSERT_TRUE(waitForLogs(logs, "(plans relayed by the ground station)")) << g.output() << agentLogs(logs);
  std::this_thread::sleep_for(1s);
  ASSERT_TRUE(g.running()) << g.output();
  g.signal(SIGKILL);
  for (auto& a : agents) {
    const auto c = a->wait(30s);
    ASSERT_TRUE(c.has_value()) << a->output();
    EXPECT_EQ(*c, 4) << a->output();  // kExitGroundLost
  }
}

// The obstacle map is durable and revisioned: an update reaches the agents mid-run, from the
// step it is meant for (lockstep: exactly that step).
TEST_F(DdsRun, ObstacleMapUpdateReachesAgentsMidRun) {
  const auto scenario = write("update.yaml",
                              "name: update\nduration_s: 10\ndt_s: 0.5\nhorizon: 5\n"
                              "reference: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150}\n"
                              "uavs:\n"
                              "  - {id: 1, offset_m: [0, 0], initial: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n"
                              "  - {id: 2, offset_m: [-800, 0], initial: {x_m: 0, y_m: 800, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n")
                            .string();
  const auto obstacles = write("obstacles.yaml", "obstacles:\n  - {x_m: 2200, y_m: 0, radius_m: 200}\n").string();
  ASSERT_EQ(run(ground(21, "out", {"--spawn", "--quiet", "--obstacles-at", "10:" + obstacles}, scenario), "ground"), 0);
  const Log rows = readLog(dir / "out/log.csv");
  ASSERT_EQ(rows.size(), 40u);
  for (long k = 0; k < 10; ++k) EXPECT_EQ(cell(rows.at({k, 1}), LogColumn::kObstacleActive), "0") << k;
  EXPECT_EQ(cell(rows.at({10, 1}), LogColumn::kObstacleActive), "1");
  EXPECT_EQ(cell(rows.at({10, 2}), LogColumn::kObstacleActive), "0");  // 800 m to the side
}

// Discovery finds every agent of a large run (unicast initial peers on loopback, sized by
// maxInitialPeersRange): 32 agents.
TEST_F(DdsRun, LargeRunFindsEveryAgent) {
  const int n = 32;
  const auto scenario = write("many.yaml", manyUavScenario(n, 5)).string();
  // Direct plans: every agent matches every other one's plan endpoints (32 x 31 pairs).
  ASSERT_EQ(run(ground(22, "out", {"--spawn", "--quiet", "--timeout-s", "120", "--plan-exchange", "direct"}, scenario),
                "ground"),
            0);
  const auto s = readJsonFile(dir / "out/summary.json");
  EXPECT_EQ(s["uav_count"], n);
  EXPECT_EQ(readLog(dir / "out/log.csv").size(), static_cast<std::size_t>(n) * 10);
  expectExact(readJsonFile(dir / "out/run_status.json"));
}

// deploy/dds/discovery-server.xml against a local fast-discovery-server (fastdds-tools), on a
// port of this test's own (a copy of the profile with that port).
TEST_F(DdsRun, DiscoveryServerProfileRunsThePaperArrow) {
  const std::string server = "/usr/bin/fast-discovery-server";
  if (!fs::exists(server)) GTEST_SKIP() << server << " not installed (Debian fastdds-tools)";
  std::ifstream in(source("deploy/dds/discovery-server.xml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto pos = text.find("<port>11811</port>");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 18, "<port>11828</port>");
  const auto profile = write("ds.xml", text).string();
  Process ds({server, "-i", "0", "-l", "127.0.0.1", "-p", "11828"}, log("server"));
  // Direct plans: the agents' plan endpoints find each other through the server too.
  ASSERT_EQ(run(ground(28, "out", {"--spawn", "--quiet", "--dds", profile, "--plan-exchange", "direct"}), "ground"),
            0);
  EXPECT_EQ(readJsonFile(dir / "out/summary.json")["steps"], 400);
}

// Samples with non-finite or out-of-range fields (from another participant, with the run's id)
// are dropped and counted, never used: the run is still bitwise the simulator's. Direct plans:
// the agents read skein_plan, where the rogue writes bad plans; relayed: the ground station
// checks the plan inside every telemetry sample before it relays it.
TEST_F(DdsRun, InvalidSamplesAreDroppedCountedAndNeverUsed) {
  ASSERT_EQ(run({bin("skein-sim"), "--scenario", kArrow, "--qos", qos("paper_delay"), "--out",
                 (dir / "sim").string(), "--quiet", "--no-plots"},
                "sim"),
            0);
  for (const std::string exchange : {"direct", "relayed"}) {
    SCOPED_TRACE(exchange);
    Process rogue({SKEIN_ROGUE_BIN, "--domain", "29", "--dds", source("deploy/dds/loopback.xml"), "--qos",
                   qos("paper_delay")},
                  log("rogue_" + exchange));
    const std::string out = "dds_" + exchange;
    ASSERT_EQ(run(ground(29, out, {"--spawn", "--quiet", "--qos", qos("paper_delay"), "--plan-exchange", exchange}),
                  "ground_" + exchange),
              0);
    rogue.signal(SIGTERM);
    EXPECT_TRUE(rogue.wait(30s).has_value()) << rogue.output();
    EXPECT_LE(maxPositionDifference(readLog(dir / "sim/log.csv"), readLog(dir / out / "log.csv")), 1e-6);
    const auto status = readJsonFile(dir / out / "run_status.json");
    EXPECT_GT(status["ground_invalid_samples"].get<long>(), 0) << status.dump();
    // The rogue's "telemetry" of UAV 2, whose only fault is its plan, was dropped.
    EXPECT_GT(status["ground_invalid_by_source"].value("telemetry:2", 0), 0) << status.dump();
    long agents_invalid = 0;
    for (const auto& [id, a] : status["agents"].items()) {
      agents_invalid += a["invalid_samples"].get<long>();
      EXPECT_EQ(a["missing_plans"], 0);
    }
    if (exchange == "direct") EXPECT_GT(agents_invalid, 0) << status.dump();
  }
}

// SIGINT to the ground station: it stops, its agents are stopped and reaped.
TEST_F(DdsRun, SigintStopsTheGroundStationAndItsAgents) {
  Process g(ground(23, "out", {"--spawn", "--clock", "realtime", "--time-scale", "2"}), log("ground"));
  ASSERT_TRUE(waitForLogs({&g}, "UAVs ready in")) << g.output();
  std::this_thread::sleep_for(1s);
  const auto agents = skein::test::childrenOf(g.pid());
  EXPECT_EQ(agents.size(), 5u);
  g.signal(SIGINT);
  const auto code = g.wait(30s);
  ASSERT_TRUE(code.has_value()) << g.output();
  EXPECT_NE(*code, 0);
  EXPECT_EQ(readJsonFile(dir / "out/run_status.json")["completed"], false);
  for (pid_t p : agents) EXPECT_TRUE(skein::test::gone(p)) << "agent pid " << p << " left behind";
}

TEST_F(DdsRun, AgentExitsCleanlyOnSigterm) {
  Process a(agent(24, 1), log("agent"));
  std::this_thread::sleep_for(1s);
  a.signal(SIGTERM);
  EXPECT_EQ(a.wait(20s), std::optional<int>(0)) << a.output();
}

// Bad input: a clear error naming the file / key / value, a non-zero exit, no crash.
TEST_F(DdsRun, AgentWhoseIdIsNotInTheMissionSaysSo) {
  Process a(agent(25, 9), log("agent"));
  const int code = run(ground(25, "out", {"--timeout-s", "3"}), "ground");
  EXPECT_EQ(code, 1);
  EXPECT_EQ(readJsonFile(dir / "out/run_status.json")["missing_ids"], nlohmann::json::array({1, 2, 3, 4, 5}));
  EXPECT_EQ(a.wait(20s), std::optional<int>(2));
  EXPECT_NE(a.output().find("UAV id 9 is not in mission"), std::string::npos) << a.output();
}

TEST_F(DdsRun, BadProfileFilesAreRefusedNamingFileKeyAndValue) {
  std::ifstream in(qos("paper_delay"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string key = "<name>skein.delay.max_steps</name>\n            <value>2</value>";
  const auto pos = text.find(key);
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, key.size(), "<name>skein.delay.max_steps</name>\n            <value>-3</value>");
  const auto bad_qos = write("bad_qos.xml", text).string();
  for (const auto& argv : {ground(26, "out", {"--qos", bad_qos}),
                           std::vector<std::string>{bin("skein-sim"), "--scenario", kArrow, "--qos", bad_qos,
                                                    "--out", (dir / "out").string(), "--no-plots"},
                           agent(26, 1, {"--qos", bad_qos})}) {
    Process p(argv, log("bad"));
    EXPECT_EQ(p.wait(30s), std::optional<int>(2)) << p.output();
    const std::string out = p.output();
    EXPECT_NE(out.find("bad_qos.xml"), std::string::npos) << out;
    EXPECT_NE(out.find("skein.delay.max_steps"), std::string::npos) << out;
    EXPECT_NE(out.find("-3"), std::string::npos) << out;
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
  // Relayed plans ride on the lockstep ticks: refused with the realtime clock.
  Process relayed(ground(26, "out", {"--clock", "realtime", "--plan-exchange", "relayed"}), log("relayed"));
  EXPECT_EQ(relayed.wait(30s), std::optional<int>(2)) << relayed.output();
  EXPECT_NE(relayed.output().find("--plan-exchange relayed needs --clock lockstep"), std::string::npos)
      << relayed.output();
  Process missing(agent(26, 1, {"--dds", (dir / "nope.xml").string()}), log("missing"));
  EXPECT_EQ(missing.wait(30s), std::optional<int>(2));
  EXPECT_NE(missing.output().find("nope.xml"), std::string::npos) << missing.output();
  // A transport profile that would fall back to Fast DDS's built-in transports is refused.
  const auto builtin = write("builtin.xml",
                             "<?xml version=\"1.0\"?>\n<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">"
                             "<profiles><participant profile_name=\"skein_participant\"><rtps><name>x</name>"
                             "</rtps></participant></profiles></dds>\n")
                           .string();
  Process b(agent(26, 1, {"--dds", builtin}), log("builtin"));
  EXPECT_EQ(b.wait(30s), std::optional<int>(2));
  EXPECT_NE(b.output().find("useBuiltinTransports"), std::string::npos) << b.output();
}
