// DDS Security (deploy/security/make_keys.sh, --security): a secure lockstep run is skein-sim's bit
// for bit, and nobody without the fleet's certificates and permissions gets into it: a participant
// without a certificate, UAV 3's certificate speaking for UAV 1 or as a ground station (with its
// own permissions, or with permissions signed by another CA), an expired or a revoked
// certificate. Keys are made into the test's folder at run time. Domains 73..77.
#include "dds_run_fixture.hpp"

namespace skein::test {
namespace {

class DdsSecurity : public DdsRun {
 protected:
  fs::path keys;

  void SetUp() override {
    DdsRun::SetUp();
    if (std::system("command -v openssl > /dev/null 2>&1") != 0) GTEST_SKIP() << "openssl is missing: no keys";
    keys = dir / "keys";
    ASSERT_EQ(run({source("deploy/security/make_keys.sh"), kArrow, keys.string()}, "make_keys"), 0);
  }
  std::string sec(const std::string& who) const { return (keys / who).string(); }
  // Whether an agent's log shows it took a mission (its "mission <id> (paper_arrow): ..." line).
  static bool tookMission(const Process& p) { return p.output().find("(paper_arrow): ") != std::string::npos; }
  int shell(const std::string& script, const std::string& name) { return run({"/bin/bash", "-c", script}, name); }

  // The clean run every test compares with: skein-sim's (a secure lockstep run equals it).
  void simulate() {
    ASSERT_EQ(run({bin("skein-sim"), "--scenario", kArrow, "--qos", qos("paper_delay"), "--delay-seed", "7",
                   "--out", (dir / "sim").string(), "--quiet", "--no-plots"},
                  "sim"),
              0);
  }
  std::vector<std::string> secureGround(int domain, const std::string& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> a = {"--clock", "lockstep", "--qos", qos("paper_delay"), "--delay-seed", "7",
                                  "--security", sec("ground")};
    a.insert(a.end(), extra.begin(), extra.end());
    return ground(domain, out, a);
  }
  void expectCleanRun(const std::string& out) {
    const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / out / "log.csv");
    ASSERT_EQ(sim.size(), 2000u);
    ASSERT_EQ(dds.size(), sim.size());
    EXPECT_EQ(bitwiseDifferences(sim, dds), 0) << "the secure run is bit for bit skein-sim's";
    expectExact(readJsonFile(dir / out / "run_status.json"));
  }
  // `who` (uav3's certificate and key) with permissions granted as `as` (another fleet's
  // permissions of that name, subject rewritten to uav3) and signed by that fleet's CA.
  fs::path forge(const std::string& as) {
    const fs::path other = dir / "other", forged = dir / ("forged_" + as);
    EXPECT_EQ(run({source("deploy/security/make_keys.sh"), "--uavs", "1", other.string()}, "make_other"), 0);
    const std::string o = other.string(), f = forged.string(), real = sec("uav3");
    EXPECT_EQ(shell("set -e; mkdir -p " + f + "; cp " + real + "/identity_ca.pem " + real + "/cert.pem " + real +
                        "/key.pem " + f + "/; cp " + o + "/ca/ca.pem " + f + "/permissions_ca.pem; cp " + o +
                        "/governance.p7s " + f + "/; sed 's/CN=skein-" + as + ",/CN=skein-uav3,/' " + o + "/" + as +
                        "/permissions.xml > " + f + "/permissions.xml; openssl smime -sign -in " + f +
                        "/permissions.xml -text -out " + f + "/permissions.p7s -signer " + o + "/ca/ca.pem -inkey " +
                        o + "/ca/ca.key -outform SMIME",
                    "forge_" + as),
              0);
    return forged;
  }
};

TEST_F(DdsSecurity, SecureLockstepRunMatchesSkeinSimBitwise) {
  simulate();
  ASSERT_EQ(run(secureGround(73, "dds", {"--spawn"}), "ground"), 0);
  expectCleanRun("dds");
  EXPECT_EQ(output("ground").find("unsecured"), std::string::npos) << output("ground");
}

// An agent without a certificate (and without --run-id: it would take the first mission it hears)
// never hears the secure run: it never gets the mission, and the run is the clean one.
TEST_F(DdsSecurity, ParticipantWithoutCertificateNeverMatches) {
  simulate();
  Process outsider(agent(74, 1, {}, false), log("outsider"));
  ASSERT_EQ(run(secureGround(74, "dds", {"--spawn"}), "ground"), 0);
  expectCleanRun("dds");
  EXPECT_TRUE(outsider.running()) << outsider.output();
  EXPECT_NE(outsider.output().find("unsecured: any participant"), std::string::npos) << outsider.output();
  EXPECT_FALSE(tookMission(outsider)) << outsider.output();
}

// UAV 3's certificate cannot speak for UAV 1: with its own permissions the agent may not even
// create UAV 1's writers; with permissions of UAV 1 signed by another CA the fleet never admits it.
TEST_F(DdsSecurity, Uav3CertificateCannotSpeakForUav1) {
  simulate();
  Process refused(agent(75, 1, {"--security", sec("uav3")}), log("uav3_as_1"));
  const auto code = refused.wait(60s);
  ASSERT_TRUE(code.has_value()) << refused.output();
  EXPECT_EQ(*code, 2) << refused.output();
  EXPECT_NE(refused.output().find("partition skein-uav1"), std::string::npos) << refused.output();

  Process impostor(agent(75, 1, {"--security", forge("uav1").string()}, false), log("impostor"));
  ASSERT_EQ(run(secureGround(75, "dds", {"--spawn"}), "ground"), 0);
  expectCleanRun("dds");
  EXPECT_TRUE(impostor.running()) << impostor.output();
  EXPECT_FALSE(tookMission(impostor)) << impostor.output();
}

// A member of the fleet holding UAV 3's certificate that writes valid plans and telemetry of UAV 1
// in its own partitions (the most its permissions allow): every agent drops the plans and the
// ground station the telemetry for the partition (counted as invalid samples), and the run
// (direct plans) is still skein-sim's.
TEST_F(DdsSecurity, Uav3WritersCannotSpeakForUav1) {
  simulate();
  Process rogue({SKEIN_ROGUE_BIN, "--domain", "75", "--dds", source("deploy/dds/loopback.xml"), "--qos",
                 qos("paper_delay"), "--security", sec("uav3"), "--speak-as", "3"},
                log("rogue"));
  ASSERT_EQ(run(secureGround(75, "dds", {"--spawn", "--plan-exchange", "direct"}), "ground"), 0);
  EXPECT_TRUE(rogue.wait(30s).has_value()) << rogue.output();
  const Log sim = readLog(dir / "sim/log.csv"), dds = readLog(dir / "dds/log.csv");
  ASSERT_EQ(dds.size(), sim.size());
  EXPECT_EQ(bitwiseDifferences(sim, dds), 0);
  const auto status = readJsonFile(dir / "dds/run_status.json");
  for (const auto& [id, a] : status["agents"].items())
    if (id != "1") EXPECT_GT(a["invalid_samples"].get<int>(), 0) << "UAV " << id << " took UAV 1's forged plans";
  EXPECT_NE(output("ground").find("of UAV 3's partition spoke for UAV 1"), std::string::npos) << output("ground");
  // Its valid telemetry of UAV 1 too: dropped by the ground station, never a row of the log.
  EXPECT_GT(status["ground_invalid_samples"].get<long>(), 0) << status.dump();
}

// A ground station holding UAV 3's certificate publishes no mission, obstacle map or tick the
// fleet takes: refused its writers with UAV 3's permissions; with ground permissions signed by
// another CA its mission (heard first by agents that take the first mission) is never taken.
TEST_F(DdsSecurity, GroundWithUav3CertificateIsRefused) {
  simulate();
  ASSERT_EQ(run(ground(76, "refused", {"--security", sec("uav3"), "--timeout-s", "5"}), "refused"), 2);
  EXPECT_NE(output("refused").find("not in this participant's permissions"), std::string::npos)
      << output("refused");

  Process forged(ground(76, "forged", {"--security", forge("ground").string(), "--timeout-s", "600"}),
                 log("forged_ground"));
  ASSERT_TRUE(waitForLogs({&forged}, "waiting up to 600 s")) << forged.output();  // its mission is out
  std::vector<std::unique_ptr<Process>> agents;
  for (int id = 1; id <= 5; ++id)
    agents.push_back(std::make_unique<Process>(
        agent(76, id, {"--qos", qos("paper_delay"), "--security", sec("uav" + std::to_string(id))}),
        log("agent" + std::to_string(id))));
  ASSERT_EQ(run(secureGround(76, "dds"), "ground"), 0);
  expectCleanRun("dds");
  for (auto& a : agents) EXPECT_EQ(a->wait(30s).value_or(-1), 0) << a->output();
}

// An expired certificate cannot even make a participant; a revoked one (whose holder dropped the
// CRL) is refused by everyone else: the run never gets UAV 2 and fails naming it.
TEST_F(DdsSecurity, ExpiredAndRevokedCertificatesAreRefused) {
  ASSERT_EQ(run({source("deploy/security/make_keys.sh"), "--expired", "uav9", keys.string()}, "expire"), 0);
  Process expired(agent(77, 1, {"--security", sec("uav9")}), log("expired"));
  const auto code = expired.wait(60s);
  ASSERT_TRUE(code.has_value()) << expired.output();
  EXPECT_EQ(*code, 2) << expired.output();
  EXPECT_NE(expired.output().find("--security " + sec("uav9")), std::string::npos) << expired.output();

  ASSERT_EQ(run({source("deploy/security/make_keys.sh"), "--revoke", "uav2", keys.string()}, "revoke"), 0);
  fs::remove(keys / "uav2" / "crl.pem");
  Process revoked(agent(77, 2, {"--security", sec("uav2")}, false), log("revoked"));
  std::vector<std::unique_ptr<Process>> others;
  for (int id : {1, 3, 4, 5})
    others.push_back(std::make_unique<Process>(
        agent(77, id, {"--qos", qos("paper_delay"), "--security", sec("uav" + std::to_string(id))}),
        log("agent" + std::to_string(id))));
  ASSERT_EQ(run(secureGround(77, "dds", {"--timeout-s", "8"}), "ground"), 1);
  const auto status = readJsonFile(dir / "dds/run_status.json");
  EXPECT_EQ(status["completed"], false);
  EXPECT_EQ(status["missing_ids"], nlohmann::json::array({2})) << output("ground");
  EXPECT_FALSE(tookMission(revoked)) << revoked.output();
}

}  // namespace
}  // namespace skein::test
