// skein-fleet as a user runs it: the ssh mode's dry run prints each host's commands; the local
// mode flies paper_arrow with five agents lockstep, bit for bit skein-sim's run; a fleet file that
// does not fit is refused naming file, key and value; whatever stops the launcher (SIGTERM, SIGKILL)
// leaves none of its processes behind; --mode netns across hosts.sh namespaces. Domains 105..109.
#include "dds_run_fixture.hpp"

namespace skein::test {

namespace {

struct FleetSpec {
  std::string transport = source("deploy/dds/loopback.xml");
  std::string scenario = kArrow;
  std::string out;
  int domain = 0;
  // Hosts "a", "b", "c": the ground station on a, UAVs 1, 2 on b and 3, 4, 5 on c.
  std::string hosts =
      "  - {name: a, ssh: ops@10.0.0.1}\n"
      "  - {name: b, ssh: pilot@10.0.0.2, uavs: [1, 2]}\n"
      "  - {name: c, ssh: pilot@10.0.0.3, uavs: [3, 4, 5]}\n";
  std::string extra;
};

std::string fleetText(const FleetSpec& s) {
  return "scenario: " + s.scenario + "\nrun_id: " + std::to_string(9000 + s.domain) + "\ndomain: " +
         std::to_string(s.domain) + "\ntransport: " + s.transport + "\nqos: " + qos("paper_delay") +
         "\nagent_args: [--quiet]\n"
         "ground: {host: a, out: " + s.out + ", args: [--delay-seed, '7', --no-plots, --quiet]}\n"
         "hosts:\n" + s.hosts + s.extra;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string l;
  while (std::getline(ss, l)) out.push_back(l);
  return out;
}

}  // namespace

class FleetLaunch : public DdsRun {
 protected:
  std::string fleetFile(const FleetSpec& s) { return write("fleet.yaml", fleetText(s)).string(); }
  std::vector<std::string> fleet(const std::string& file, std::vector<std::string> extra) {
    std::vector<std::string> a = {bin("skein-fleet"), "--fleet", file, "--logs", (dir / "logs").string()};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  int sim() {
    return run({bin("skein-sim"), "--scenario", kArrow, "--qos", qos("paper_delay"), "--delay-seed", "7", "--out",
                (dir / "sim").string(), "--quiet", "--no-plots"},
               "sim");
  }
};

// --mode ssh --dry-run: one command per process, each on its host's ssh target, the program's
// command line quoted as one word; nothing is started.
TEST_F(FleetLaunch, SshDryRunPrintsEveryCommandPerHost) {
  FleetSpec s;
  s.out = "/var/lib/skein/run";
  s.domain = 105;
  s.transport = "/opt/skein/lan.xml";
  const std::string file = fleetFile(s);
  ASSERT_EQ(run(fleet(file, {"--mode", "ssh", "--dry-run", "--ssh-option=-oConnectTimeout=5"}), "fleet"), 0);
  const std::vector<std::string> out = lines(output("fleet"));
  std::vector<std::string> commands;
  for (const std::string& l : out)
    if (l.rfind("ssh ", 0) == 0) commands.push_back(l);
  ASSERT_EQ(commands.size(), 6u) << output("fleet");
  const std::string head = "ssh -tt -o BatchMode=yes -oConnectTimeout=5 ";
  EXPECT_EQ(commands[0], head + "ops@10.0.0.1 -- 'exec " + kBin + "/skein-ground --scenario " + kArrow +
                             " --out /var/lib/skein/run --clock lockstep --domain 105 --run-id 9105 --dds "
                             "/opt/skein/lan.xml --qos " + qos("paper_delay") +
                             " --delay-seed 7 --no-plots --quiet'");
  for (int id = 1; id <= 5; ++id) {
    const std::string target = id <= 2 ? "pilot@10.0.0.2" : "pilot@10.0.0.3";
    EXPECT_EQ(commands[static_cast<std::size_t>(id)],
              head + target + " -- 'exec " + kBin + "/skein-agent --id " + std::to_string(id) +
                  " --domain 105 --run-id 9105 --dds /opt/skein/lan.xml --qos " + qos("paper_delay") + " --quiet'");
  }
  EXPECT_NE(std::find(out.begin(), out.end(), "# uav3 on c"), out.end());
  EXPECT_FALSE(fs::exists(dir / "logs")) << "a dry run starts nothing";
}

// A fleet file that does not fit: refused (exit 2) before anything starts, naming the file, the
// key and the value; so is a fleet that leaves a scenario's UAV on no host.
TEST_F(FleetLaunch, InvalidFleetFilesAreRefusedNamingFileKeyAndValue) {
  FleetSpec s;
  s.out = (dir / "dds").string();
  s.domain = 105;
  s.hosts = "  - {name: a}\n  - {name: b, uavs: [1, 2, 3, 4, 2]}\n";
  const std::string file = fleetFile(s);
  EXPECT_EQ(run(fleet(file, {}), "dup"), 2);
  EXPECT_NE(output("dup").find(file + ": key 'hosts[1].uavs[4]': value '2': UAV 2 is already on host 'b'"),
            std::string::npos)
      << output("dup");
  s.hosts = "  - {name: a}\n  - {name: b, uavs: [1, 2, 3, 4]}\n";
  const std::string short_file = fleetFile(s);
  EXPECT_EQ(run(fleet(short_file, {}), "short"), 2);
  EXPECT_NE(output("short").find(short_file + ": key 'hosts': the scenario's UAVs 5 are on no host"),
            std::string::npos)
      << output("short");
  EXPECT_FALSE(fs::exists(dir / "dds"));
}

// --mode local: the ground station and five agents on this machine (loopback), lockstep: the run
// completes, bit for bit skein-sim's, and every process's log is there.
TEST_F(FleetLaunch, LocalModeFliesPaperArrowBitwiseSkeinSim) {
  ASSERT_EQ(sim(), 0);
  FleetSpec s;
  s.out = (dir / "dds").string();
  s.domain = 106;
  ASSERT_EQ(run(fleet(fleetFile(s), {"--mode", "local"}), "fleet"), 0);
  const Log ref = readLog(dir / "sim/log.csv"), dds = readLog(dir / "dds/log.csv");
  ASSERT_EQ(ref.size(), 2000u);
  EXPECT_EQ(bitwiseDifferences(ref, dds), 0);
  const auto status = readJsonFile(dir / "dds/run_status.json");
  EXPECT_EQ(status["completed"], true);
  EXPECT_EQ(status["run_id"], "9106");
  expectExact(status);
  for (const char* role : {"ground", "uav1", "uav2", "uav3", "uav4", "uav5"})
    EXPECT_TRUE(fs::exists(dir / "logs" / (std::string(role) + ".log"))) << role;
}

// A launcher stopped by SIGTERM passes it to the ground station (which ends the run and writes its
// files) and returns its exit code; one SIGKILLed takes its children with it. Either way nothing
// it started is left.
TEST_F(FleetLaunch, EveryChildIsGoneWhenTheLauncherIsSignalled) {
  for (const int sig : {SIGTERM, SIGKILL}) {
    SCOPED_TRACE(sig);
    FleetSpec s;
    s.scenario = longArrow();
    s.out = (dir / ("dds" + std::to_string(sig))).string();
    s.domain = 107;
    Process launcher(fleet(fleetFile(s), {"--mode", "local", "--agent-grace-s", "5"}), log("fleet"));
    const fs::path status_file = fs::path(s.out) / "run_status.json";
    const auto deadline = std::chrono::steady_clock::now() + 90s;
    while (std::chrono::steady_clock::now() < deadline) {  // until steps are being flown
      const auto status = readJsonFile(status_file);
      if (status.is_object() && status.value("steps_complete", 0) > 50) break;
      std::this_thread::sleep_for(100ms);
    }
    ASSERT_GT(readJsonFile(status_file).value("steps_complete", 0), 50) << launcher.output();
    launcher.signal(sig);
    const auto code = launcher.wait(60s);
    ASSERT_TRUE(code.has_value()) << launcher.output();
    EXPECT_EQ(awaitOrphans(15s), 0) << "processes of the fleet were left behind";
    if (sig == SIGTERM) {
      EXPECT_EQ(*code, 1) << launcher.output();  // the ground station's: the run did not complete
      EXPECT_EQ(readJsonFile(status_file)["completed"], false);
    }
  }
}

// deploy/hosts.sh's test bed for one test: made (after removing what a crashed run left) and
// removed again on every way out.
class TestBed {
 public:
  TestBed(std::string prefix, int hosts, int net) : prefix_(std::move(prefix)) {
    down();
    up_rc_ = hostsScript({"up", "--prefix", prefix_, "--hosts", std::to_string(hosts), "--net", std::to_string(net)});
  }
  ~TestBed() { down(); }
  int upExitCode() const { return up_rc_; }
  static int hostsScript(const std::vector<std::string>& args) {
    std::vector<std::string> argv = {source("deploy/hosts.sh")};
    argv.insert(argv.end(), args.begin(), args.end());
    return process::spawn(argv).wait().code();
  }

 private:
  void down() { hostsScript({"down", "--prefix", prefix_}); }
  std::string prefix_;
  int up_rc_ = 1;
};

// --mode netns: the ground station on host h1, the agents on h2, h3 and h4 of a hosts.sh test bed
// (namespaces on a bridge), deploy/dds/lan.xml (multicast discovery inside the bridge): the
// run is skein-sim's bit for bit, as on one machine. Skipped where namespaces cannot be made.
TEST_F(FleetLaunch, NetnsModeAcrossThreeHostsMatchesSkeinSim) {
  const int check = TestBed::hostsScript({"check", "--prefix", "skfl"});
  if (check == 77) GTEST_SKIP() << "deploy/hosts.sh check: network namespaces cannot be made here";
  ASSERT_EQ(check, 0);
  TestBed bed("skfl", 4, 105);
  ASSERT_EQ(bed.upExitCode(), 0);
  ASSERT_EQ(sim(), 0);
  FleetSpec s;
  s.out = (dir / "dds").string();
  s.domain = 109;
  s.transport = source("deploy/dds/lan.xml");
  s.hosts =
      "  - {name: gs, netns: h1}\n"
      "  - {name: a, netns: h2, uavs: [1, 2]}\n"
      "  - {name: b, netns: h3, uavs: [3]}\n"
      "  - {name: c, netns: h4, uavs: [4, 5]}\n";
  std::string text = fleetText(s);
  text.replace(text.find("host: a,"), 8, "host: gs,");
  const std::string file = write("fleet.yaml", text).string();
  ASSERT_EQ(run(fleet(file, {"--mode", "netns", "--netns-prefix", "skfl"}), "fleet"), 0);
  const Log ref = readLog(dir / "sim/log.csv"), dds = readLog(dir / "dds/log.csv");
  ASSERT_EQ(ref.size(), 2000u);
  EXPECT_EQ(bitwiseDifferences(ref, dds), 0);
  const auto status = readJsonFile(dir / "dds/run_status.json");
  EXPECT_EQ(status["completed"], true);
  expectExact(status);
}

}  // namespace skein::test
