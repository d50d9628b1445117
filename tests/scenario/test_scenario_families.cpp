// The sweep families (scenario_families.hpp): each draw is the same for a seed, and keeps to its
// family's ranges over 30 seeds; the popup's step and placement; the files load back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "skein/model/reference.hpp"
#include "skein/scenario/reference_path.hpp"
#include "skein/scenario/scenario.hpp"
#include "skein/scenario/scenario_families.hpp"

namespace skein {
namespace {

const std::string kArrow = std::string(SKEIN_SOURCE_DIR) + "/deploy/scenarios/paper_arrow.yaml";
constexpr int kSeeds = 30;

std::string arrowText() {
  std::ifstream in(kArrow);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

const Scenario& arrow() {
  static const Scenario s = loadScenario(kArrow);
  return s;
}

double gapM(const Obstacle& a, const Obstacle& b) {
  return (a.centre() - b.centre()).norm() - a.radius_m - b.radius_m;
}

double minStartClearance(const Scenario& sc, const Obstacle& o) {
  double c = INFINITY;
  for (const UavSpec& u : sc.uavs) c = std::min(c, obstacleClearance(Position(u.initial.x_m, u.initial.y_m), o));
  return c;
}

TEST(ScenarioFamilies, NamesRoundTripAndABadNameIsNamed) {
  for (Family f : allFamilies()) EXPECT_EQ(parseFamily(toString(f)), f);
  try {
    parseFamily("head-on");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'head-on'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("head_on"), std::string::npos) << e.what();
  }
}

TEST(ScenarioFamilies, EachDrawIsTheSameForASeedAndDiffersAcrossSeeds) {
  for (Family f : allFamilies()) {
    const FamilyDraw a = drawFamily(arrow(), f, 7), b = drawFamily(arrow(), f, 7), c = drawFamily(arrow(), f, 8);
    const std::string base = arrowText(), ta = familyScenarioYaml(base, "base", a);
    EXPECT_EQ(ta, familyScenarioYaml(base, "base", b)) << toString(f);
    EXPECT_EQ(familyMapYaml(a), familyMapYaml(b)) << toString(f);
    EXPECT_NE(ta, familyScenarioYaml(base, "base", c)) << toString(f);
  }
}

TEST(ScenarioFamilies, LargeObstaclesKeepTheirRangesAndHalfAreOnThePath) {
  int obstacles = 0, on_path = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const FamilyDraw d = drawFamily(arrow(), Family::kLargeObstacles, seed);
    const std::vector<Position> path = referencePolyline(d.scenario);
    ASSERT_GE(d.scenario.obstacles.size(), 1u);
    ASSERT_LE(d.scenario.obstacles.size(), 4u);
    for (const Obstacle& o : d.scenario.obstacles) {
      EXPECT_GE(o.radius_m, 300 - 0.05);
      EXPECT_LE(o.radius_m, 5000 + 0.05);
      EXPECT_LE(distanceToPolyline(path, o.centre()), o.radius_m + 2000 + 0.1) << "seed " << seed;
      EXPECT_GE(minStartClearance(d.scenario, o), arrow().random_init.min_obstacle_clearance_m) << "seed " << seed;
      EXPECT_FALSE(o.moving());
      ++obstacles;
      on_path += distanceToPolyline(path, o.centre()) < o.radius_m;
    }
    EXPECT_FALSE(d.map_update);
  }
  // Drawn with probability 1/2 each (a curved stretch can add one): 30-70 % over ~75.
  EXPECT_GT(on_path, obstacles * 3 / 10) << on_path << " of " << obstacles;
  EXPECT_LT(on_path, obstacles * 7 / 10) << on_path << " of " << obstacles;
}

TEST(ScenarioFamilies, ObstacleFieldsAreCloseTogetherWithGapsNarrowerThanTheFormation) {
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const FamilyDraw d = drawFamily(arrow(), Family::kObstacleField, seed);
    const auto& obs = d.scenario.obstacles;
    const std::vector<Position> path = referencePolyline(d.scenario);
    ASSERT_GE(obs.size(), 4u);
    ASSERT_LE(obs.size(), 8u);
    for (std::size_t i = 0; i < obs.size(); ++i) {
      EXPECT_GE(obs[i].radius_m, 300 - 0.05);
      EXPECT_LE(obs[i].radius_m, 1500 + 0.05);
      EXPECT_LE(distanceToPolyline(path, obs[i].centre()), 2500 + 0.1);
      EXPECT_GE(minStartClearance(d.scenario, obs[i]), arrow().random_init.min_obstacle_clearance_m);
      double nearest = INFINITY;
      for (std::size_t j = 0; j < obs.size(); ++j)
        if (j != i) nearest = std::min(nearest, gapM(obs[i], obs[j]));
      EXPECT_GE(nearest, 200 - 0.2) << "seed " << seed << " obstacle " << i;
      // Every one has a neighbour within 800 m: narrower than the arrow's 1 km width.
      EXPECT_LE(nearest, 800 + 0.2) << "seed " << seed << " obstacle " << i;
    }
  }
}

TEST(ScenarioFamilies, PopupAddsOneObstacleAheadOrInsideAtAStepIn60To150s) {
  int inside = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const FamilyDraw d = drawFamily(arrow(), Family::kPopup, seed);
    ASSERT_TRUE(d.map_update);
    const ObstacleUpdate& u = *d.map_update;
    EXPECT_GE(u.step * arrow().dt_s, 60);
    EXPECT_LE(u.step * arrow().dt_s, 150);
    ASSERT_EQ(u.obstacles.size(), arrow().obstacles.size() + 1);
    for (std::size_t i = 0; i < arrow().obstacles.size(); ++i) EXPECT_EQ(u.obstacles[i].x_m, arrow().obstacles[i].x_m);
    EXPECT_EQ(d.scenario.obstacles.size(), arrow().obstacles.size());  // the start is the paper's
    EXPECT_EQ(d.scenario.uavs[0].initial.x_m, arrow().uavs[0].initial.x_m);
    const Obstacle& o = u.obstacles.back();
    EXPECT_GE(o.radius_m, 300 - 0.05);
    EXPECT_LE(o.radius_m, 2000 + 0.05);
    const ReferencePoint r = ReferenceTrajectory(arrow().reference).at(u.step * arrow().dt_s);
    const Position f(std::sin(r.heading_rad), std::cos(r.heading_rad)), right(f.y(), -f.x());
    const Position rel = o.centre() - Position(r.x_m, r.y_m);
    const double ahead = rel.dot(f), side = rel.dot(right);
    const bool in_footprint = ahead >= -288 - 0.2 && ahead <= 577 + 0.2 && std::abs(side) <= 500 + 0.2;
    const bool in_front = ahead >= 3000 - 0.2 && ahead <= 5000 + 0.2 && std::abs(side) <= 1000 + 0.2;
    EXPECT_TRUE(in_footprint || in_front) << "seed " << seed << ": " << ahead << ", " << side;
    inside += in_footprint;
  }
  EXPECT_GE(inside, 4);  // a third of 30, drawn
  EXPECT_LE(inside, 17);
}

TEST(ScenarioFamilies, MovingObstaclesCrossThePathNearTheFormationInTheFirst150s) {
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const FamilyDraw d = drawFamily(arrow(), Family::kMoving, seed);
    const std::vector<Position> path = referencePolyline(d.scenario);
    const auto& obs = d.scenario.obstacles;
    ASSERT_GE(obs.size(), arrow().obstacles.size() + 1);
    ASSERT_LE(obs.size(), arrow().obstacles.size() + 3);
    for (std::size_t i = arrow().obstacles.size(); i < obs.size(); ++i) {
      const Obstacle& o = obs[i];
      const double speed = std::hypot(o.vx_mps, o.vy_mps);
      EXPECT_GE(speed, 20 - 0.01);
      EXPECT_LE(speed, 100 + 0.01);
      EXPECT_GE(o.radius_m, 300 - 0.05);
      EXPECT_LE(o.radius_m, 1500 + 0.05);
      EXPECT_GE(minStartClearance(d.scenario, o), arrow().random_init.min_obstacle_clearance_m);
      // Its centre is on the path at some t in 20..150 s within 2 km of the reference point
      // (a track may meet the curved path more than once: one of the meetings is the drawn one).
      double best_gap = INFINITY;
      for (double t = 20; t <= 150; t += 0.05) {
        if (distanceToPolyline(path, o.centreAt(t)) > 10) continue;
        const ReferencePoint r = ReferenceTrajectory(arrow().reference).at(t);
        best_gap = std::min(best_gap, (o.centreAt(t) - Position(r.x_m, r.y_m)).norm());
      }
      EXPECT_LT(best_gap, 2000 + 20) << "seed " << seed;
    }
  }
}

TEST(ScenarioFamilies, TightStartsAre2dDApartInTheSmallestSquareAnyHeading) {
  const double min_sep = 2 * arrow().controller.inter_uav.protection_radius_m;
  const double half = min_sep * std::ceil(std::sqrt(5.0)) * 1.2 / 2;  // 720 m
  double lo = 360, hi = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const FamilyDraw d = drawFamily(arrow(), Family::kTightStart, seed);
    const auto& uavs = d.scenario.uavs;
    for (std::size_t i = 0; i < uavs.size(); ++i) {
      const VehicleState& s = uavs[i].initial;
      EXPECT_LE(std::abs(s.x_m - arrow().reference.x_m), half + 1e-6);  // heading east: along = x
      EXPECT_LE(std::abs(s.y_m - arrow().reference.y_m), half + 1e-6);
      EXPECT_GE(s.speed_mps, arrow().random_init.speed_min_mps);
      EXPECT_LE(s.speed_mps, arrow().random_init.speed_max_mps);
      EXPECT_GE(s.heading_rad, 0);
      EXPECT_LT(s.heading_rad, 2 * M_PI);
      lo = std::min(lo, s.heading_rad * 180 / M_PI);
      hi = std::max(hi, s.heading_rad * 180 / M_PI);
      for (std::size_t j = i + 1; j < uavs.size(); ++j)
        EXPECT_GE(std::hypot(s.x_m - uavs[j].initial.x_m, s.y_m - uavs[j].initial.y_m), min_sep);
    }
  }
  EXPECT_LT(lo, 30);  // headings all round
  EXPECT_GT(hi, 330);
}

// Two formations of the base's slots meet head on: group 1's reference passes the base's
// reference point within 500 m at a time in 40-130 s, flying within 20 deg of the reverse
// heading; each group starts in its own box, and the file loads back to the same two references.
TEST(ScenarioFamilies, HeadOnGroupsMeetWithin500mAt40To130sNearlyReversed) {
  const std::size_t n = arrow().uavs.size();
  const ReferenceTrajectory a(arrow().reference);
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const FamilyDraw d = drawFamily(arrow(), Family::kHeadOn, seed);
    const Scenario& sc = d.scenario;
    ASSERT_EQ(sc.groups(), 2);
    ASSERT_EQ(sc.uavs.size(), 2 * n);
    EXPECT_TRUE(sc.obstacles.empty());
    const ReferenceTrajectory b(sc.group_references[0]);
    double closest = INFINITY, t_closest = 0;
    for (double t = 0; t <= 200; t += 0.05) {
      const ReferencePoint pa = a.at(t), pb = b.at(t);
      const double dist = std::hypot(pa.x_m - pb.x_m, pa.y_m - pb.y_m);
      if (dist < closest) closest = dist, t_closest = t;
    }
    EXPECT_LE(closest, 500 + 1);
    EXPECT_GE(t_closest, 40 - 2);
    EXPECT_LE(t_closest, 130 + 2);
    const double rel = std::remainder(b.at(t_closest).heading_rad - a.at(t_closest).heading_rad, 2 * M_PI);
    EXPECT_GE(std::abs(rel), (180 - 20.1) * M_PI / 180) << "seed " << seed;
    for (std::size_t i = 0; i < n; ++i) {
      const UavSpec& u = sc.uavs[n + i];
      EXPECT_EQ(u.group, 1);
      EXPECT_EQ(u.id, arrow().uavs.back().id + 1 + static_cast<int>(i));
      EXPECT_EQ(u.offset.right_m, arrow().uavs[i].offset.right_m);
      // Started in group 1's box: at most behind_m + half_width_m from its reference start.
      const ReferenceDefinition& r = sc.group_references[0];
      EXPECT_LE(std::hypot(u.initial.x_m - r.x_m, u.initial.y_m - r.y_m), 3000 + 2500 + 1);
    }
  }
  for (int seed = 1; seed <= 5; ++seed) {  // the file loads back to the drawn references
    const FamilyDraw d = drawFamily(arrow(), Family::kHeadOn, seed);
    const Scenario back = parseScenario(familyScenarioYaml(arrowText(), kArrow, d), "family.yaml");
    ASSERT_EQ(back.group_references.size(), 1u);
    const ReferenceDefinition &got = back.group_references[0], &drawn = d.scenario.group_references[0];
    EXPECT_EQ(got.x_m, drawn.x_m);
    EXPECT_EQ(got.y_m, drawn.y_m);
    EXPECT_EQ(got.heading_rad, drawn.heading_rad);
    EXPECT_EQ(got.speed_mps, drawn.speed_mps);
    EXPECT_TRUE(got.turns.empty());
    ASSERT_EQ(back.uavs.size(), d.scenario.uavs.size());
    for (std::size_t i = 0; i < back.uavs.size(); ++i) {
      EXPECT_EQ(back.uavs[i].group, d.scenario.uavs[i].group);
      EXPECT_EQ(back.uavs[i].id, d.scenario.uavs[i].id);
      EXPECT_NEAR(back.uavs[i].initial.x_m, d.scenario.uavs[i].initial.x_m, 0.051);
    }
  }
  // A base that already flies groups, or one too big to double, is refused naming the family.
  Scenario grouped = arrow();
  grouped.group_references.push_back(grouped.reference);
  EXPECT_THROW(drawFamily(grouped, Family::kHeadOn, 1), ScenarioError);
  EXPECT_THROW(drawFamily(grouped, Family::kTightStart, 1), ScenarioError);
}

TEST(ScenarioFamilies, StaticFamiliesLoadBackAsDrawnAndThePopupMapParses) {
  for (Family f : {Family::kLargeObstacles, Family::kObstacleField, Family::kPopup, Family::kTightStart}) {
    const FamilyDraw d = drawFamily(arrow(), f, 3);
    const Scenario back = parseScenario(familyScenarioYaml(arrowText(), kArrow, d), "family.yaml");
    ASSERT_EQ(back.obstacles.size(), d.scenario.obstacles.size()) << toString(f);
    for (std::size_t i = 0; i < back.obstacles.size(); ++i) {
      EXPECT_EQ(back.obstacles[i].x_m, d.scenario.obstacles[i].x_m);
      EXPECT_EQ(back.obstacles[i].radius_m, d.scenario.obstacles[i].radius_m);
    }
    EXPECT_NEAR(back.uavs[0].initial.x_m, d.scenario.uavs[0].initial.x_m, 0.051);
    if (d.map_update) EXPECT_EQ(parseObstacleMap(familyMapYaml(d), "map.yaml").size(), d.map_update->obstacles.size());
  }
}

}  // namespace
}  // namespace skein
