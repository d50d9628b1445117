// The fleet file, read as strictly as a scenario (skein/yaml_fields.hpp): unknown keys, wrong
// types and values out of range are refused naming the file, the key and the value.
#include <algorithm>
#include <map>
#include <regex>
#include <set>
#include <stdexcept>

#include "skein/fleet/fleet.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/scenario/yaml_fields.hpp"

namespace skein::fleet {

namespace {

using namespace skein::yaml_fields;

const std::vector<std::string> kTopKeys = {"scenario", "run_id",   "domain",     "transport", "qos",
                                           "clock",    "security", "bin_dir",    "agent_args",
                                           "ground",   "hosts",    "discovery_server"};
const std::vector<std::string> kHostKeys = {"name", "ssh", "netns", "address", "bin_dir", "transport", "uavs"};

// A name a shell, a file name and an ssh command line take as it is.
std::string plainWord(const Ctx& ctx, const Field& f, const char* what) {
  const std::string s = parseString(ctx, f);
  static const std::regex ok("[A-Za-z0-9_][A-Za-z0-9_.@:%+-]*");
  if (!std::regex_match(s, ok))
    ctx.bad(f, std::string("expected ") + what + " of letters, digits and _.@:%+- (not starting with '-')");
  return s;
}

std::vector<std::string> stringList(const MapView& m, const char* key) {
  std::vector<std::string> out;
  if (const Field* f = m.find(key))
    for (const Field& el : parseList(m.ctx(), *f, true)) out.push_back(parseString(m.ctx(), el));
  return out;
}

std::string optionalString(const MapView& m, const char* key, const std::string& fallback = "") {
  const Field* f = m.find(key);
  return f ? parseString(m.ctx(), *f) : fallback;
}

// Host names in order, for messages: "gs, a, b".
std::string hostNames(const Fleet& fl) {
  std::string s;
  for (const FleetHost& h : fl.hosts) s += (s.empty() ? "" : ", ") + h.name;
  return s;
}

FleetHost parseHost(const Ctx& ctx, const Field& f, std::map<int, std::string>& placed) {
  const MapView m(ctx, f, kHostKeys, false);
  FleetHost h;
  h.name = plainWord(ctx, m.require("name"), "a host name");
  h.ssh = m.find("ssh") ? plainWord(ctx, *m.find("ssh"), "an ssh target") : h.name;
  h.netns = m.find("netns") ? plainWord(ctx, *m.find("netns"), "a hosts.sh host") : h.name;
  h.address = m.find("address") ? plainWord(ctx, *m.find("address"), "an address") : "";
  h.bin_dir = optionalString(m, "bin_dir");
  h.transport = optionalString(m, "transport");
  if (const Field* u = m.find("uavs")) {
    for (const Field& el : parseList(ctx, *u, true)) {
      const int id = parseInt(ctx, el, Range::nonNegative());
      const auto [it, fresh] = placed.emplace(id, h.name);
      if (!fresh) ctx.bad(el, "UAV " + std::to_string(id) + " is already on host '" + it->second + "'");
      h.uavs.push_back(id);
    }
  }
  return h;
}

void parseGround(const MapView& top, Fleet& fl) {
  const MapView g = top.map("ground", {"host", "out", "args"});
  const Field& host = g.require("host");
  fl.ground.host = parseString(top.ctx(), host);
  fl.ground.out = g.string("out");
  fl.ground.args = stringList(g, "args");
  const bool known = std::any_of(fl.hosts.begin(), fl.hosts.end(),
                                 [&](const FleetHost& h) { return h.name == fl.ground.host; });
  if (!known) top.ctx().bad(host, "expected the name of a host in 'hosts' (" + hostNames(fl) + ")");
}

void parseDiscoveryServer(const MapView& top, Fleet& fl) {
  if (!top.find("discovery_server")) return;
  const MapView d = top.map("discovery_server", {"host", "address", "port", "server_id", "program"});
  FleetDiscoveryServer s;
  const Field& host = d.require("host");
  s.host = parseString(top.ctx(), host);
  if (!std::any_of(fl.hosts.begin(), fl.hosts.end(), [&](const FleetHost& h) { return h.name == s.host; }))
    top.ctx().bad(host, "expected the name of a host in 'hosts' (" + hostNames(fl) + ")");
  s.address = plainWord(top.ctx(), d.require("address"), "an address");
  d.integer("port", s.port, Range::closed(1, 65535));
  d.integer("server_id", s.server_id, Range::closed(0, 255));
  s.program = optionalString(d, "program", s.program);
  fl.discovery_server = s;
}

Fleet parseDocument(const Ctx& ctx, const YAML::Node& root) {
  const MapView top(ctx, Field{root, root.Mark(), ""}, kTopKeys, false);
  Fleet fl;
  fl.source = ctx.source();
  fl.scenario = top.string("scenario");
  const Field& run = top.require("run_id");
  fl.run_id = parseUint64(ctx, run);
  if (fl.run_id == 0) ctx.bad(run, "expected a run id of at least 1 (skein-ground --run-id)");
  fl.domain = top.integer("domain", Range::closed(0, 231));
  fl.transport = top.string("transport");
  fl.qos = optionalString(top, "qos");
  if (const Field* c = top.find("clock")) {
    fl.clock = parseString(ctx, *c);
    if (fl.clock != "lockstep" && fl.clock != "realtime") ctx.bad(*c, "expected lockstep or realtime");
  }
  fl.security_dir = optionalString(top, "security");
  fl.bin_dir = optionalString(top, "bin_dir");
  fl.agent_args = stringList(top, "agent_args");
  std::map<int, std::string> placed;  // UAV id -> host
  std::set<std::string> names;
  const Field& hosts = top.require("hosts");
  const std::vector<Field> list = parseList(ctx, hosts, false);
  if (list.empty()) ctx.bad(hosts, "expected a list of at least one host");
  for (const Field& h : list) {
    fl.hosts.push_back(parseHost(ctx, h, placed));
    if (!names.insert(fl.hosts.back().name).second)
      ctx.fail("key '" + h.path + ".name': value '" + fl.hosts.back().name + "': a second host of that name",
               h.mark);
  }
  if (placed.empty()) ctx.bad(hosts, "expected at least one UAV id in a host's 'uavs'");
  parseGround(top, fl);
  parseDiscoveryServer(top, fl);
  return fl;
}

std::string idList(const std::vector<int>& ids) {
  std::string s;
  for (int id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
  return s;
}

}  // namespace

const FleetHost& Fleet::host(const std::string& name) const {
  for (const FleetHost& h : hosts)
    if (h.name == name) return h;
  throw std::out_of_range(source + ": no host '" + name + "'");
}

std::vector<int> Fleet::uavIds() const {
  std::vector<int> ids;
  for (const FleetHost& h : hosts) ids.insert(ids.end(), h.uavs.begin(), h.uavs.end());
  std::sort(ids.begin(), ids.end());
  return ids;
}

Fleet parseFleet(const std::string& yaml_text, const std::string& source) {
  return parseDocumentText(yaml_text, source, parseDocument);
}

Fleet loadFleetFile(const std::string& path) { return parseFleet(readDocumentFile(path, "fleet file"), path); }

void checkFleetAgainstScenario(const Fleet& fleet, const std::vector<int>& scenario_ids) {
  const std::vector<int> have = fleet.uavIds();
  std::vector<int> want = scenario_ids, missing, extra;
  std::sort(want.begin(), want.end());
  std::set_difference(want.begin(), want.end(), have.begin(), have.end(), std::back_inserter(missing));
  std::set_difference(have.begin(), have.end(), want.begin(), want.end(), std::back_inserter(extra));
  std::string why;
  if (!missing.empty()) why += "the scenario's UAVs " + idList(missing) + " are on no host";
  if (!extra.empty()) why += (why.empty() ? "" : "; ") + std::string("UAVs ") + idList(extra) + " are not in " + fleet.scenario;
  if (!why.empty()) throw ScenarioError(fleet.source + ": key 'hosts': " + why);
}

}  // namespace skein::fleet
