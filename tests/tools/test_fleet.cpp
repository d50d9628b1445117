// skein-fleet's fleet file (refused naming file, key and value, like a scenario) and the command
// lines it makes for each mode (what --dry-run prints and the launcher runs).
#include <gtest/gtest.h>

#include <algorithm>

#include "skein/fleet/fleet.hpp"
#include "skein/fleet/fleet_commands.hpp"
#include "skein/scenario/scenario.hpp"
#include "support/expect_contains.hpp"

namespace skein::fleet {
namespace {

const std::string kFleet =
    "scenario: /srv/skein/paper_arrow.yaml\n"
    "run_id: 42\n"
    "domain: 7\n"
    "transport: /opt/skein/deploy/dds/lan.xml\n"
    "qos: /opt/skein/deploy/qos/paper_delay.xml\n"
    "security: /etc/skein/keys\n"
    "bin_dir: /opt/skein/bin\n"
    "ground: {host: gs, out: /var/lib/skein/run42}\n"
    "hosts:\n"
    "  - {name: gs, ssh: ops@10.0.0.1, address: 10.0.0.1}\n"
    "  - {name: wing-a, ssh: pilot@10.0.0.2, uavs: [2, 1]}\n"
    "  - {name: wing-b, ssh: pilot@10.0.0.3, bin_dir: /usr/local/bin, uavs: [3, 4, 5]}\n";

std::string errorOf(const std::string& text) {
  try {
    parseFleet(text, "fleet.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(accepted)";
}

std::string replaced(const std::string& what, const std::string& with) {
  std::string t = kFleet;
  const auto at = t.find(what);
  EXPECT_NE(at, std::string::npos) << what;
  return at == std::string::npos ? t : t.replace(at, what.size(), with);
}

TEST(FleetFile, ReadsHostsIdsAndDefaults) {
  const Fleet f = parseFleet(kFleet, "fleet.yaml");
  EXPECT_EQ(f.run_id, 42u);
  EXPECT_EQ(f.domain, 7);
  EXPECT_EQ(f.clock, "lockstep");
  ASSERT_EQ(f.hosts.size(), 3u);
  EXPECT_EQ(f.host("gs").netns, "gs");  // defaults to the name
  EXPECT_EQ(f.host("wing-a").ssh, "pilot@10.0.0.2");
  EXPECT_EQ(f.uavIds(), (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_FALSE(f.discovery_server.has_value());
  EXPECT_NO_THROW(checkFleetAgainstScenario(f, {1, 2, 3, 4, 5}));
}

TEST(FleetFile, TheExampleFleetParses) {
  const Fleet f = loadFleetFile(SKEIN_SOURCE_DIR "/deploy/fleets/example.yaml");
  EXPECT_EQ(f.uavIds(), (std::vector<int>{1, 2, 3, 4, 5}));
  ASSERT_TRUE(f.discovery_server.has_value());
  EXPECT_EQ(f.discovery_server->address, "10.0.0.1");
  try {
    loadFleetFile(SKEIN_SOURCE_DIR "/deploy/fleets/none.yaml");
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_CONTAINS(std::string(e.what()), "none.yaml: cannot open fleet file");
  }
}

TEST(FleetFile, InvalidFilesAreRefusedNamingFileKeyAndValue) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {replaced("domain: 7", "domain: 300"), {"fleet.yaml: ", "key 'domain'", "value '300'", "[0, 231]"}},
      {replaced("run_id: 42", "run_id: 0"), {"key 'run_id'", "value '0'", "at least 1"}},
      {replaced("run_id: 42\n", ""), {"missing key 'run_id'"}},
      {replaced("uavs: [3, 4, 5]", "uavs: [3, 1, 5]"),
       {"key 'hosts[2].uavs[1]'", "value '1'", "already on host 'wing-a'"}},
      {replaced("host: gs,", "host: tower,"), {"key 'ground.host'", "value 'tower'", "gs, wing-a, wing-b"}},
      {replaced("ssh: pilot@10.0.0.2", "ssh: -oProxyCommand=x"), {"key 'hosts[1].ssh'", "value '-oProxyCommand=x'"}},
      {replaced("name: wing-b", "name: wing-a"), {"key 'hosts[2].name'", "value 'wing-a'", "second host"}},
      {replaced("domain: 7", "domian: 7"), {"unknown key 'domian'", "did you mean 'domain'"}},
      {replaced("uavs: [2, 1]", "uavs: [2, x]"), {"key 'hosts[1].uavs[1]'", "value 'x'", "integer"}},
      {kFleet + "clock: fast\n", {"key 'clock'", "value 'fast'", "lockstep or realtime"}},
      {kFleet + "discovery_server: {host: gs, address: 10.0.0.1, port: 70000}\n",
       {"key 'discovery_server.port'", "value '70000'"}},
      {replaced("uavs: [3, 4, 5]", "uavs: []").replace(kFleet.find("uavs: [2, 1]"), 12, "uavs: []"),
       {"key 'hosts'", "at least one UAV id"}},
  };
  for (const auto& [text, parts] : cases) {
    const std::string msg = errorOf(text);
    for (const std::string& part : parts) EXPECT_CONTAINS(msg, part);
  }
}

TEST(FleetFile, TheScenarioIdsMustAllBePlacedOnce) {
  const Fleet f = parseFleet(kFleet, "fleet.yaml");
  try {
    checkFleetAgainstScenario(f, {1, 2, 3, 4, 5, 6, 7});
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_CONTAINS(std::string(e.what()), "fleet.yaml: key 'hosts': the scenario's UAVs 6, 7 are on no host");
  }
  try {
    checkFleetAgainstScenario(f, {1, 2, 3});
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_CONTAINS(std::string(e.what()), "UAVs 4, 5 are not in /srv/skein/paper_arrow.yaml");
  }
}

const LaunchCommand& roleOf(const std::vector<LaunchCommand>& cs, const std::string& role) {
  const auto it = std::find_if(cs.begin(), cs.end(), [&](const LaunchCommand& c) { return c.role == role; });
  if (it == cs.end()) throw std::out_of_range(role);
  return *it;
}

TEST(FleetCommands, SshRunsEachProgramOnItsHostWithTheFleetsSettings) {
  LaunchSettings s;
  s.mode = LaunchMode::kSsh;
  s.ssh_options = {"-i", "/root/.ssh/fleet"};
  const auto cs = fleetCommands(parseFleet(kFleet, "fleet.yaml"), s);
  ASSERT_EQ(cs.size(), 6u);  // the ground station, then UAVs 1..5
  EXPECT_EQ(cs[0].role, "ground");
  EXPECT_EQ(cs[1].role, "uav1");
  EXPECT_EQ(shellLine(roleOf(cs, "ground").argv),
            "ssh -tt -o BatchMode=yes -i /root/.ssh/fleet ops@10.0.0.1 -- 'exec /opt/skein/bin/skein-ground "
            "--scenario /srv/skein/paper_arrow.yaml --out /var/lib/skein/run42 --clock lockstep --domain 7 "
            "--run-id 42 --dds /opt/skein/deploy/dds/lan.xml --qos /opt/skein/deploy/qos/paper_delay.xml "
            "--security /etc/skein/keys/ground'");
  EXPECT_EQ(shellLine(roleOf(cs, "uav4").argv),
            "ssh -tt -o BatchMode=yes -i /root/.ssh/fleet pilot@10.0.0.3 -- 'exec /usr/local/bin/skein-agent --id 4 "
            "--domain 7 --run-id 42 --dds /opt/skein/deploy/dds/lan.xml --qos /opt/skein/deploy/qos/paper_delay.xml "
            "--security /etc/skein/keys/uav4'");
  EXPECT_EQ(roleOf(cs, "uav2").host, "wing-a");
}

TEST(FleetCommands, NetnsAndLocalModes) {
  LaunchSettings s;
  s.mode = LaunchMode::kNetns;
  s.hosts_script = "deploy/hosts.sh";
  s.netns_prefix = "skf";
  const std::string text = replaced("ssh: pilot@10.0.0.2,", "netns: h2,") +
                           "discovery_server: {host: gs, address: 10.77.0.1, port: 11811}\n";
  const auto cs = fleetCommands(parseFleet(text, "fleet.yaml"), s);
  ASSERT_EQ(cs.size(), 7u);
  EXPECT_EQ(shellLine(cs[0].argv), "deploy/hosts.sh run --prefix skf gs fast-discovery-server -i 0 -l 10.77.0.1 -p 11811");
  EXPECT_EQ(shellLine(std::vector<std::string>(roleOf(cs, "uav1").argv.begin(), roleOf(cs, "uav1").argv.begin() + 7)),
            "deploy/hosts.sh run --prefix skf h2 /opt/skein/bin/skein-agent --id");
  s.mode = LaunchMode::kLocal;
  const auto local = fleetCommands(parseFleet(text, "fleet.yaml"), s);
  EXPECT_EQ(roleOf(local, "uav1").argv, roleOf(local, "uav1").program);
}

TEST(FleetCommands, ShellQuoting) {
  EXPECT_EQ(shellQuote("/opt/a-b_c.d/x=1,2:3@h"), "/opt/a-b_c.d/x=1,2:3@h");
  EXPECT_EQ(shellQuote("two words"), "'two words'");
  EXPECT_EQ(shellQuote("it's"), "'it'\\''s'");
  EXPECT_EQ(shellQuote(""), "''");
  EXPECT_EQ(shellQuote("$HOME"), "'$HOME'");
}

}  // namespace
}  // namespace skein::fleet
