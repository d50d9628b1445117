// Link faults between hosts (deploy/hosts.sh cut / restore: the switch port of a host set down,
// a pulled cable): realtime x10, paper_arrow, the ground station on h1 and UAVs 1-2 on h2, 3-4
// on h3 (the host cut off), 5 on h4, unicast UDP only (hosts-peers.xml). Root only: elsewhere
// every test skips saying why. Domains 98, 99.
#include "hosts_fixture.hpp"

namespace skein::test {
namespace {

const std::vector<std::pair<int, int>> kAgentHosts = {{1, 2}, {2, 2}, {3, 3}, {4, 3}, {5, 4}};
constexpr int kCutHost = 3;

class DdsLinkFaults : public DdsRun {
 protected:
  // Waits for the ground station's run_status.json to show `steps` complete steps (false after
  // `limit`, or once the ground station ended).
  bool waitForSteps(Process& ground, long steps, std::chrono::seconds limit = 120s) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline && !ground.code()) {
      try {
        const auto status = readJsonFile(dir / "dds/run_status.json");
        if (status.value("steps_complete", 0L) >= steps) return true;
      } catch (const std::exception&) {  // not written yet
      }
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }

  // The run, realtime x10, with host kCutHost cut off at step 100 for `cut` (forever: nullopt).
  // agent_extra: the agents' options beyond the profiles. Returns the ground station's exit code.
  int flyWithACut(int domain, const std::string& prefix, std::optional<std::chrono::milliseconds> cut,
                  const std::vector<std::string>& ground_extra, const std::vector<std::string>& agent_extra,
                  std::vector<std::optional<int>>& agent_codes) {
    HostsBed bed(prefix, domain, dir);
    if (const auto why = bed.up(4)) {
      skip_ = *why;
      return -1;
    }
    std::vector<std::string> dds = {"--dds", bed.profile("hosts-peers.xml"), "--run-id",
                                    std::to_string(9000 + domain)};
    std::vector<std::unique_ptr<Process>> agents;
    for (const auto& [id, host] : kAgentHosts) {
      std::vector<std::string> extra = dds;
      extra.insert(extra.end(), agent_extra.begin(), agent_extra.end());
      agents.push_back(std::make_unique<Process>(bed.on(host, agent(domain, id, extra)), log("agent" + std::to_string(id))));
    }
    std::vector<std::string> extra = dds;
    extra.insert(extra.end(), {"--clock", "realtime", "--time-scale", "10", "--quiet"});
    extra.insert(extra.end(), ground_extra.begin(), ground_extra.end());
    Process station(bed.on(1, ground(domain, "dds", extra)), log("ground"));
    EXPECT_TRUE(waitForSteps(station, 100)) << station.output();
    EXPECT_EQ(bed.link("cut", kCutHost), 0);
    if (cut) {
      std::this_thread::sleep_for(*cut);  // the fault itself lasts this long
      EXPECT_EQ(bed.link("restore", kCutHost), 0);
    }
    const auto code = station.wait(150s);
    EXPECT_TRUE(code.has_value()) << station.output();
    for (auto& a : agents) agent_codes.push_back(a->wait(30s));
    return code.value_or(-1);
  }
  std::string skip_;
};

// Cut off for 2 s (40 steps at x10), then plugged back: the agents on it hold for the ground
// station (--ground-timeout-s) and fly on by their clock, their neighbours fly on their held
// slots; the run completes without a collision, and says which slots were held and when their
// UAVs were heard again.
TEST_F(DdsLinkFaults, AHostCutOffFor2sRejoinsAndTheRunCompletesWithoutCollision) {
  std::vector<std::optional<int>> agents;
  const int code = flyWithACut(98, "skt98", 2000ms, {}, {"--ground-timeout-s", "10"}, agents);
  if (!skip_.empty()) GTEST_SKIP() << skip_;
  ASSERT_EQ(code, 0) << output("ground");
  for (std::size_t i = 0; i < agents.size(); ++i) EXPECT_EQ(agents[i], std::optional<int>(0)) << "UAV " << i + 1;
  const auto summary = readJsonFile(dir / "dds/summary.json");
  EXPECT_EQ(summary["collisions"], 0);
  EXPECT_EQ(summary["steps"], 400);
  const auto status = readJsonFile(dir / "dds/run_status.json");
  EXPECT_EQ(status["completed"], true);
  // Every row (the late ones came after the cut) but those of steps recorded missing: silent for
  // longer than the heartbeat timeout (a slow machine), UAVs 3 and 4 were also lost, and rejoined.
  long missing = 0;
  for (const auto& o : status["outages"]) {
    EXPECT_FALSE(o["rejoined_at_step"].is_null()) << o.dump();
    missing += o["steps_missing"].get<long>();
  }
  EXPECT_EQ(status["telemetry_rows"].get<long>() + missing, 2000);
  std::set<int> held;
  for (const auto& h : status.value("held_slots", nlohmann::json::array())) {
    if (h["id"] != 3 && h["id"] != 4) continue;
    held.insert(h["id"].get<int>());
    EXPECT_GE(h["from_step"].get<long>(), 100) << h.dump();
    EXPECT_FALSE(h["back_at_step"].is_null()) << "heard again: " << h.dump();
  }
  EXPECT_EQ(held, std::set<int>({3, 4})) << status.value("held_slots", nlohmann::json()).dump();
  EXPECT_EQ(summary.value("held_slots", nlohmann::json()), status.value("held_slots", nlohmann::json()));
  // Its agents flew the cut on their own (the reference extrapolated, local_references).
  for (const char* id : {"3", "4"}) EXPECT_GT(status["agents"][id]["local_references"].get<long>(), 0) << id;
}

// Cut off for good: its agents lose the ground station (exit 4), the ground station loses both
// of its UAVs and, once the rejoin time is up, ends the run naming both.
TEST_F(DdsLinkFaults, AHostCutOffForGoodEndsTheRunNamingItsUavs) {
  std::vector<std::optional<int>> agents;
  const int code = flyWithACut(99, "skt99", std::nullopt, {"--rejoin-timeout-s", "2"}, {}, agents);
  if (!skip_.empty()) GTEST_SKIP() << skip_;
  EXPECT_EQ(code, 1);
  const auto status = readJsonFile(dir / "dds/run_status.json");
  EXPECT_EQ(status["completed"], false);
  EXPECT_EQ(status["lost_ids"], nlohmann::json::array({3, 4})) << status.dump();
  const std::string reason = status["reason"];
  EXPECT_NE(reason.find("UAV 3"), std::string::npos) << reason;
  EXPECT_NE(reason.find("UAV 4"), std::string::npos) << reason;
  for (std::size_t i : {2u, 3u}) EXPECT_EQ(agents[i], std::optional<int>(4)) << "UAV " << i + 1 << " lost the ground";
  for (const auto& o : status["outages"]) EXPECT_TRUE(o["rejoined_at_step"].is_null()) << o.dump();
}

}  // namespace
}  // namespace skein::test
