// The distributed system across hosts: the ground station on one network namespace of
// deploy/hosts.sh's test bed, five agents spread over three others, each host its own IP stack
// on a bridge with no route out. Lockstep runs equal skein-sim's bit for bit with each discovery
// setup (multicast lan.xml, unicast initial peers, a discovery server on a host of its own); the
// traffic crossed the bridge (captured there) and none of it reached a real interface of the
// root namespace (captured there). Link faults (a host's cable pulled, then plugged back or not)
// in realtime. Root only: elsewhere every test skips saying why. Domains 95 .. 99.
#include "hosts_fixture.hpp"

namespace skein::test {
namespace {

// Which UAVs fly on which host: h1 is the ground station's, h5 the discovery server's.
const std::vector<std::pair<int, int>> kAgentHosts = {{1, 2}, {2, 2}, {3, 3}, {4, 3}, {5, 4}};

class DdsHosts : public DdsRun {
 protected:
  std::string runId(int domain) const { return std::to_string(9000 + domain); }

  // The agents, each on its host, started by hand as a user would (same --run-id).
  std::vector<std::unique_ptr<Process>> startAgents(const HostsBed& bed, int domain, std::vector<std::string> extra) {
    std::vector<std::unique_ptr<Process>> out;
    for (const auto& [id, host] : kAgentHosts)
      out.push_back(std::make_unique<Process>(bed.on(host, agent(domain, id, extra)),
                                              log("agent" + std::to_string(id))));
    return out;
  }

  // One capture per real interface of the root namespace: anything of the bed's subnet or on
  // this domain's DDS ports.
  std::vector<std::unique_ptr<Capture>> captureRoot(int domain) {
    const int base = 7400 + 250 * domain;
    const std::string filter = "net 10.77.0.0/16 or udp portrange " + std::to_string(base) + "-" +
                               std::to_string(base + 249);
    std::vector<std::unique_ptr<Capture>> out;
    for (const std::string& iface : realInterfaces()) {
      out.push_back(std::make_unique<Capture>(std::vector<std::string>{}, iface, filter, dir / ("root_" + iface + ".pcap")));
      EXPECT_TRUE(out.back()->started()) << iface << ": " << out.back()->output();
    }
    return out;
  }

  static void expectNothingLeftTheBed(std::vector<std::unique_ptr<Capture>>& root) {
    for (auto& c : root) {
      ASSERT_TRUE(c->stop()) << c->output();
      EXPECT_EQ(c->count(), 0) << "packets of the test bed on a real interface: " << c->output();
    }
  }

  // User data (RTPS user-traffic ports are odd: 7411 + 250 d + 2 pid, multicast 7401 + 250 d;
  // discovery's are even) from the ground station's host to host h.
  static std::string userDataFromGroundTo(const HostsBed& bed, int h) {
    return "udp and src host " + bed.address(1) + " and dst host " + bed.address(h) + " and (udp[2:2] & 1 == 1)";
  }

  // What a profile sends to multicast groups on the bridge.
  struct Multicast {
    bool discovery = false;  // SPDP (lan.xml)
    bool ticks = false;      // the lockstep ticks to skein.multicast.tick's group, 239.255.0.2
  };
  static constexpr const char* kTickGroup = "239.255.0.2";

  // paper_arrow, lockstep, paper_delay seed 7, across the hosts with `profile`; bitwise
  // skein-sim's, carried over the bridge (UDP: the ticks, at least one user-data packet a step
  // from the ground station to each agent host, or to the tick group), nothing outside it.
  void flyAcrossHosts(HostsBed& bed, int domain, const std::string& profile, Multicast multicast) {
    ASSERT_EQ(run({bin("skein-sim"), "--scenario", kArrow, "--qos", qos("paper_delay"), "--delay-seed", "7",
                   "--out", (dir / "sim").string(), "--quiet", "--no-plots"},
                  "sim"),
              0);
    auto root = captureRoot(domain);
    Capture bridge(bed.onSwitch({}), "br0", "", dir / "bridge.pcap");
    ASSERT_TRUE(bridge.started()) << bridge.output();
    const std::vector<std::string> dds = {"--dds", profile, "--qos", qos("paper_delay"), "--run-id", runId(domain)};
    auto agents = startAgents(bed, domain, dds);
    std::vector<std::string> extra = dds;
    extra.insert(extra.end(), {"--delay-seed", "7", "--quiet"});
    ASSERT_EQ(run(bed.on(1, ground(domain, "dds", extra)), "ground"), 0);
    for (auto& a : agents) EXPECT_EQ(a->wait(30s), std::optional<int>(0)) << a->output();
    const Log sim = readLog(dir / "sim/log.csv"), hosts = readLog(dir / "dds/log.csv");
    ASSERT_EQ(sim.size(), 2000u);
    EXPECT_EQ(bitwiseDifferences(sim, hosts), 0) << "across hosts: bit for bit skein-sim's run";
    expectExact(readJsonFile(dir / "dds/run_status.json"));
    ASSERT_TRUE(bridge.stop()) << bridge.output();
    const long ticks = bridge.count("udp and src host " + bed.address(1) + " and dst host " + kTickGroup +
                                    " and (udp[2:2] & 1 == 1)");
    for (int h : {2, 3, 4})
      EXPECT_GE(bridge.count(userDataFromGroundTo(bed, h)), multicast.ticks ? 1 : 400)
          << "host h" << h << ": the run's data did not cross the bridge (shared memory?)";
    // Nearly a tick a step to the group (398 of 400 measured with the discovery server: the first
    // ticks may still go to each agent while the readers' group locators are being learned).
    if (multicast.ticks) EXPECT_GE(ticks, 360) << "the ticks did not go to the group";
    else EXPECT_EQ(ticks, 0) << "ticks to a group with a profile that names none";
    // (IGMP: the hosts joining the tick group.)
    const long discovery =
        bridge.count(std::string("dst net 224.0.0.0/4 and not igmp and not dst host ") + kTickGroup);
    if (multicast.discovery) EXPECT_GT(discovery, 0) << "multicast discovery";
    else EXPECT_EQ(discovery, 0) << "multicast discovery on the bridge with a unicast-discovery profile";
    expectNothingLeftTheBed(root);
  }
};

#define SKIP_WITHOUT_BED(bed, hosts)                     \
  if (const auto why = (bed).up(hosts)) GTEST_SKIP() << *why

// (a) deploy/dds/lan.xml as shipped: SIMPLE discovery over multicast, the ticks to a group
// (inside the bridge only).
TEST_F(DdsHosts, LockstepAcrossHostsWithLanProfileMatchesSkeinSim) {
  HostsBed bed("skt95", 95, dir);
  SKIP_WITHOUT_BED(bed, 4);
  flyAcrossHosts(bed, 95, source("deploy/dds/lan.xml"), {true, true});
}

// (b) deploy/dds/hosts-peers.xml: every host listed as a unicast initial peer, no multicast.
TEST_F(DdsHosts, LockstepAcrossHostsWithInitialPeersMatchesSkeinSim) {
  HostsBed bed("skt96", 96, dir);
  SKIP_WITHOUT_BED(bed, 4);
  flyAcrossHosts(bed, 96, bed.profile("hosts-peers.xml"), {false, false});
}

// (c) deploy/dds/hosts-discovery-server.xml: the discovery server on a host of its own (h5), the
// ticks to a group.
TEST_F(DdsHosts, LockstepAcrossHostsWithDiscoveryServerOnItsOwnHostMatchesSkeinSim) {
  const std::string server = "/usr/bin/fast-discovery-server";
  if (!fs::exists(server)) GTEST_SKIP() << server << " not installed (Debian fastdds-tools)";
  HostsBed bed("skt97", 97, dir);
  SKIP_WITHOUT_BED(bed, 5);
  Process ds(bed.on(5, {server, "-i", "0", "-l", bed.address(5), "-p", "11811"}), log("server"));
  flyAcrossHosts(bed, 97, bed.profile("hosts-discovery-server.xml"), {false, true});
  EXPECT_FALSE(ds.code().has_value()) << "the discovery server ended: " << ds.output();
  ds.signal(SIGINT);  // fast-discovery-server removes its /dev/shm segments on SIGINT only
  ds.wait(5s);
}

}  // namespace
}  // namespace skein::test
