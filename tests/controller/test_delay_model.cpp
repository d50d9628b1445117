// The communication model: the paper's whole-step delay and loss, and the link beyond whole
// steps (latency with jitter, a Gilbert–Elliott channel, outages, loss with range).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "skein/controller/delay_model.hpp"

namespace skein {
namespace {

class DelayModelTest : public ::testing::Test {
 protected:
  static constexpr double kDt = 0.5;
  static DelayModelParams paper(int lo, int hi, double drop, std::uint64_t seed) {
    DelayModelParams p;
    p.min_steps = lo;
    p.max_steps = hi;
    p.drop_probability = drop;
    p.seed = seed;
    return p;
  }
};

TEST_F(DelayModelTest, PaperDelayIsSeededAndWithinRange) {
  DelayModel a(paper(0, 2, 0, 42), kDt), b(paper(0, 2, 0, 42), kDt), c(paper(0, 2, 0, 43), kDt);
  int counts[3] = {0, 0, 0};
  int differ = 0;
  for (int k = 0; k < 3000; ++k) {
    const int d = a.extraDelaySteps(1, 2, k);
    ASSERT_GE(d, 0);
    ASSERT_LE(d, 2);
    ++counts[d];
    EXPECT_EQ(d, b.extraDelaySteps(1, 2, k));
    differ += d != c.extraDelaySteps(1, 2, k);
  }
  for (int n : counts) EXPECT_NEAR(n, 1000, 150);  // uniform
  EXPECT_GT(differ, 1000);                          // another seed, another sequence
  DelayModel fixed(paper(2, 2, 0, 1), kDt);
  for (int k = 0; k < 50; ++k) EXPECT_EQ(fixed.extraDelaySteps(3, 4, k), 2);
}

TEST_F(DelayModelTest, IndependentLossLosesTheConfiguredShare) {
  DelayModel lossy(paper(0, 2, 0.2, 7), kDt);
  int dropped = 0;
  for (int k = 0; k < 5000; ++k) dropped += lossy.lost(1, 2, k, std::nan(""));
  EXPECT_NEAR(dropped / 5000.0, 0.2, 0.02);
  DelayModel ideal(paper(0, 0, 0, 7), kDt);
  for (int k = 0; k < 100; ++k) EXPECT_FALSE(ideal.lost(1, 2, k, 1e9));
}

TEST_F(DelayModelTest, LatencyGivesTheAgeAPlanReallyHas) {
  DelayModelParams p;
  p.latency_ms = 1000;
  p.jitter_ms = 300;  // 0.7..1.3 s: due at age 2 (<= 1.0 s) or 3
  DelayModel m(p, kDt);
  int twos = 0, threes = 0;
  for (int k = 0; k < 4000; ++k) {
    const int age = m.dueAgeSteps(1, 2, k);
    ASSERT_TRUE(age == 2 || age == 3) << age;
    (age == 2 ? twos : threes) += 1;
  }
  EXPECT_NEAR(twos / 4000.0, 0.5, 0.03);  // uniform jitter: half of it below 1 s
  EXPECT_EQ(maxDueAgeSteps(p, kDt), 3);
  p.latency_ms = 200;  // arrives within the step: used at the next one, as without latency
  p.jitter_ms = 100;
  DelayModel fast(p, kDt);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(fast.dueAgeSteps(1, 2, k), 1);
  EXPECT_EQ(DelayModel(DelayModelParams{}, kDt).dueAgeSteps(1, 2, 5), 1);
}

TEST_F(DelayModelTest, GilbertElliottChannelHasItsLossRateAndBurstLength) {
  DelayModelParams p;
  p.burst_loss = 0.2;
  p.burst_s = 2.0;  // 4 steps
  p.seed = 11;
  DelayModel m(p, kDt);
  const int n = 200000;
  int bad = 0, bursts = 0;
  bool was = false;
  for (int k = 0; k < n; ++k) {
    const bool b = m.linkInBadState(3, 5, k);
    bad += b;
    bursts += b && !was;
    was = b;
  }
  EXPECT_NEAR(static_cast<double>(bad) / n, 0.2, 0.01);
  EXPECT_NEAR(static_cast<double>(bad) / bursts, 4.0, 0.2);  // mean burst, steps
  // One channel per link: both directions, and a fresh model evaluated out of order, agree.
  DelayModel other(p, kDt);
  for (int k = 5000; k >= 4900; --k) EXPECT_EQ(other.linkInBadState(5, 3, k), m.linkInBadState(3, 5, k)) << k;
  // Every plan of a bad spell is lost.
  DelayModel again(p, kDt);
  for (int k = 0; k < 500; ++k)
    if (m.linkInBadState(3, 5, k)) EXPECT_TRUE(again.lost(3, 5, k, std::nan("")));
}

TEST_F(DelayModelTest, OutagesLastTheirLengthOncePerWindow) {
  DelayModelParams p;
  p.outage_every_s = 60;
  p.outage_s = 10;
  DelayModel m(p, kDt);
  for (int window = 0; window < 20; ++window) {
    int down = 0, spells = 0;
    bool was = false;
    for (int k = window * 120; k < (window + 1) * 120; ++k) {
      const bool out = m.linkInOutage(1, 4, k);
      EXPECT_EQ(out, m.linkInOutage(4, 1, k));
      down += out;
      spells += out && !was;
      was = out;
    }
    EXPECT_EQ(down, 20) << window;  // 10 s of 0.5 s steps
    EXPECT_EQ(spells, 1) << window;
  }
}

TEST_F(DelayModelTest, LossRisesWithRange) {
  DelayModelParams p;
  p.range_half_loss_m = 3000;
  p.range_width_m = 300;
  DelayModel m(p, kDt);
  EXPECT_LT(m.rangeLossProbability(1000), 0.002);
  EXPECT_DOUBLE_EQ(m.rangeLossProbability(3000), 0.5);
  EXPECT_GT(m.rangeLossProbability(5000), 0.998);
  EXPECT_EQ(m.rangeLossProbability(std::nan("")), 0);
  for (double r : {2700.0, 3000.0, 3300.0}) {
    int lost = 0;
    for (int k = 0; k < 20000; ++k) lost += m.lost(1, 2, k, r);
    EXPECT_NEAR(lost / 20000.0, m.rangeLossProbability(r), 0.015) << r;
  }
}

TEST_F(DelayModelTest, ProblemsNameTheKey) {
  DelayModelParams p;
  EXPECT_EQ(delayModelProblem(p, kDt), "");
  p.latency_ms = 1000;
  p.jitter_ms = 1200;
  EXPECT_NE(delayModelProblem(p, kDt).find("jitter_ms"), std::string::npos);
  p.jitter_ms = 0;
  p.latency_ms = 10000;  // 10 s: 20 steps at 0.5 s, 40 at 0.25 s
  EXPECT_EQ(delayModelProblem(p, kDt), "");
  EXPECT_NE(delayModelProblem(p, 0.25).find("latency_ms"), std::string::npos);
  p = {};
  p.burst_loss = 0.3;
  EXPECT_NE(delayModelProblem(p, kDt).find("burst_s"), std::string::npos);
  p.burst_s = 0.5;  // one-step bursts: good spells of 1 / enter steps need loss <= 0.5
  EXPECT_EQ(delayModelProblem(p, kDt), "");
  p.burst_loss = 0.6;
  EXPECT_NE(delayModelProblem(p, kDt).find("burst_loss"), std::string::npos);
  p = {};
  p.outage_every_s = 10;
  p.outage_s = 11;
  EXPECT_NE(delayModelProblem(p, kDt).find("outage_s"), std::string::npos);
  p = {};
  p.range_half_loss_m = 100;
  EXPECT_NE(delayModelProblem(p, kDt).find("range_width_m"), std::string::npos);
}

}  // namespace
}  // namespace skein
