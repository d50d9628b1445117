#pragma once
// The test bed of hosts (deploy/hosts.sh) for the integration tests of test_dds_hosts.cpp: the
// hosts are network namespaces on a bridge of their own, made by the test and removed by the
// bed's destructor whatever the outcome; packet captures (tcpdump) in the root namespace and on
// the bridge, counted afterwards. Needs root: where namespaces cannot be made, up() says why and
// the test skips.
#include <net/if.h>

#include <cctype>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "dds_run_fixture.hpp"

namespace skein::test {

inline const std::string kHostsScript = source("deploy/hosts.sh");
inline const char* kTcpdump = "/usr/bin/tcpdump";

// Runs argv to its end (logged to `log`); its exit code, -1 if it did not end within `limit`.
inline int runTool(const std::vector<std::string>& argv, const fs::path& log, std::chrono::seconds limit = 30s) {
  Process p(argv, log);
  return p.wait(limit).value_or(-1);
}

// A test bed of `hosts` hosts named prefix-h1 .. prefix-hN, addresses 10.77.net.i.
class HostsBed {
 public:
  HostsBed(std::string prefix, int net, fs::path dir) : prefix_(std::move(prefix)), net_(net), dir_(std::move(dir)) {}
  ~HostsBed() {
    if (up_) runTool({kHostsScript, "--prefix", prefix_, "down"}, dir_ / "hosts_down.log");
  }
  HostsBed(const HostsBed&) = delete;
  HostsBed& operator=(const HostsBed&) = delete;

  // nullopt: the bed is up. Otherwise why it cannot be (the test skips with it).
  std::optional<std::string> up(int hosts) {
    if (!fs::exists(kTcpdump)) return std::string(kTcpdump) + " is not installed (Debian tcpdump)";
    // A bed left by a crashed run of this test goes first.
    runTool({kHostsScript, "--prefix", prefix_, "down"}, dir_ / "hosts_down_before.log");
    const fs::path log = dir_ / "hosts_up.log";
    const int code = runTool({kHostsScript, "--prefix", prefix_, "--net", std::to_string(net_), "--hosts",
                              std::to_string(hosts), "up"},
                             log);
    up_ = true;  // whatever it made is removed
    if (code == 0) return std::nullopt;
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return "deploy/hosts.sh up exited " + std::to_string(code) + ": " + text;
  }
  // argv run inside host h (1-based): the Process's pid is the program's.
  std::vector<std::string> on(int h, std::vector<std::string> argv) const {
    std::vector<std::string> a = {kHostsScript, "--prefix", prefix_, "run", "h" + std::to_string(h)};
    a.insert(a.end(), argv.begin(), argv.end());
    return a;
  }
  std::vector<std::string> onSwitch(std::vector<std::string> argv) const {
    std::vector<std::string> a = {kHostsScript, "--prefix", prefix_, "switch"};
    a.insert(a.end(), argv.begin(), argv.end());
    return a;
  }
  int link(const char* cut_or_restore, int h) const {
    return runTool({kHostsScript, "--prefix", prefix_, cut_or_restore, "h" + std::to_string(h)},
                   dir_ / (std::string(cut_or_restore) + ".log"));
  }
  std::string address(int h) const { return "10.77." + std::to_string(net_) + "." + std::to_string(h); }
  std::string subnet() const { return "10.77." + std::to_string(net_) + ".0/24"; }
  // A profile of deploy/dds/ with the test bed's default addresses (10.77.77.x) made this bed's.
  std::string profile(const std::string& name) const {
    std::ifstream in(source("deploy/dds/" + name));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string from = "10.77.77.", to = "10.77." + std::to_string(net_) + ".";
    for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
      text.replace(at, from.size(), to);
    const fs::path p = dir_ / (prefix_ + "-" + name);
    std::ofstream(p) << text;
    return p.string();
  }

 private:
  std::string prefix_;
  int net_;
  fs::path dir_;
  bool up_ = false;
};

// A packet capture to a file (tcpdump -w), started before the run and stopped by stop().
class Capture {
 public:
  Capture(std::vector<std::string> prefix_argv, const std::string& iface, const std::string& filter,
          const fs::path& file)
      : file_(file), process_(argv(std::move(prefix_argv), iface, filter, file), fs::path(file).concat(".log")) {}
  // Whether tcpdump is capturing (it says "listening on" once its filter is in place).
  bool started(std::chrono::seconds limit = 20s) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (process_.output().find("listening on") == std::string::npos) {
      if (std::chrono::steady_clock::now() >= deadline || process_.code()) return false;
      std::this_thread::sleep_for(20ms);
    }
    return true;
  }
  // Stops it (SIGINT: it writes out what it holds); false if it did not end.
  bool stop() {
    process_.signal(SIGINT);
    return process_.wait(20s).has_value();
  }
  // Packets in the capture that match `filter` (tcpdump -r), -1 if the file cannot be read.
  long count(const std::string& filter = "") const {
    const fs::path out = fs::path(file_).concat(".count");
    std::vector<std::string> a = {kTcpdump, "-r", file_.string(), "-n"};
    if (!filter.empty()) a.push_back(filter);
    if (runTool(a, out) != 0) return -1;
    std::ifstream in(out);
    long n = 0;
    // A packet's line starts with its time stamp (HH:MM:SS.us, IPv4, IPv6 or ARP alike); tcpdump's
    // own lines ("reading from file ...") do not.
    for (std::string line; std::getline(in, line);)
      if (line.size() > 8 && std::isdigit(static_cast<unsigned char>(line[0])) && line[2] == ':') ++n;
    return n;
  }
  std::string output() const { return process_.output(); }

 private:
  static std::vector<std::string> argv(std::vector<std::string> a, const std::string& iface, const std::string& filter,
                                       const fs::path& file) {
    for (const std::string& s : {std::string(kTcpdump), std::string("-i"), iface, std::string("-n"),
                                 std::string("-U"), std::string("-w"), file.string(), filter})
      a.push_back(s);
    return a;
  }
  fs::path file_;
  Process process_;
};

// The root namespace's interfaces that are up, but loopback (the "real" ones).
inline std::vector<std::string> realInterfaces() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator("/sys/class/net")) {
    const std::string name = e.path().filename().string();
    if (name == "lo") continue;
    std::ifstream in(e.path() / "flags");
    unsigned long flags = 0;
    in >> std::hex >> flags;
    if ((flags & IFF_UP) != 0 && (flags & IFF_LOOPBACK) == 0) out.push_back(name);
  }
  return out;
}

}  // namespace skein::test
