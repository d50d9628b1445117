#pragma once
// The fixture of SafetyRows' tests (test_safety.cpp, test_moving_escapes.cpp): one UAV's
// problem and a set of inputs, rows added by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "skein/controller/nmpc.hpp"
#include "skein/safety/safety_rows.hpp"

namespace skein {

class SafetyRowsTest : public ::testing::Test {
 protected:
  SafetyRowsTest() : solver(params, kMaxSafetyRows), rows(solver) {
    rows.bind(pb, sp);
    pb.state << 0, 0, degToRad(90), 150, 0;
    pb.last_command << 150, 0;
    sp.tail = {degToRad(80), 0.01, std::atan(150 * 0.01 / 9.81)};
    for (int s = 0; s < params.horizon; ++s) {
      u[s] << 150 + 8 * s, 0.1 - 0.05 * s;
      z[2 * s] = u[s][0] / solver.scale()[2 * s];
      z[2 * s + 1] = u[s][1] / solver.scale()[2 * s + 1];
    }
  }
  void add(SafetyRow r) { sp.rows[sp.num_rows++] = r; }
  // The rows and Jacobian at z of a solver that has evaluated nothing before.
  struct Evaluated {
    int m = 0, n = 0;
    std::vector<double> c, jac;
  };
  Evaluated freshRowsAndJacobian() const {
    Evaluated e{sp.num_rows, 2 * params.horizon, {}, {}};
    e.c.resize(static_cast<std::size_t>(e.m));
    e.jac.resize(static_cast<std::size_t>(e.m * e.n));
    NmpcSolver fresh(params, kMaxSafetyRows);
    SafetyRows fresh_rows(fresh);
    fresh_rows.bind(pb, sp).evaluate(z, e.c.data(), e.jac.data());
    return e;
  }
  // Rows in the horizon and in each of the three continuations beyond it, sorted.
  void addRowsOfEveryPass() {
    add({SafetyRow::kPlane, 2, LookaheadKind::kNominal, -0.6, 0.8, 10.0, 2});
    add({SafetyRow::kCircle, 5, LookaheadKind::kEscapeLeft, 900, 400, 200, 0});
    add({SafetyRow::kPlane, 9, LookaheadKind::kNominal, 0.6, 0.8, 50.0, 2});
    add({SafetyRow::kCircle, 14, LookaheadKind::kEscapeLeft, 2000, 900, 400, 0});
    add({SafetyRow::kCircle, 30, LookaheadKind::kEscapeRight, 3000, -1500, 400, 1});
  }

  // Checks the Jacobian of the rows at z against central differences; returns their values.
  std::vector<double> expectJacobianMatchesFiniteDifferences() {
    const int m = sp.num_rows, n = 2 * params.horizon;
    std::vector<double> c(m), jac(static_cast<std::size_t>(m * n)), cp(m), cm(m);
    rows.evaluate(z, c.data(), jac.data());
    const double h = 1e-6;
    for (int i = 0; i < n; ++i) {
      double zp[2 * kMaxHorizon], zm[2 * kMaxHorizon];
      std::copy(z, z + n, zp);
      std::copy(z, z + n, zm);
      zp[i] += h;
      zm[i] -= h;
      rows.evaluate(zp, cp.data(), nullptr);
      rows.evaluate(zm, cm.data(), nullptr);
      for (int r = 0; r < m; ++r) {
        const double fd = (cp[r] - cm[r]) / (2 * h);
        EXPECT_NEAR(jac[static_cast<std::size_t>(r * n + i)], fd, 1e-5 * (1 + std::abs(fd)))
            << "row " << r << " variable " << i;
      }
    }
    return c;
  }

  ControllerParams params;  // safe mode by default
  NmpcSolver solver;
  SafetyRows rows;  // sp on pb, for solver
  NmpcProblem pb;
  SafetyProblem sp;
  InputSequence u{};
  double z[2 * kMaxHorizon] = {0};
};

}  // namespace skein
