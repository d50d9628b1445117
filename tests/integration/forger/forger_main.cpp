// skein_forger (test only): an outsider that tries to steer a run with well-formed samples
// (forger.hpp). It waits for the run's durable mission, joins the run's partition and forges
// until the run's ground station stops the run (or SIGINT / SIGTERM, or --give-up-s).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <map>

#include "forger.hpp"
#include "skein/dds/signals.hpp"

int main(int argc, char** argv) {
  using namespace skein::forger;
  CLI::App app{"skein_forger (test only): an outsider on the run's domain writing well-formed samples with the "
               "run's id, to test what the run's processes drop"};
  Options o;
  const std::map<std::string, Forgery> kinds = {{"obstacles", Forgery::kObstacles}, {"stop", Forgery::kStop},
                                                {"telemetry", Forgery::kTelemetry}, {"plan", Forgery::kPlan},
                                                {"mission", Forgery::kMission}, {"status", Forgery::kStatus}};
  app.add_option("--domain", o.domain, "DDS domain id")->required();
  app.add_option("--dds", o.dds_file, "Fast DDS participant profile file (the run's loopback profile)")->required();
  app.add_option("--qos", o.qos_file, "QoS profile file (the run's)")->required();
  app.add_option("--forge", o.forgery,
                 "obstacles: a newer obstacle map without obstacles; stop: a stop tick blaming UAV 1 and an "
                 "early tick; telemetry: UAV 1 5 km off at the step in flight; plan: a plan in another UAV's "
                 "name across UAV 1's path; mission: the run's mission (its id) shortened, published once; "
                 "status: a writer of skein_status in UAV --as's partition (default 99) that writes nothing "
                 "and counts the readers matched (who is told of an agent's status)")
      ->required()
      ->transform(CLI::CheckedTransformer(kinds));
  app.add_flag("--future", o.future,
               "telemetry: every later step at once; plan: stamped up to 20 steps ahead of the step in flight");
  app.add_option("--as", o.as_id,
                 "plan: the UAV id it writes as (default: the second roster UAV); status: whose partition "
                 "(default 99)");
  app.add_option("--ready-file", o.ready_file, "Written once the first forgery is out");
  app.add_option("--give-up-s", o.give_up_s, "Seconds before it gives up (default 120)");
  CLI11_PARSE(app, argc, argv);

  skein::dds::Wakeup wakeup;
  skein::dds::SignalWatcher signals(wakeup, false);
  try {
    Forger forger(o, wakeup);
    const auto go_on = [&] { return signals.stopSignal() == 0; };
    if (!forger.awaitMission(go_on)) return 1;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.give_up_s);
    std::uint64_t seen = 0;
    for (int round = 0; go_on() && !forger.runStopped() && std::chrono::steady_clock::now() < give_up; ++round) {
      forger.sendRound(round);
      wakeup.waitFor(seen, std::chrono::milliseconds(5));
    }
    std::printf("skein_forger: %d forged samples\n", forger.sent());
    if (o.forgery == Forgery::kStatus)
      std::printf("skein_forger: %d status readers matched\n", forger.statusReaders());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skein_forger: %s\n", e.what());
    return 2;
  }
  return 0;
}
