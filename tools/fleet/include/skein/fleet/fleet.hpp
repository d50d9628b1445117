#pragma once
// A fleet file (YAML): which UAV ids run on which host, how each host is reached (an ssh target,
// or a deploy/hosts.sh namespace host for a test bed on one machine), and what every process of
// one run is given (transport profile, QoS file, domain, run id, security directory, binaries).
// skein-fleet reads it and starts the ground station and the agents; the command lines it runs
// are made here, pure (tested without starting anything).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace skein::fleet {

struct FleetHost {
  std::string name;       // the fleet's name of the host (ground.host names one)
  std::string ssh;        // ssh target (user@address); default: name
  std::string netns;      // deploy/hosts.sh host (h1, h2, ...); default: name
  std::string address;    // its IP address, for the reader and the discovery server ("" unknown)
  std::string bin_dir;    // where skein-agent and skein-ground are on it; default: the fleet's
  std::string transport;  // --dds of its processes; default: the fleet's
  std::vector<int> uavs;  // the UAV ids flown there
};

struct FleetGround {
  std::string host;               // a FleetHost's name
  std::string out;                // skein-ground --out on that host
  std::vector<std::string> args;  // more skein-ground options, verbatim
};

// A Fast DDS discovery server started before the rest (transport profiles of the fleet then point
// at it: deploy/dds/discovery-server.xml).
struct FleetDiscoveryServer {
  std::string host;
  std::string address;  // -l: where it listens
  int port = 11811;     // -p
  int server_id = 0;    // -i (0: the GUID prefix deploy/dds/discovery-server.xml names)
  std::string program = "fast-discovery-server";
};

struct Fleet {
  std::string source;        // the file read, for messages
  std::string scenario;      // skein-ground --scenario (on the ground station's host)
  std::uint64_t run_id = 0;  // --run-id of every process: the run's agents join it only
  int domain = 0;
  std::string transport;     // --dds (a host may override it)
  std::string qos;           // --qos ("": the programs' default)
  std::string clock = "lockstep";
  std::string security_dir;  // a make_keys.sh OUTDIR: DIR/ground, DIR/uav<id> ("": unsecured)
  std::string bin_dir;       // "": the directory skein-fleet itself is in
  std::vector<std::string> agent_args;  // more skein-agent options, verbatim, for every agent
  FleetGround ground;
  std::optional<FleetDiscoveryServer> discovery_server;
  std::vector<FleetHost> hosts;

  const FleetHost& host(const std::string& name) const;  // throws std::out_of_range
  std::vector<int> uavIds() const;                       // ascending
};

// Reads and validates a fleet file. Throws skein::ScenarioError naming the file, the key, the
// value and what was expected (unknown keys, a UAV id on two hosts, a ground host that is not
// listed, ...).
Fleet loadFleetFile(const std::string& path);
Fleet parseFleet(const std::string& yaml_text, const std::string& source);

// The fleet against the scenario's UAV ids: every id on exactly one host. Throws ScenarioError
// naming the fleet file, key 'hosts' and the ids missing or extra.
void checkFleetAgainstScenario(const Fleet& fleet, const std::vector<int>& scenario_ids);

}  // namespace skein::fleet
