// deploy/systemd's units without systemd running them: systemd-analyze verify accepts them (when
// it is installed), and their ExecStart lines, expanded as systemd does (%i, ${VAR} one word,
// $VAR split on spaces) with an environment file like skein.env.example, are command lines that
// fly a run: the ground station's and five agents', secure, complete. Domain 108.
#include "dds_run_fixture.hpp"

namespace skein::test {

namespace {

using Env = std::map<std::string, std::string>;

std::string fileText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string execStart(const std::string& unit_text) {
  std::stringstream ss(unit_text);
  std::string l;
  while (std::getline(ss, l))
    if (l.rfind("ExecStart=", 0) == 0) return l.substr(10);
  return "";
}

std::vector<std::string> words(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string w;
  while (ss >> w) out.push_back(w);
  return out;
}

// systemd's expansion of an ExecStart without quotes: %i is the instance, a word that is
// exactly $VAR becomes the words of VAR's value (none when empty), ${VAR} inside a word its value.
std::vector<std::string> expand(const std::string& exec, const Env& env, const std::string& instance) {
  std::vector<std::string> out;
  for (std::string w : words(exec)) {
    for (std::size_t at; (at = w.find("%i")) != std::string::npos;) w.replace(at, 2, instance);
    if (w.size() > 1 && w[0] == '$' && w[1] != '{') {
      const auto it = env.find(w.substr(1));
      for (const std::string& v : words(it == env.end() ? "" : it->second)) out.push_back(v);
      continue;
    }
    for (std::size_t at; (at = w.find("${")) != std::string::npos;) {
      const std::size_t end = w.find('}', at);
      const auto it = env.find(w.substr(at + 2, end - at - 2));
      w.replace(at, end - at + 1, it == env.end() ? "" : it->second);
    }
    out.push_back(w);
  }
  return out;
}

// The unit's program from this build instead of /opt/skein/bin.
std::vector<std::string> fromThisBuild(std::vector<std::string> argv) {
  const std::string installed = "/opt/skein/bin/";
  if (argv.empty() || argv[0].rfind(installed, 0) != 0) return {};
  argv[0] = kBin + "/" + argv[0].substr(installed.size());
  return argv;
}

}  // namespace

class SystemdUnits : public DdsRun {};

TEST_F(SystemdUnits, VerifyAcceptsThem) {
  if (!fs::exists("/usr/bin/systemd-analyze")) GTEST_SKIP() << "no systemd-analyze here";
  for (const std::string name : {"skein-agent@.service", "skein-ground.service"}) {
    std::string text = fileText(source("deploy/systemd/" + name));
    for (std::size_t at; (at = text.find("/opt/skein/bin/")) != std::string::npos;) text.replace(at, 15, kBin + "/");
    const std::string instance = name == "skein-agent@.service" ? "skein-agent@3.service" : name;
    write(instance, text);
    EXPECT_EQ(run({"/usr/bin/systemd-analyze", "verify", (dir / instance).string()}, "verify_" + instance), 0)
        << output("verify_" + instance);
  }
}

TEST_F(SystemdUnits, TheirExecStartLinesFlyASecureRun) {
  const fs::path keys = dir / "keys";
  ASSERT_EQ(run({source("deploy/security/make_keys.sh"), kArrow, keys.string()}, "make_keys"), 0);
  const Env env = {{"SKEIN_DOMAIN", "108"},
                   {"SKEIN_DDS", source("deploy/dds/loopback.xml")},
                   {"SKEIN_QOS", qos("paper_delay")},
                   {"SKEIN_SECURITY_DIR", keys.string()},
                   {"SKEIN_SCENARIO", kArrow},
                   {"SKEIN_OUT", (dir / "dds").string()},
                   {"SKEIN_AGENT_ARGS", "--run-id 9108 --quiet"},
                   {"SKEIN_GROUND_ARGS", "--run-id 9108 --delay-seed 7 --no-plots --quiet"}};
  // The example environment file sets every variable the units use.
  const std::string example = fileText(source("deploy/systemd/skein.env.example"));
  for (const auto& [key, value] : env) EXPECT_NE(example.find("\n" + key + "="), std::string::npos) << key;
  const auto ground_argv =
      fromThisBuild(expand(execStart(fileText(source("deploy/systemd/skein-ground.service"))), env, ""));
  ASSERT_FALSE(ground_argv.empty());
  Process ground(ground_argv, log("ground"));
  std::vector<std::unique_ptr<Process>> agents;
  const std::string agent_exec = execStart(fileText(source("deploy/systemd/skein-agent@.service")));
  for (int id = 1; id <= 5; ++id) {
    const auto argv = fromThisBuild(expand(agent_exec, env, std::to_string(id)));
    ASSERT_FALSE(argv.empty());
    agents.push_back(std::make_unique<Process>(argv, log("uav" + std::to_string(id))));
  }
  const auto code = ground.wait(150s);
  ASSERT_TRUE(code.has_value()) << ground.output();
  EXPECT_EQ(*code, 0) << ground.output();
  for (auto& a : agents) EXPECT_EQ(a->wait(30s), std::optional<int>(0)) << a->output();
  const auto status = readJsonFile(dir / "dds/run_status.json");
  EXPECT_EQ(status["completed"], true);
  EXPECT_EQ(status["run_id"], "9108");
  EXPECT_EQ(readJsonFile(dir / "dds/summary.json")["steps"], 400);
}

}  // namespace skein::test
