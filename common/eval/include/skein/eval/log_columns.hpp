#pragma once
// The columns of log.csv, in order, each named once: the writer (logCsvRow) and every reader
// (skein-plot, the tests) refer to a column by its LogColumn.
#include <cstddef>
#include <iterator>

// X(enumerator, name), in the file's order.
#define SKEIN_LOG_COLUMNS(X)                                                                    \
  X(kStep, "step") X(kTime, "t_s") X(kId, "id") X(kX, "x_m") X(kY, "y_m")                      \
  X(kHeading, "heading_rad") X(kSpeed, "speed_mps") X(kRoll, "roll_rad")                        \
  X(kCmdSpeed, "cmd_speed_mps") X(kCmdRoll, "cmd_roll_rad") X(kXDesired, "x_des_m")             \
  X(kYDesired, "y_des_m") X(kHeadingDesired, "heading_des_rad")                                 \
  X(kDistanceError, "distance_error_m") X(kPriorityRank, "priority_rank")                       \
  X(kObstacleActive, "obstacle_active") X(kAvoidingIds, "avoiding_ids")                         \
  X(kPlanAgeSteps, "plan_age_steps") X(kSolveUs, "solve_us") X(kIterations, "iterations")       \
  X(kSolverStatus, "solver_status") X(kCost, "cost") X(kFallback, "fallback")                   \
  X(kSafetyRows, "safety_rows") X(kSafetyViolation, "safety_violation_m")                       \
  X(kSafetyFallback, "safety_fallback") X(kPredictions, "neighbour_predictions")

namespace skein {

#define SKEIN_LOG_COLUMN_ENUMERATOR(e, name) e,
enum class LogColumn : std::size_t { SKEIN_LOG_COLUMNS(SKEIN_LOG_COLUMN_ENUMERATOR) };
#undef SKEIN_LOG_COLUMN_ENUMERATOR

#define SKEIN_LOG_COLUMN_NAME(e, name) name,
inline constexpr const char* kLogColumnNames[] = {SKEIN_LOG_COLUMNS(SKEIN_LOG_COLUMN_NAME)};
#undef SKEIN_LOG_COLUMN_NAME
inline constexpr std::size_t kLogColumnCount = std::size(kLogColumnNames);

constexpr const char* columnName(LogColumn c) {
  return kLogColumnNames[static_cast<std::size_t>(c)];
}
constexpr LogColumn logColumn(std::size_t i) { return static_cast<LogColumn>(i); }

}  // namespace skein
