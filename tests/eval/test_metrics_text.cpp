// Run metrics' text: log.csv's header and rows, and the result table printed after a run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "skein/controller/nmpc.hpp"
#include "support/metrics_fixture.hpp"

namespace skein::test {
namespace {

using MetricsText = MetricsTest;

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream is(line);
  while (std::getline(is, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string stripNewline(std::string s) {
  if (!s.empty() && s.back() == '\n') s.pop_back();
  return s;
}

// The file's format as its readers outside this code (scripts, notebooks) see it: a change to
// log_columns.hpp shows here.
TEST_F(MetricsText, CsvHeaderIsExact) {
  EXPECT_EQ(logCsvHeader(),
            "step,t_s,id,x_m,y_m,heading_rad,speed_mps,roll_rad,cmd_speed_mps,cmd_roll_rad,"
            "x_des_m,y_des_m,heading_des_rad,distance_error_m,priority_rank,obstacle_active,"
            "avoiding_ids,plan_age_steps,solve_us,iterations,solver_status,cost,fallback,"
            "safety_rows,safety_violation_m,safety_fallback,neighbour_predictions\n");
}

TEST_F(MetricsText, CsvRowMatchesHeader) {
  const auto header = splitFields(stripNewline(logCsvHeader()));
  ASSERT_EQ(header.size(), kLogColumnCount);

  StepRecord r = row(7, 2, 0.1 + 0.2);
  r.state.x_m = 1.0 / 3.0;
  r.state.heading_rad = -2.718281828459045;
  r.command << 151.25, degToRad(-17);
  r.avoiding_ids = {1, 3};
  r.plan_ages_steps = {1, 2, 3};
  r.obstacle_active = true;
  r.solve_us = 1234.56;
  r.iterations = 42;
  r.cost = 0.123456789012345;
  r.priority_rank = 2;
  r.safety_rows = 17;
  r.safety_violation_m = 2.5;
  r.safety_fallback = true;
  r.predictions = {{3, Position(0.1, -2.5)}, {4, Position(1e5 / 3, 7)}};
  const std::string line = logCsvRow(r);
  ASSERT_FALSE(line.empty());
  EXPECT_EQ(line.back(), '\n');
  EXPECT_EQ(std::count(line.begin(), line.end(), '\n'), 1);
  const auto f = splitFields(stripNewline(line));
  ASSERT_EQ(f.size(), header.size());
  auto field = [&](LogColumn c) {
    const auto it = std::find(header.begin(), header.end(), columnName(c));
    return f[static_cast<std::size_t>(it - header.begin())];
  };
  EXPECT_EQ(field(LogColumn::kStep), "7");
  EXPECT_EQ(field(LogColumn::kId), "2");
  EXPECT_EQ(std::strtod(field(LogColumn::kX).c_str(), nullptr), 1.0 / 3.0);  // round-trips exactly
  EXPECT_EQ(std::strtod(field(LogColumn::kHeading).c_str(), nullptr), -2.718281828459045);
  EXPECT_EQ(std::strtod(field(LogColumn::kCmdRoll).c_str(), nullptr), degToRad(-17));
  EXPECT_EQ(std::strtod(field(LogColumn::kDistanceError).c_str(), nullptr), 0.1 + 0.2);
  EXPECT_EQ(field(LogColumn::kObstacleActive), "1");
  EXPECT_EQ(field(LogColumn::kAvoidingIds), "1;3");
  EXPECT_EQ(field(LogColumn::kPlanAgeSteps), "1;2;3");
  EXPECT_EQ(field(LogColumn::kSolveUs), "1234.6");
  EXPECT_EQ(field(LogColumn::kIterations), "42");
  EXPECT_EQ(field(LogColumn::kSolverStatus), toString(SolverStatus::kConverged));
  EXPECT_EQ(field(LogColumn::kCost), "0.123456789");
  EXPECT_EQ(field(LogColumn::kPriorityRank), "2");
  EXPECT_EQ(field(LogColumn::kFallback), "0");
  EXPECT_EQ(field(LogColumn::kSafetyRows), "17");
  EXPECT_EQ(field(LogColumn::kSafetyViolation), "2.500");
  EXPECT_EQ(field(LogColumn::kSafetyFallback), "1");
  EXPECT_EQ(field(LogColumn::kPredictions), "3:0.1:-2.5;4:33333.333333333336:7");

  // Empty lists leave empty fields; the count stays the same.
  StepRecord q = row(0, 1);
  q.fallback_used = true;
  const auto g = splitFields(stripNewline(logCsvRow(q)));
  ASSERT_EQ(g.size(), header.size());
  EXPECT_EQ(g[16], "");
  EXPECT_EQ(g[17], "");
  EXPECT_EQ(g[15], "0");
  EXPECT_EQ(g[22], "1");
}

TEST_F(MetricsText, ResultTableShowsEveryUavAndTheSafetyLines) {
  const auto rs = run(200, [](int id, double t) { return id == 1 && t >= 30 ? 5.0 : 100.0; });
  const std::string table = formatResultTable(summary(rs));
  std::istringstream is(table);
  std::string line;
  int uav_rows = 0;
  bool saw_dash = false;
  while (std::getline(is, line)) {
    std::istringstream ls(line);
    std::string first, second;
    ls >> first >> second;
    if (first == "1" || first == "2" || first == "3") {
      ++uav_rows;
      if (first == "1") {
        EXPECT_EQ(second, "30.0");
      }
      if (first == "2") saw_dash = second == "-";
    }
  }
  EXPECT_EQ(uav_rows, 3);
  EXPECT_TRUE(saw_dash);
  for (const char* text : {"min separation", "collisions", "min obstacle clearance",
                           "obstacle incursions", "bound violations", "wall time"})
    EXPECT_NE(table.find(text), std::string::npos) << text;
  EXPECT_NE(table.find("(UAV 1 - UAV 2)"), std::string::npos);
  // The continuous-time figures, the sampled ones beside them in brackets.
  EXPECT_NE(table.find("[sampled 2000.00 m]"), std::string::npos);
  EXPECT_NE(table.find("0 steps  [sampled 0]"), std::string::npos);
  // Tolerates an empty summary.
  EXPECT_NO_THROW(formatResultTable(nlohmann::json::object()));
  if (std::getenv("SKEIN_PRINT_TABLE") != nullptr) std::cout << table;
}

}  // namespace
}  // namespace skein::test
