#pragma once
// skein_forger (test only): an outsider on the run's domain that writes well-formed samples
// carrying the run's id (read from the durable mission), as the project's own processes would,
// over the same loopback transport profile and in the run's partition. What each forgery is:
// forger_main.cpp (--help).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "skein/dds/convert.hpp"
#include "skein/dds/inbox.hpp"
#include "skein/dds/participant.hpp"
#include "skeinPubSubTypes.h"

namespace skein::forger {

enum class Forgery { kObstacles, kStop, kTelemetry, kPlan, kMission, kStatus };

struct Options {
  int domain = 0;
  std::string dds_file, qos_file;
  Forgery forgery = Forgery::kObstacles;
  bool future = false;     // telemetry / plan: stamped ahead of the step in flight
  int as_id = -1;          // plan: the UAV whose name it writes in (default: the second roster UAV);
                           // status: the UAV partition of its writer (default 99)
  std::string ready_file;  // written once the first forgery is out
  double give_up_s = 120;
};

// The participant, what it listens to (mission, ticks) and the writers of the forgeries.
class Forger {
 public:
  Forger(const Options& o, dds::Wakeup& wakeup);
  // The first valid mission on the domain (false: none within the give-up time or a signal).
  bool awaitMission(const std::function<bool()>& go_on);
  // One round of the forgery; `round` rounds went before it.
  void sendRound(int round);
  // True once the run's own ground station (not this forger) stopped the run.
  bool runStopped();
  int sent() const { return sent_; }
  // status: the most readers its status writer had matched at once.
  int statusReaders() const { return status_readers_; }

 private:
  void join();
  void forgedMission();
  void forgedObstacles(int round);
  void forgedTicks();
  void forgedTelemetry();
  void forgedPlans();
  std::int64_t stepInFlight() const;

  Options o_;
  dds::Inbox<msg::Mission> missions_;
  dds::Inbox<msg::StepTick> ticks_;
  std::unique_ptr<dds::Participant> dds_;
  msg::Mission raw_mission_;
  dds::MissionInfo mission_;
  std::int64_t newest_tick_ = -1;
  std::int64_t start_time_ns_ = 0;
  bool stopped_ = false;
  int sent_ = 0;
  int status_readers_ = 0;
  dds::fdds::DataWriter *mission_w_ = nullptr, *obstacles_w_ = nullptr, *tick_w_ = nullptr,
                        *telemetry_w_ = nullptr, *plan_w_ = nullptr, *status_w_ = nullptr;
};

}  // namespace skein::forger
