// skein-sim with a moving obstacle (issue 27): paper_arrow with a fourth obstacle of R 300 m that
// crosses the formation's path northwards at 100 m/s. The run completes, and its summary's
// clearances are the minima recomputed here from log.csv with the obstacle where it is at each
// instant: at the samples exactly, and in continuous time the chords' closed form less the
// summary's bound D (at most 1 m, metrics_continuous.cpp).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skein/eval/log_columns.hpp"
#include "skein/model/obstacle.hpp"
#include "support/run_command.hpp"

namespace fs = std::filesystem;

namespace {

struct Row {
  double t_s, x_m, y_m;
};

// Every UAV's rows of DIR/log.csv, in step order.
std::map<int, std::vector<Row>> readRows(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  std::getline(in, line);
  std::map<int, std::vector<Row>> out;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    auto cell = [&](skein::LogColumn c) { return std::stod(cells.at(static_cast<std::size_t>(c))); };
    out[static_cast<int>(cell(skein::LogColumn::kId))].push_back(
        {cell(skein::LogColumn::kTime), cell(skein::LogColumn::kX), cell(skein::LogColumn::kY)});
  }
  return out;
}

// The closest the chord a -> b comes to o's centre moving over [a.t_s, b.t_s], less R.
double chordClearance(const Row& a, const Row& b, const skein::Obstacle& o) {
  const skein::Position r0 = skein::Position(a.x_m, a.y_m) - o.centreAt(a.t_s);
  const skein::Position dr = skein::Position(b.x_m, b.y_m) - o.centreAt(b.t_s) - r0;
  const double tau = dr.squaredNorm() > 0 ? std::clamp(-r0.dot(dr) / dr.squaredNorm(), 0.0, 1.0) : 0.0;
  return (r0 + tau * dr).norm() - o.radius_m;
}
// Its centre at t = 0 is (10000, -700): on the reference path (y = 4 km) at t = 47 s.
const skein::Obstacle kCrossing{10000, -700, 300, 0, 100};

// DIR/moving.yaml: paper_arrow, 60 s, with kCrossing as its fourth obstacle.
fs::path movingArrow(const fs::path& dir) {
  std::ifstream base(std::string(SKEIN_SOURCE_DIR) + "/deploy/scenarios/paper_arrow.yaml");
  std::stringstream text;
  text << base.rdbuf();
  std::string yaml = text.str();
  yaml.replace(yaml.find("duration_s: 200"), 15, "duration_s: 60 ");
  const std::string after = "  - {x_m: 6500, y_m: 3000, radius_m: 400}";
  EXPECT_NE(yaml.find(after), std::string::npos);
  yaml.insert(yaml.find('\n', yaml.find(after)) + 1,
              "  - {x_m: 10000, y_m: -700, radius_m: 300, vx_mps: 0, vy_mps: 100}\n");
  std::ofstream(dir / "moving.yaml") << yaml;
  return dir / "moving.yaml";
}

// The clearances recomputed from the log: at the samples, over the chords (all obstacles), over
// the chords from the moving one, and from it left where it was at t = 0.
struct Minima {
  double sampled = std::numeric_limits<double>::infinity(), chords = sampled, moving = sampled,
         frozen = sampled;
};

Minima minimaOf(const fs::path& log, const std::vector<skein::Obstacle>& obstacles) {
  Minima m;
  for (const auto& [id, rows] : readRows(log)) {
    for (std::size_t i = 0; i < rows.size(); ++i) {
      for (const skein::Obstacle& o : obstacles) {
        const skein::Position c = o.centreAt(rows[i].t_s);
        m.sampled = std::min(m.sampled, std::hypot(rows[i].x_m - c.x(), rows[i].y_m - c.y()) - o.radius_m);
        if (i + 1 == rows.size()) continue;
        m.chords = std::min(m.chords, chordClearance(rows[i], rows[i + 1], o));
        if (!o.moving()) continue;
        m.moving = std::min(m.moving, chordClearance(rows[i], rows[i + 1], o));
        m.frozen = std::min(m.frozen, chordClearance(rows[i], rows[i + 1], {o.x_m, o.y_m, o.radius_m}));
      }
    }
  }
  return m;
}

std::string textOf(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(SimMovingObstacle, SummaryClearanceIsTheContinuousMinimumOfTheMovingObstacle) {
  const fs::path dir = fs::temp_directory_path() / ("skein_moving_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto r = skein::test::runCommand({SKEIN_SIM_BIN, "--quiet", "--scenario", movingArrow(dir).string(),
                                          "--out", (dir / "out").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = nlohmann::json::parse(textOf(dir / "out" / "summary.json"));
  const auto& listed = s["obstacle_maps"][0]["obstacles"];
  ASSERT_EQ(listed.size(), 4u);
  EXPECT_EQ(listed[3]["vy_mps"].get<double>(), 100);
  EXPECT_EQ(listed[0].size(), 3u);  // a static obstacle's entry keeps its keys

  const Minima m = minimaOf(dir / "out" / "log.csv", {{5000, 6000, 1000}, {3000, 2000, 500}, {6500, 3000, 400}, kCrossing});
  // The moving obstacle is the closest one, and where it was at t = 0 it would be far.
  EXPECT_EQ(m.moving, m.chords);
  EXPECT_LT(m.moving, 1000) << "the obstacle passes the formation";
  EXPECT_GT(m.frozen, 3000);
  EXPECT_NEAR(s["min_obstacle_clearance_sampled_m"].get<double>(), m.sampled, 1e-3);
  const double continuous = s["min_obstacle_clearance_m"].get<double>();
  EXPECT_LE(continuous, m.chords + 1e-3);
  EXPECT_GE(continuous, m.chords - 1.0);
  EXPECT_LE(continuous, s["min_obstacle_clearance_sampled_m"].get<double>());

  // The figure draws its track (centre at 0 and 60 s) and its circle at 0, 30 and 60 s; the
  // report says it moves.
  const std::string script = textOf(dir / "out/plots/gnuplot/trajectories.gp");
  for (const char* part : {"'data/obstacle_tracks.dat'", "\"t 30 s\"", "moves at 100 m/s towards 0°"})
    EXPECT_NE(script.find(part), std::string::npos) << part;
  EXPECT_NE(textOf(dir / "out/plots/data/obstacle_tracks.dat").find("10 -0.7 0\n10 5.3 60\n"), std::string::npos);
  EXPECT_NE(textOf(dir / "out/report.md").find("O4 moves at 100 m/s towards 0°"), std::string::npos);
  fs::remove_all(dir);
}
