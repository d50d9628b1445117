#include "skein/fleet/fleet_commands.hpp"

#include <algorithm>

namespace skein::fleet {

namespace {

std::string binDir(const Fleet& fl, const FleetHost& h, const LaunchSettings& s) {
  if (!h.bin_dir.empty()) return h.bin_dir;
  return fl.bin_dir.empty() ? s.own_bin_dir : fl.bin_dir;
}

std::string transportOf(const Fleet& fl, const FleetHost& h) {
  return h.transport.empty() ? fl.transport : h.transport;
}

// What every process of the run shares: the domain, the run, the transport, the model.
void common(const Fleet& fl, const FleetHost& h, std::vector<std::string>& a) {
  a.insert(a.end(), {"--domain", std::to_string(fl.domain), "--run-id", std::to_string(fl.run_id), "--dds",
                     transportOf(fl, h)});
  if (!fl.qos.empty()) a.insert(a.end(), {"--qos", fl.qos});
}

std::vector<std::string> groundProgram(const Fleet& fl, const FleetHost& h, const LaunchSettings& s) {
  std::vector<std::string> a = {binDir(fl, h, s) + "/skein-ground", "--scenario", fl.scenario, "--out",
                                fl.ground.out, "--clock", fl.clock};
  common(fl, h, a);
  if (!fl.security_dir.empty()) a.insert(a.end(), {"--security", fl.security_dir + "/ground"});
  a.insert(a.end(), fl.ground.args.begin(), fl.ground.args.end());
  return a;
}

std::vector<std::string> agentProgram(const Fleet& fl, const FleetHost& h, int id, const LaunchSettings& s) {
  std::vector<std::string> a = {binDir(fl, h, s) + "/skein-agent", "--id", std::to_string(id)};
  common(fl, h, a);
  if (!fl.security_dir.empty()) a.insert(a.end(), {"--security", fl.security_dir + "/uav" + std::to_string(id)});
  a.insert(a.end(), fl.agent_args.begin(), fl.agent_args.end());
  return a;
}

// The program's command line as this machine runs it in `mode`.
std::vector<std::string> wrap(const FleetHost& h, const std::vector<std::string>& program, const LaunchSettings& s) {
  std::vector<std::string> argv;
  switch (s.mode) {
    case LaunchMode::kLocal:
      return program;
    case LaunchMode::kNetns:
      argv = {s.hosts_script, "run", "--prefix", s.netns_prefix, h.netns};
      break;
    case LaunchMode::kSsh:
      // BatchMode: never a password prompt. -tt: the remote program has a terminal, so that the
      // launcher's ssh ending (a stop, a crash) hangs it up (SIGHUP) instead of leaving it running.
      argv = {"ssh", "-tt", "-o", "BatchMode=yes"};
      argv.insert(argv.end(), s.ssh_options.begin(), s.ssh_options.end());
      argv.insert(argv.end(), {h.ssh, "--", "exec " + shellLine(program)});
      return argv;
  }
  argv.insert(argv.end(), program.begin(), program.end());
  return argv;
}

}  // namespace

const char* toString(LaunchMode mode) {
  switch (mode) {
    case LaunchMode::kLocal: return "local";
    case LaunchMode::kNetns: return "netns";
    case LaunchMode::kSsh: return "ssh";
  }
  return "?";
}

std::vector<LaunchCommand> fleetCommands(const Fleet& fl, const LaunchSettings& s) {
  std::vector<LaunchCommand> out;
  auto add = [&](const std::string& role, const FleetHost& h, int id, std::vector<std::string> program) {
    std::vector<std::string> argv = wrap(h, program, s);
    out.push_back({role, h.name, id, std::move(program), std::move(argv)});
  };
  if (fl.discovery_server) {
    const FleetDiscoveryServer& d = *fl.discovery_server;
    add("discovery-server", fl.host(d.host), -1,
        {d.program, "-i", std::to_string(d.server_id), "-l", d.address, "-p", std::to_string(d.port)});
  }
  const FleetHost& g = fl.host(fl.ground.host);
  add("ground", g, -1, groundProgram(fl, g, s));
  for (const FleetHost& h : fl.hosts) {
    std::vector<int> ids = h.uavs;
    std::sort(ids.begin(), ids.end());
    for (int id : ids) add("uav" + std::to_string(id), h, id, agentProgram(fl, h, id, s));
  }
  return out;
}

std::string shellQuote(const std::string& w) {
  const bool plain = !w.empty() && std::all_of(w.begin(), w.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           std::string("_@%+=:,./-").find(c) != std::string::npos;
  });
  if (plain) return w;
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string shellLine(const std::vector<std::string>& argv) {
  std::string s;
  for (const std::string& w : argv) s += (s.empty() ? "" : " ") + shellQuote(w);
  return s;
}

}  // namespace skein::fleet
