#include "bench_dds_floor.hpp"

#include "bench_udp_floor.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "skein/dds/allocator.hpp"
#include "skein/dds/participant.hpp"
#include "skein/dds/profiles.hpp"
#include "skein/dds/topics.hpp"
#include "skein/process/process.hpp"
#include "skeinPubSubTypes.h"

namespace skein::bench {

namespace {

using Clock = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;
namespace fdds = eprosima::fastdds::dds;
constexpr int kWarmupSteps = 20;
constexpr std::uint64_t kRunId = 1;

std::vector<msg::Position2> planPoints(int plan_length) {
  std::vector<msg::Position2> p(static_cast<std::size_t>(plan_length) + 1);
  for (std::size_t s = 0; s < p.size(); ++s) {
    p[s].x_m(100.0 * static_cast<double>(s));
    p[s].y_m(-3.0 * static_cast<double>(s));
  }
  return p;
}

// The relayed tick of step k: the reference window (N + 1 points) and one plan per UAV.
msg::StepTick tickOf(std::int64_t k, int n, int reference_steps, int plan_length) {
  msg::StepTick t;
  t.run_id(kRunId);
  t.step(k);
  t.reference(std::vector<msg::ReferencePoint>(static_cast<std::size_t>(reference_steps) + 1));
  std::vector<msg::UavPlan> plans(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    msg::UavPlan& p = plans[static_cast<std::size_t>(i)];
    p.id(i + 1);
    p.run_id(kRunId);
    p.step(k - 1);
    p.positions(planPoints(plan_length));
  }
  t.plans(std::move(plans));
  return t;
}

// The coordinator's telemetry reader: counts the replies to the step in flight.
class Replies : public fdds::DataReaderListener {
 public:
  void expect(std::int64_t step) {
    std::lock_guard<std::mutex> lock(m_);
    step_ = step;
    got_ = 0;
  }
  // True when `n` replies to the step came before `deadline`.
  bool waitFor(int n, Clock::time_point deadline) {
    std::unique_lock<std::mutex> lock(m_);
    return cv_.wait_until(lock, deadline, [&] { return got_ >= n; });
  }
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo info;
    bool any = false;
    while (r->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(m_);
      if (sample_.step() == step_) ++got_;
      any = true;
    }
    if (any) cv_.notify_one();
  }

 private:
  msg::UavTelemetry sample_;
  std::mutex m_;
  std::condition_variable cv_;
  std::int64_t step_ = -1;
  int got_ = 0;
};

// An echo's tick reader: spins and answers in Fast DDS's receive thread, as an agent steps.
class Echo : public fdds::DataReaderListener {
 public:
  Echo(int id, int n, int plan_length, double spin_us) : spin_us_(spin_us) {
    reply_.id(id);
    reply_.run_id(kRunId);
    reply_.plan_positions(planPoints(plan_length));
    reply_.plan_ages_steps(std::vector<std::int32_t>(static_cast<std::size_t>(std::max(0, n - 1)), 1));
  }
  void setWriter(fdds::DataWriter* w) { writer_ = w; }
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo info;
    while (r->take_next_sample(&tick_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      {
        std::lock_guard<std::mutex> lock(m_);
        last_ = Clock::now();
        ticked_ = true;
        stop_ = stop_ || tick_.stop();
      }
      if (tick_.stop()) {
        cv_.notify_one();
        continue;
      }
      spin(spin_us_);
      reply_.step(tick_.step());
      if (writer_) writer_->write(&reply_);
    }
  }
  // True once the stop tick came; false after `silence` without a tick, or `first` without any
  // (the coordinator waits up to 60 s for all echoes to match).
  bool waitForStop(std::chrono::seconds first, std::chrono::seconds silence) {
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      if (stop_) return true;
      if (Clock::now() - last_ > (ticked_ ? silence : first)) return false;
      cv_.wait_for(lock, std::chrono::milliseconds(500));
    }
  }

 private:
  double spin_us_;
  msg::StepTick tick_;
  msg::UavTelemetry reply_;
  fdds::DataWriter* writer_ = nullptr;
  std::mutex m_;
  std::condition_variable cv_;
  Clock::time_point last_ = Clock::now();
  bool ticked_ = false;
  bool stop_ = false;
};

int subscriptionsMatched(fdds::DataReader* r) {
  fdds::SubscriptionMatchedStatus s;
  return r->get_subscription_matched_status(s) == ReturnCode_t::RETCODE_OK ? s.current_count : 0;
}

}  // namespace

int runDdsEcho(const DdsFloorSetup& s, int id, double spin_us) {
  dds::keepFreedHeapMemory();  // as skein-agent
  try {
    dds::loadProfileFile(s.dds_file, "--dds");
    dds::loadQosFiles(s.qos_file);
    Echo echo(id, s.n, s.plan_length, spin_us);  // before the participant: destroyed after it
    dds::Participant p(s.domain, s.dds_file);
    fdds::DataWriter* w =
        p.writer(p.topic<msg::UavTelemetryPubSubType>(dds::kTelemetryTopic), dds::kTelemetryProfile);
    echo.setWriter(w);
    fdds::DataReader* r = p.reader(p.topic<msg::StepTickPubSubType>(dds::kTickTopic), dds::kTickProfile, &echo);
    const bool stopped = echo.waitForStop(std::chrono::seconds(90), std::chrono::seconds(30));
    r->set_listener(nullptr);
    return stopped ? 0 : 1;
  } catch (const std::exception& e) {
    spdlog::error("dds echo {}: {}", id, e.what());
    return 1;
  }
}

nlohmann::json measureDdsFloor(const DdsFloorSetup& s, int n, double spin_us, int steps) {
  try {
    dds::forgetProfileFiles();  // an earlier row's server profile defines the same names
    dds::loadProfileFile(s.dds_file, "--dds");
    dds::loadQosFiles(s.qos_file);
    Replies replies;  // before the participant: destroyed after it (Fast DDS may still call it)
    dds::Participant p(s.domain, s.dds_file);
    fdds::DataReader* r =
        p.reader(p.topic<msg::UavTelemetryPubSubType>(dds::kTelemetryTopic), dds::kTelemetryProfile, &replies);
    fdds::DataWriter* w = p.writer(p.topic<msg::StepTickPubSubType>(dds::kTickTopic), dds::kTickProfile);
    std::vector<process::Child> echoes;  // killed and reaped on every way out
    for (int i = 0; i < n; ++i)
      echoes.push_back(process::spawn({s.self, "--dds-echo", std::to_string(i + 1), "--dds-echo-of",
                                       std::to_string(n), "--dds-echo-plan-length", std::to_string(s.plan_length), "--dds",
                                       s.dds_file, "--qos", s.qos_file, "--domain", std::to_string(s.domain),
                                       "--udp-spin-us", std::to_string(spin_us)}));
    const auto matched_by = Clock::now() + std::chrono::seconds(60);
    while (dds::matchedReaders(w) < n || subscriptionsMatched(r) < n) {
      if (Clock::now() > matched_by) {
        spdlog::error("dds floor: {} of {} echo processes matched within 60 s", std::min(dds::matchedReaders(w),
                                                                                       subscriptionsMatched(r)), n);
        r->set_listener(nullptr);
        return nullptr;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::vector<double> step_us;
    for (std::int64_t k = 0; k < steps + kWarmupSteps; ++k) {
      msg::StepTick tick = tickOf(k, n, s.reference_steps, s.plan_length);
      const auto t0 = Clock::now();
      replies.expect(k);
      w->write(&tick);
      if (!replies.waitFor(n, t0 + std::chrono::seconds(10))) {
        spdlog::error("dds floor: step {} not answered by all {} echo processes within 10 s", k, n);
        r->set_listener(nullptr);
        return nullptr;
      }
      if (k >= kWarmupSteps) step_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    }
    msg::StepTick stop;
    stop.run_id(kRunId);
    stop.step(steps + kWarmupSteps);
    stop.stop(true);
    w->write(&stop);
    waitAll(echoes, std::chrono::seconds(5));
    r->set_listener(nullptr);
    return floorRow(n, spin_us, steps, step_us);
  } catch (const std::exception& e) {
    spdlog::error("dds floor: {}", e.what());
    return nullptr;
  }
}

}  // namespace skein::bench
