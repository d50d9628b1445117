#include "bench_e2e.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <thread>

#include "skein/run_output.hpp"

namespace skein::bench {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// /proc/<pid>/stat: parent pid and CPU seconds (user + system).
bool readStat(int pid, int& ppid, double& cpu_s) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(f, text)) return false;
  const auto close = text.rfind(')');  // the command may hold spaces
  if (close == std::string::npos) return false;
  std::istringstream in(text.substr(close + 2));
  std::string field;
  std::vector<std::string> v;
  while (in >> field) v.push_back(field);
  if (v.size() < 13) return false;  // state ppid ... utime(12) stime(13), counted from state
  ppid = std::stoi(v[1]);
  static const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
  cpu_s = (std::stod(v[11]) + std::stod(v[12])) / tick;
  return true;
}

// Peak resident set (VmHWM) of a process, in MB; 0 when gone.
double peakRssMb(int pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}

struct RunResult {
  int exit_code = -1;
  double wall_s = 0;
  double cpu_total_s = 0;             // the ground station and every agent, whole run
  std::vector<std::pair<double, double>> cpu_at;  // (seconds since launch, CPU seconds so far)
  std::map<int, double> agent_rss_mb;  // pid -> peak RSS
  double ground_rss_mb = 0;
};

// Runs skein-ground (which spawns the agents) in a process group of its own, sampling the CPU
// and peak RSS of it and its children every 0.25 s. After `limit` the whole group is killed;
// nothing of the group is left when this returns.
RunResult runGround(const std::vector<std::string>& argv, const fs::path& log, double limit_s) {
  RunResult r;
  const auto t0 = Clock::now();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    setpgid(0, 0);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  setpgid(pid, pid);  // also from here: no race with the first kill
  bool killed = false;
  for (;;) {
    int status = 0;
    rusage ru{};
    const pid_t w = wait4(pid, &status, WNOHANG, &ru);
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    if (w == pid) {
      r.wall_s = t;
      r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      r.cpu_total_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                      1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
      break;
    }
    // The group's CPU so far and its agents' peak RSS.
    double cpu = 0;
    int ppid = 0;
    double c = 0;
    if (readStat(pid, ppid, c)) cpu += c;
    r.ground_rss_mb = std::max(r.ground_rss_mb, peakRssMb(pid));
    if (DIR* d = opendir("/proc")) {
      while (dirent* e = readdir(d)) {
        const int p = std::atoi(e->d_name);
        if (p <= 0 || p == pid || !readStat(p, ppid, c) || ppid != pid) continue;
        cpu += c;
        const double rss = peakRssMb(p);
        if (rss > 0) r.agent_rss_mb[p] = std::max(r.agent_rss_mb[p], rss);
      }
      closedir(d);
    }
    r.cpu_at.emplace_back(t, cpu);
    if (!killed && t > limit_s) {
      spdlog::warn("{} still running after {:.0f} s: stopping it", log.string(), limit_s);
      kill(-pid, SIGTERM);
      killed = true;
    } else if (killed && t > limit_s + 3) {
      kill(-pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  kill(-pid, SIGKILL);  // whatever of the group is left (normally nothing)
  return r;
}

// CPU seconds of the group between two moments since launch, from the samples.
double cpuBetween(const RunResult& r, double from_s, double to_s) {
  auto at = [&](double t) {
    double v = 0;
    for (const auto& [ts, cpu] : r.cpu_at)
      if (ts <= t) v = cpu;
    return v;
  };
  return std::max(0.0, at(to_s) - at(from_s));
}

struct DdsRun {
  json row;   // what bench.json gets
  bool ok = false;
};

// One lockstep run of `scenario` with `agents` agents; `discovery` "simple" or "server";
// `exchange` "relayed" or "direct".
DdsRun runOne(const E2eOptions& o, const std::string& scenario, int agents, const std::string& discovery,
              const std::string& exchange, int domain, const std::string& name) {
  DdsRun run;
  const fs::path out = fs::path(o.work_dir) / name;
  fs::remove_all(out);
  std::string dds = o.deploy_dir + "/dds/loopback.xml";
  pid_t server = -1;
  if (discovery == "server") {
    // A copy of the profile with a port of this run's own, and a server for it.
    std::ifstream in(o.deploy_dir + "/dds/discovery-server.xml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const int port = 11900 + domain;
    const auto pos = text.find("<port>11811</port>");
    if (pos == std::string::npos) throw std::runtime_error("discovery-server.xml: no <port>11811</port>");
    text.replace(pos, 18, "<port>" + std::to_string(port) + "</port>");
    dds = (fs::path(o.work_dir) / (name + "_ds.xml")).string();
    std::ofstream(dds) << text;
    server = fork();
    if (server == 0) {
      setpgid(0, 0);
      const int fd = open((fs::path(o.work_dir) / (name + "_server.log")).c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
      }
      const std::string p = std::to_string(port);
      execl("/usr/bin/fast-discovery-server", "fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p",
            p.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    if (server > 0) setpgid(server, server);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  const double limit_s = 60 + 3.0 * agents;
  RunResult r;
  try {
    r = runGround({o.bin_dir + "/skein-ground", "--spawn", "--clock", "lockstep", "--scenario", scenario, "--qos",
                   o.deploy_dir + "/qos/paper_delay.xml", "--dds", dds, "--domain", std::to_string(domain), "--out",
                   out.string(), "--no-plots", "--quiet", "--timeout-s", std::to_string(30 + agents),
                   "--plan-exchange", exchange,
                   // A loaded 2-core machine may starve one of 50 agents for seconds: the
                   // benchmark measures speed, the default 3 s loss detection is tested elsewhere.
                   "--heartbeat-timeout-s", "10", "--step-timeout-s", "30"},
                  fs::path(o.work_dir) / (name + ".log"), limit_s);
  } catch (...) {
    if (server > 0) {
      kill(-server, SIGKILL);
      waitpid(server, nullptr, 0);
    }
    throw;
  }
  if (server > 0) {
    kill(-server, SIGTERM);
    waitpid(server, nullptr, 0);
  }
  const json status = readJsonFile(out / "run_status.json");
  const json summary = readJsonFile(out / "summary.json");
  std::vector<double> rss;
  for (const auto& [p, mb] : r.agent_rss_mb) rss.push_back(mb);
  double rss_mean = 0;
  for (double v : rss) rss_mean += v / static_cast<double>(rss.size());
  json row = {{"n", agents}, {"discovery", discovery}, {"plan_exchange", exchange},
              {"exit_code", r.exit_code}, {"wall_s", r.wall_s},
              {"cpu_s_total", r.cpu_total_s}, {"ground_rss_mb", r.ground_rss_mb},
              {"rss_mb_per_agent", rss_mean}, {"rss_mb_max", rss.empty() ? 0.0 : *std::max_element(rss.begin(), rss.end())},
              {"agents_sampled", static_cast<int>(rss.size())}};
  run.ok = r.exit_code == 0 && status.is_object() && status.value("completed", false);
  if (status.is_object() && status.contains("timings")) {
    const json& t = status["timings"];
    const double startup = t.value("startup_s", 0.0), steps_wall = t.value("steps_wall_s", 0.0);
    // Steps done: every agent's rows (a run that failed midway did fewer than the scenario's).
    const int steps = agents > 0 ? status.value("telemetry_rows", 0) / agents : 0;
    row["startup_s"] = startup;
    row["steps_wall_s"] = steps_wall;
    row["steps"] = steps;
    row["steps_per_s"] = steps_wall > 0 ? steps / steps_wall : 0.0;
    row["step_latency_us"] = t["step_latency_us"];
    row["delivery_latency_us"] = t["delivery_latency_us"];
    // The steps' CPU only (start-up apart), from the 0.25 s samples.
    const double cpu_steps = cpuBetween(r, startup, startup + steps_wall);
    row["cpu_s_steps"] = cpu_steps;
    row["cpu_s_per_step"] = steps > 0 ? cpu_steps / steps : 0.0;
    row["cpu_s_startup"] = cpuBetween(r, 0, startup);
  }
  row["collisions"] = summary.is_object() ? summary.value("collisions", -1) : -1;
  row["completed"] = run.ok;
  if (!run.ok)
    spdlog::warn("{}: the run did not complete (exit {}): see {}", name, r.exit_code,
                 (fs::path(o.work_dir) / (name + ".log")).string());
  run.row = row;
  return run;
}

}  // namespace

void runE2e(const E2eOptions& o, nlohmann::json& bench) {
  fs::create_directories(o.work_dir);
  int domain = o.first_domain;
  const std::string arrow = o.scenarios_dir + "/paper_arrow.yaml";

  // 5 agents, paper_arrow, simple discovery: per plan exchange, the median of the repeats, each
  // one listed. The runs of the exchanges alternate (the VM's speed drifts).
  std::map<std::string, std::vector<json>> runs_by;
  for (int i = 0; i < o.repeats; ++i)
    for (const std::string& ex : o.plan_exchange) {
      spdlog::info("e2e: paper_arrow, 5 agents, plans {}, run {} of {} (domain {})", ex, i + 1, o.repeats, domain);
      runs_by[ex].push_back(runOne(o, arrow, 5, "simple", ex, domain, "dds5_" + ex + "_" + std::to_string(i + 1)).row);
      ++domain;
    }
  bench["dds_by_plan_exchange"] = json::object();
  for (const std::string& ex : o.plan_exchange) {
    const std::vector<json>& runs = runs_by[ex];
    auto med = [&](const std::function<double(const json&)>& get) {
      std::vector<double> v;
      for (const json& r : runs)
        if (r.value("completed", false)) v.push_back(get(r));
      return median(v);
    };
    auto num = [](const json& r, const char* a, const char* b = nullptr) {
      const json& x = b ? r.value(a, json::object()).value(b, json(0.0)) : r.value(a, json(0.0));
      return x.is_number() ? x.get<double>() : 0.0;
    };
    bench["dds_by_plan_exchange"][ex] = {
        {"agents", 5},
        {"plan_exchange", ex},
        {"wall_s", med([&](const json& r) { return num(r, "wall_s"); })},
        {"startup_s", med([&](const json& r) { return num(r, "startup_s"); })},
        {"steps_wall_s", med([&](const json& r) { return num(r, "steps_wall_s"); })},
        {"step_latency_us",
         {{"p50", med([&](const json& r) { return num(r["step_latency_us"], "p50"); })},
          {"p99", med([&](const json& r) { return num(r["step_latency_us"], "p99"); })}}},
        {"delivery_latency_us",
         {{"p50", med([&](const json& r) { return num(r["delivery_latency_us"], "p50"); })},
          {"p99", med([&](const json& r) { return num(r["delivery_latency_us"], "p99"); })}}},
        {"cpu_s_per_step", med([&](const json& r) { return num(r, "cpu_s_per_step"); })},
        {"rss_mb_per_agent", med([&](const json& r) { return num(r, "rss_mb_per_agent"); })},
        {"completed_runs", static_cast<int>(std::count_if(runs.begin(), runs.end(), [](const json& r) {
           return r.value("completed", false);
         }))},
        {"runs", runs}};
  }
  if (!o.plan_exchange.empty()) bench["dds"] = bench["dds_by_plan_exchange"][o.plan_exchange.front()];

  // Scale: N agents from skein-scenario (a V of N slots from paper_arrow), each discovery.
  json scale = json::array();
  for (int n : o.scale_n) {
    const std::string yaml = (fs::path(o.work_dir) / ("scale_n" + std::to_string(n) + ".yaml")).string();
    const std::string gen = o.bin_dir + "/skein-scenario";
    std::string cmd = gen + " --base " + arrow + " --uavs " + std::to_string(n) + " --layout v --out " + yaml + " --quiet";
    if (std::system(cmd.c_str()) != 0) {
      spdlog::error("e2e: {} failed: no scale run with {} agents", cmd, n);
      continue;
    }
    for (const std::string& ex : o.plan_exchange)
      for (const std::string& disc : o.discovery) {
        if (disc == "server" && !fs::exists("/usr/bin/fast-discovery-server")) {
          spdlog::warn("e2e: /usr/bin/fast-discovery-server not installed (fastdds-tools): no server runs");
          continue;
        }
        spdlog::info("e2e: scale N = {}, plans {}, {} discovery (domain {})", n, ex, disc, domain);
        DdsRun r = runOne(o, yaml, n, disc, ex, domain++, "scale_n" + std::to_string(n) + "_" + ex + "_" + disc);
        scale.push_back(r.row);
      }
  }
  bench["scale"] = scale;

  // Safety of the scale scenarios over several seeds (a DDS row flies one seed's start; its
  // collisions say little about the next one): skein-sweep of the same generated V, seeds
  // 1..safety_seeds, in process.
  json safety = json::array();
  for (int n : o.scale_n) {
    if (o.safety_seeds <= 0) break;
    const fs::path out = fs::path(o.work_dir) / ("scale_safety_n" + std::to_string(n));
    const std::string cmd = o.bin_dir + "/skein-sweep --scenario " + arrow + " --generate v --uavs " +
                            std::to_string(n) + " --seeds 1.." + std::to_string(o.safety_seeds) +
                            " --jobs 2 --no-plots --quiet --out " + out.string();
    spdlog::info("e2e: scale N = {}: safety over seeds 1..{}", n, o.safety_seeds);
    const int rc = std::system(cmd.c_str());
    const json t = readJsonFile(out / "sweep.json");
    if (rc != 0 || !t.is_object()) {
      spdlog::error("e2e: {} failed (exit {})", cmd, rc);
      continue;
    }
    json row = {{"n", n},
                {"seeds", "1.." + std::to_string(o.safety_seeds)},
                {"runs", t["runs"]},
                {"runs_with_collisions", t["runs_with_collisions"]},
                {"runs_with_incursions", t["runs_with_incursions"]},
                {"runs_not_formed", t["runs_not_formed"]},
                {"worst_min_separation_m", nullptr}};
    if (!t["worst_by_min_separation"].empty())
      row["worst_min_separation_m"] = t["worst_by_min_separation"][0]["min_separation_m"];
    safety.push_back(row);
  }
  bench["scale_safety"] = safety;
}

std::string formatE2e(const nlohmann::json& bench) {
  std::string out;
  char buf[512];
  auto num = [](const json& j, const char* k) {
    return j.is_object() && j.contains(k) && j[k].is_number() ? j[k].get<double>() : 0.0;
  };
  const json by_exchange = bench.value("dds_by_plan_exchange", json::object());  // items() needs an lvalue
  for (const auto& [ex, d] : by_exchange.items()) {
    std::snprintf(buf, sizeof buf,
                  "DDS lockstep paper_arrow, 5 agents, plans %s%s (median of %d completed runs): %.2f s wall, "
                  "start-up %.2f s, 400 steps %.2f s\n  step latency p50 %.0f us p99 %.0f us; plan delivery "
                  "p50 %.0f us p99 %.0f us; %.2f ms CPU/step; %.1f MB RSS/agent\n",
                  ex.c_str(), bench.contains("dds") && bench["dds"].value("plan_exchange", "") == ex ? " (\"dds\")" : "",
                  d.value("completed_runs", 0), num(d, "wall_s"), num(d, "startup_s"), num(d, "steps_wall_s"),
                  num(d["step_latency_us"], "p50"), num(d["step_latency_us"], "p99"),
                  num(d["delivery_latency_us"], "p50"), num(d["delivery_latency_us"], "p99"),
                  1e3 * num(d, "cpu_s_per_step"), num(d, "rss_mb_per_agent"));
    out += buf;
  }
  if (bench.contains("scale") && bench["scale"].is_array() && !bench["scale"].empty()) {
    std::snprintf(buf, sizeof buf, "%5s %-8s %-9s %8s %9s %9s %8s %10s %10s %10s %9s %5s\n", "n", "plans", "discovery",
                  "wall_s", "startup_s", "steps/s", "lat_p50", "cpu_ms/st", "rss_mb/ag", "rss_max", "collide", "ok");
    out += buf;
    for (const json& r : bench["scale"]) {
      std::snprintf(buf, sizeof buf, "%5d %-8s %-9s %8.2f %9.2f %9.1f %8.0f %10.2f %10.1f %10.1f %9d %5s\n",
                    r.value("n", 0), r.value("plan_exchange", std::string("?")).c_str(),
                    r.value("discovery", std::string("?")).c_str(), num(r, "wall_s"),
                    num(r, "startup_s"), num(r, "steps_per_s"), num(r.value("step_latency_us", json::object()), "p50"),
                    1e3 * num(r, "cpu_s_per_step"), num(r, "rss_mb_per_agent"), num(r, "rss_mb_max"),
                    r.value("collisions", -1), r.value("completed", false) ? "yes" : "NO");
      out += buf;
    }
  }
  if (bench.contains("scale_safety") && bench["scale_safety"].is_array() && !bench["scale_safety"].empty()) {
    out += "scale scenarios over seeds (skein-sweep, in process):\n";
    for (const json& r : bench["scale_safety"]) {
      std::snprintf(buf, sizeof buf, "  N = %d seeds %s: %d runs, %d with collisions, %d with incursions, %d not all formed, worst separation %.1f m\n",
                    r.value("n", 0), r.value("seeds", std::string("?")).c_str(), r.value("runs", 0),
                    r.value("runs_with_collisions", -1), r.value("runs_with_incursions", -1),
                    r.value("runs_not_formed", -1), num(r, "worst_min_separation_m"));
      out += buf;
    }
  }
  return out;
}

}  // namespace skein::bench
