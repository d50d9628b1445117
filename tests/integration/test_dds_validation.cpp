// Input that would fly nonsense, or fail long after start-up, is refused by skein-ground,
// skein-sim and skein-agent at once: exit 2 with a message naming the file, the key and the
// value, before any output is written. Domains 53 .. 57.
#include "dds_run_fixture.hpp"

namespace skein::test {

namespace {

std::string nonsenseBase() {
  return "name: nonsense\nduration_s: 5\ndt_s: 0.5\nhorizon: 5\n"
         "reference: {x_m: 0, y_m: 0, heading_deg: 90, speed_mps: 150}\n"
         "uavs:\n"
         "  - {id: 1, offset_m: [-250, 0], initial: {x_m: 0, y_m: 250, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n"
         "  - {id: 2, offset_m: [250, 0], initial: {x_m: 0, y_m: -250, heading_deg: 90, speed_mps: 150, roll_deg: 0}}\n";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

class DdsValidation : public DdsRun {
 protected:
  std::vector<std::string> sim(const std::string& scenario, std::vector<std::string> extra = {}) {
    std::vector<std::string> a = {bin("skein-sim"), "--scenario", scenario, "--out", (dir / "out").string(),
                                  "--quiet", "--no-plots"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  // Runs `argv`, which must exit 2 with every one of `parts` in its output and no log.csv.
  void expectRefused(const std::vector<std::string>& argv, const std::vector<std::string>& parts,
                     const std::string& name) {
    SCOPED_TRACE(name);
    Process p(argv, log(name));
    EXPECT_EQ(p.wait(60s), std::optional<int>(2)) << p.output();
    for (const std::string& part : parts) EXPECT_NE(p.output().find(part), std::string::npos) << part << "\n" << p.output();
    EXPECT_FALSE(fs::exists(dir / "out" / "log.csv")) << "a refused run flew";
  }
};

// A scenario name that is not UTF-8 flew the whole run and then failed in the JSON writer.
TEST_F(DdsValidation, AScenarioNameThatIsNotUtf8IsRefusedBeforeAnythingFlies) {
  const auto scenario = write("bad_name.yaml", replaced(nonsenseBase(), "name: nonsense", "name: non\xFFsense")).string();
  const std::vector<std::string> parts = {"bad_name.yaml: key 'name': value 'non\\xffsense'",
                                          "expected a string of valid UTF-8"};
  expectRefused(ground(53, "out", {"--spawn", "--quiet"}, scenario), parts, "ground");
  expectRefused(sim(scenario), parts, "sim");
}

// Values that loaded and flew `inf` rows, or UAVs that shared a slot or a start, exit 0.
TEST_F(DdsValidation, NonsenseValuesAreRefusedBeforeAnythingFlies) {
  struct Case {
    const char* name;
    std::string text;
    std::vector<std::string> parts;
  };
  const std::string base = nonsenseBase();
  const std::vector<Case> cases = {
      {"position", replaced(base, "x_m: 0, y_m: 250", "x_m: 1e300, y_m: 250"),
       {"key 'uavs[0].initial.x_m': value '1e300': expected a number in [-1000000, 1000000]"}},
      {"offset", replaced(base, "offset_m: [250, 0]", "offset_m: [1e300, 0]"),
       {"key 'uavs[1].offset_m[0]': value '1e300'"}},
      {"speed", base + "controller: {bounds: {speed_max_mps: 1e300}}\n",
       {"key 'controller.bounds.speed_max_mps': value '1e300': expected a number <= 500"}},
      {"lags", base + "controller: {vehicle: {speed_lag_s: 1e-300, roll_lag_s: 1e-300}}\n",
       {"key 'controller.vehicle.speed_lag_s': value '1e-300': expected a number in [0.01, 100]"}},
      {"gravity", base + "controller: {vehicle: {gravity_mps2: 1e300}}\n",
       {"key 'controller.vehicle.gravity_mps2': value '1e300': expected a number in [9.7, 9.9]"}},
      {"slot", replaced(base, "offset_m: [250, 0]", "offset_m: [-250, 0]"),
       {"key 'uavs[1].offset_m'", "UAV 2 (uavs[1]) and UAV 1 (uavs[0]) have slots 0 m apart"}},
      {"start", replaced(base, "y_m: -250", "y_m: 250"),
       {"key 'uavs[1].initial'", "UAV 2 (uavs[1]) and UAV 1 (uavs[0]) start 0 m apart"}},
  };
  for (const Case& c : cases) {
    const std::string file = std::string(c.name) + ".yaml";
    const auto scenario = write(file, c.text).string();
    std::vector<std::string> parts = c.parts;
    parts.push_back(file + ": ");
    expectRefused(sim(scenario), parts, std::string("sim_") + c.name);
    if (std::string(c.name) == "slot" || std::string(c.name) == "lags")
      expectRefused(ground(54, "out", {"--spawn", "--quiet"}, scenario), parts, std::string("ground_") + c.name);
  }
  // An obstacle map for later steps has the scenario's ranges too.
  const auto scenario = write("base.yaml", base).string();
  const auto far = write("far.yaml", "obstacles:\n  - {x_m: 1e300, y_m: 0, radius_m: 200}\n").string();
  expectRefused(ground(54, "out", {"--spawn", "--quiet", "--obstacles-at", "5:" + far}, scenario),
                {"far.yaml: key 'obstacles[0].x_m': value '1e300': expected a number in [-1000000, 1000000]"},
                "ground_obstacles_at");
}

// skein.delay.max_steps given twice: the first value silently won.
TEST_F(DdsValidation, AQosPropertyGivenTwiceIsRefusedNamingBothValues) {
  const std::string max2 = "<name>skein.delay.max_steps</name>\n            <value>2</value>\n          </property>";
  const std::string twice = max2 + "\n          <property>\n            <name>skein.delay.max_steps</name>\n"
                                   "            <value>5</value>\n          </property>";
  const auto bad_qos = write("dup_qos.xml", replaced(readFile(qos("paper_delay")), max2, twice)).string();
  const std::vector<std::string> parts = {"dup_qos.xml", "property 'skein.delay.max_steps' is given twice",
                                          "'2' and '5'"};
  expectRefused(ground(55, "out", {"--qos", bad_qos, "--timeout-s", "3"}), parts, "ground");
  expectRefused(sim(kArrow, {"--qos", bad_qos}), parts, "sim");
  expectRefused(agent(55, 1, {"--qos", bad_qos}), parts, "agent");
}

// A negative history depth was accepted; a transport that can reach no peer failed 15 s later as
// "UAVs that never appeared".
TEST_F(DdsValidation, ANegativeDepthAndAPeerlessTransportAreRefusedAtStartUp) {
  fs::create_directories(dir / "deep");
  std::string endpoints = readFile(source("deploy/qos/endpoints.xml"));
  const auto at = endpoints.find("<depth>32</depth>", endpoints.find("profile_name=\"telemetry_reader\""));
  ASSERT_NE(at, std::string::npos);
  endpoints.replace(at, 17, "<depth>-5</depth>");
  write("deep/endpoints.xml", endpoints);
  const auto deep_qos = write("deep/paper_delay.xml", readFile(qos("paper_delay"))).string();
  const std::vector<std::string> depth = {"deep/endpoints.xml: telemetry_reader: history depth -5",
                                          "expected an integer >= 1"};
  expectRefused(ground(56, "out", {"--spawn", "--quiet", "--qos", deep_qos}), depth, "ground_depth");
  expectRefused(sim(kArrow, {"--qos", deep_qos}), depth, "sim_depth");
  expectRefused(agent(56, 1, {"--qos", deep_qos}), depth, "agent_depth");

  const auto peerless = write("peerless.xml", replaced(readFile(source("deploy/dds/loopback.xml")),
                                                       "<maxInitialPeersRange>72</maxInitialPeersRange>",
                                                       "<maxInitialPeersRange>0</maxInitialPeersRange>"))
                            .string();
  const std::vector<std::string> peers = {"--dds " + peerless, "maxInitialPeersRange 0",
                                          "initial peer 127.0.0.1 has no port"};
  expectRefused(ground(57, "out", {"--spawn", "--quiet", "--dds", peerless}), peers, "ground_peers");
  expectRefused(agent(57, 1, {"--dds", peerless}), peers, "agent_peers");
}

}  // namespace skein::test
