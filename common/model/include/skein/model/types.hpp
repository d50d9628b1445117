#pragma once
// Basic vector types and the fixed capacities that let every workspace be sized once.
#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace skein {

constexpr int kStateDim = 5;  // s = [x, y, psi, v, gamma] (docs/paper.md, "The vehicle")
constexpr int kInputDim = 2;  // u = [v^c, gamma^c]
constexpr int kMaxHorizon = 20;
// Steps of a plan (safe mode's L): L + 1 <= 32 points, the IDL's MAX_TRAJECTORY_POINTS.
constexpr int kMaxLookahead = 31;
constexpr int kMaxObstacleLookahead = 120;  // steps of the obstacle look-ahead (safe mode)

using StateVector = Eigen::Matrix<double, kStateDim, 1>;
using InputVector = Eigen::Matrix<double, kInputDim, 1>;
using StateMatrix = Eigen::Matrix<double, kStateDim, kStateDim>;
using InputMatrix = Eigen::Matrix<double, kStateDim, kInputDim>;
using Position = Eigen::Vector2d;

enum StateIndex : int { kX = 0, kY = 1, kHeading = 2, kSpeed = 3, kRoll = 4 };
enum InputIndex : int { kCmdSpeed = 0, kCmdRoll = 1 };

// Positions over a plan, s = 0..L (N in paper mode, the look-ahead L in safe mode).
using PositionTrajectory = std::array<Position, kMaxLookahead + 1>;

constexpr double kPi = 3.14159265358979323846;
inline constexpr double degToRad(double deg) { return deg * kPi / 180.0; }
inline constexpr double radToDeg(double rad) { return rad * 180.0 / kPi; }

// Wraps an angle difference to (-pi, pi] (docs/paper.md, "Frames, units and conventions").
double wrapAngle(double angle_rad);

}  // namespace skein
