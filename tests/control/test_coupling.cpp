#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "nudge/control/command_guard.hpp"
#include "nudge/control/condition.hpp"
#include "nudge/control/coupling.hpp"
#include "nudge/control/master_dynamics.hpp"

using namespace nudge;
using namespace nudge::control;

TEST(Coupling, PositionVelocityMapsHandleDisplacement) {
  const ControlSettings s = default_control_settings();
  const AxisMap map = AxisMap::shared_default();
  MasterState m;
  m.x << 0.05, 0.01, -0.02, 0.3, 0.0, 0.0;
  DirVec lambda;
  operator_commands(s.shared_pv, map, m, lambda);
  ASSERT_EQ(lambda.size(), 4);
  EXPECT_DOUBLE_EQ(lambda[0], s.shared_pv.k_lambda[0] * 0.05);  // n1 <- x
  EXPECT_DOUBLE_EQ(lambda[1], s.shared_pv.k_lambda[1] * 0.3);   // n2 <- rx
  EXPECT_DOUBLE_EQ(lambda[2], s.shared_pv.k_lambda[2] * 0.01);  // n3 <- y
  EXPECT_DOUBLE_EQ(lambda[3], s.shared_pv.k_lambda[3] * -0.02); // n4 <- z
}

TEST(Coupling, VelocityVelocityClutchDecouples) {
  const ControlSettings s = default_control_settings();
  const AxisMap map = AxisMap::identity(6);
  MasterState m;
  m.xd << 0.1, -0.2, 0.05, 0.4, 0.1, -0.3;
  DirVec lambda;
  operator_commands(s.teleop_vv, map, m, lambda);
  EXPECT_GT(lambda.norm(), 0.1);
  m.clutch = true;
  operator_commands(s.teleop_vv, map, m, lambda);
  EXPECT_EQ(lambda.norm(), 0.0);
  // While clutched the handle is free: no cue is rendered, only damping.
  DirVec cues = DirVec::Constant(6, 5.0);
  Wrench tau;
  bool sat = false;
  master_feedback(s.teleop_vv, map, m, cues, tau, sat);
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(tau[j], -s.teleop_vv.b_damping[j] * m.xd[j], 1e-12);
}

TEST(Coupling, BlockedAxesAreStiffAndCuesSaturate) {
  const ControlSettings s = default_control_settings();
  const AxisMap map = AxisMap::shared_default();
  MasterState m;
  m.x[4] = 0.05;  // ry: blocked in shared control
  DirVec cues = DirVec::Zero(4);
  Wrench tau;
  bool sat = false;
  master_feedback(s.shared_pv, map, m, cues, tau, sat);
  EXPECT_NEAR(tau[4], -s.shared_pv.k_block_Nm_per_rad * 0.05, 1e-12);
  cues << 100, 0, 100, 0;  // far beyond 30 N
  master_feedback(s.shared_pv, map, MasterState{}, cues, tau, sat);
  EXPECT_TRUE(sat);
  EXPECT_NEAR(tau.head<3>().norm(), 30.0, 1e-9);
  EXPECT_GT(tau[0], 0.0);  // direction kept
}

TEST(MasterDynamics, PositionVelocitySpringReturnsHandleToZero) {
  const ControlSettings s = default_control_settings();
  const AxisMap map = AxisMap::shared_default();
  MasterDynamics dev;
  MasterState start;
  start.x << 0.08, -0.05, 0.04, 0.3, 0.02, -0.02;
  dev.reset(start);
  DirVec cues = DirVec::Zero(4), lambda;
  for (int i = 0; i < 5000; ++i) {
    Wrench tau;
    bool sat;
    master_feedback(s.shared_pv, map, dev.state(), cues, tau, sat);
    dev.step(tau, Wrench::Zero(), 1e-3);
  }
  EXPECT_LT(dev.state().x.norm(), 1e-3);
  operator_commands(s.shared_pv, map, dev.state(), lambda);
  EXPECT_LT(lambda.norm(), 2e-3);
}

TEST(MasterDynamics, WorkspaceWallHoldsTheHandle) {
  MasterDynamics dev;
  Wrench push = Wrench::Zero();
  push[0] = 30.0;
  for (int i = 0; i < 5000; ++i) dev.step(Wrench::Zero(), push, 1e-3);
  // 30 N against a 5000 N/m wall: 6 mm beyond the 0.9 m radius.
  EXPECT_NEAR(dev.state().x[0], 0.9 + 30.0 / 5000.0, 1e-3);
  EXPECT_TRUE(dev.state().x.allFinite());
  Wrench nan = Wrench::Constant(std::numeric_limits<double>::quiet_NaN());
  dev.step(nan, nan, 1e-3);
  EXPECT_TRUE(dev.state().x.allFinite());
}

// The same limits on every joint: |q| ≤ q_abs, |q̇| ≤ qd, |q̈| ≤ qdd, 1 kHz.
static GuardLimits uniform_limits(double q_abs, double qd, double qdd) {
  GuardLimits lim;
  lim.q_min = JointVec::Constant(-q_abs);
  lim.q_max = JointVec::Constant(q_abs);
  lim.qd_max = JointVec::Constant(qd);
  lim.qdd_max = JointVec::Constant(qdd);
  lim.dt_s = 1e-3;
  return lim;
}

TEST(CommandGuard, KeepsDirectionAndRespectsLimits) {
  GuardLimits lim = uniform_limits(2.0, 1.0, 10.0);
  CommandGuard g(lim);
  JointVec q = JointVec::Zero(), cmd;
  JointVec req = JointVec::Zero();
  req << 4.0, 2.0, -1.0, 0.0, 0.5, 0.0;
  for (int i = 0; i < 1000; ++i) g.filter(q, req, cmd);
  EXPECT_TRUE(cmd.isApprox(req / 4.0, 1e-12));  // scaled as a whole
  // Acceleration limit per tick.
  JointVec prev = cmd;
  g.filter(q, -req, cmd);
  EXPECT_LE((cmd - prev).cwiseAbs().maxCoeff(), 10.0 * 1e-3 + 1e-12);
  // Non-finite request: decelerates to rest.
  JointVec nan = JointVec::Constant(std::numeric_limits<double>::quiet_NaN());
  std::uint32_t flags = 0;
  for (int i = 0; i < 200; ++i) flags = g.filter(q, nan, cmd);
  EXPECT_TRUE(flags & kGuardNonFinite);
  EXPECT_EQ(cmd.norm(), 0.0);
}

// Stop request: rest after exactly ceil(stop_time/dt) ticks from full speed, the joint
// velocities staying proportional (path kept), then filter() accelerates from rest again.
TEST(CommandGuard, StopRampsToRestWithinStopTime) {
  GuardLimits lim = uniform_limits(10.0, 2.0, 10.0);
  lim.stop_time_s = 0.003;
  CommandGuard g(lim);
  JointVec q = JointVec::Zero(), cmd, req = JointVec::Zero();  // the padding joint at rest
  req << 1.5, -0.75, 0.3, 0.0, 0.009, -1.5;
  for (int i = 0; i < 2000; ++i) g.filter(q, req, cmd);
  ASSERT_TRUE(cmd.isApprox(req, 1e-12));
  JointVec v0 = cmd;
  v0[4] = 0.0;  // 0.009 rad/s is below one tick of qdd_max: stopped on the first tick
  g.stop(cmd);
  EXPECT_TRUE(cmd.isApprox(v0 * (2.0 / 3.0), 1e-12));
  EXPECT_EQ(cmd[4], 0.0);
  g.stop(cmd);
  EXPECT_TRUE(cmd.isApprox(v0 / 3.0, 1e-12));
  EXPECT_EQ(g.stop(cmd), kGuardStopping);
  EXPECT_EQ(cmd.cwiseAbs().maxCoeff(), 0.0);
  g.stop(cmd);
  EXPECT_EQ(cmd.cwiseAbs().maxCoeff(), 0.0);
  // Leaving the stop: back under the acceleration limit from rest.
  g.filter(q, req, cmd);
  EXPECT_NEAR(cmd.cwiseAbs().maxCoeff(), 10.0 * 1e-3, 1e-12);
  // Slow motion stops at least as fast as qdd_max allows: 0.02 rad/s in 2 ticks.
  g.filter(q, req, cmd);  // |q̇| ≤ 0.02 rad/s
  int ticks = 0;
  while (cmd.cwiseAbs().maxCoeff() > 0.0 && ticks < 100) {
    g.stop(cmd);
    ++ticks;
  }
  EXPECT_EQ(ticks, 2);
  // A non-finite memory never leaks into a stop.
  g.reset(JointVec::Constant(std::numeric_limits<double>::quiet_NaN()));
  g.stop(cmd);
  EXPECT_EQ(cmd.norm(), 0.0);
}

TEST(CommandGuard, NoJointPassesItsLimit) {
  GuardLimits lim = uniform_limits(1.0, 2.0, 5.0);
  CommandGuard g(lim);
  JointVec q = JointVec::Zero(), cmd, req = JointVec::Constant(2.0);
  double q_peak = -10;
  for (int i = 0; i < 5000; ++i) {
    g.filter(q, req, cmd);
    q += cmd * lim.dt_s;
    q_peak = std::max(q_peak, q.maxCoeff());
  }
  EXPECT_LE(q_peak, 1.0 + 1e-9);
  EXPECT_GT(q_peak, 0.99);
}

// master_feedback computes the force and torque norms only near or over their limits; at and
// around the limits (a few ulps and 1e-12 relative either side) its wrench and flag are bit
// for bit those of the plain formula: t scaled by limit/‖t‖ whenever ‖t‖ > limit.
TEST(Coupling, SaturationNearTheLimitsIsThePlainFormula) {
  const ControlSettings s = default_control_settings();
  const CouplingParams& p = s.shared_pv;
  const AxisMap map = AxisMap::shared_default();
  const FeedbackGains gains = feedback_gains(p, map);
  const MasterState m;
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int saturated_count = 0;
  for (int it = 0; it < 20000; ++it) {
    DirVec dir(map.dof);
    for (int i = 0; i < map.dof; ++i) dir[i] = u(g);
    // The wrench these cues make, then scaled so its force part sits at the limit (the cues
    // of the shared map act on translations and rotations alike).
    Wrench t0 = -(gains.k.cwiseProduct(m.x) + gains.b.cwiseProduct(m.xd));
    for (int i = 0; i < map.dof; ++i) t0[map.axis[i]] += p.cue_gain * map.sign[i] * dir[i];
    const double f0 = t0.head<3>().norm(), r0 = t0.tail<3>().norm();
    const double target = (it % 2 == 0) ? p.max_force_N / std::max(f0, 1e-300) : p.max_torque_Nm / std::max(r0, 1e-300);
    double scale = target * (1.0 + (it % 3 == 0 ? 1e-12 : 1e-15) * u(g));
    for (int k = static_cast<int>(it % 7) - 3; k != 0; k += (k > 0 ? -1 : 1))
      scale = std::nextafter(scale, k > 0 ? 2.0 * scale : 0.0);
    const DirVec cues = scale * dir;
    Wrench tau;
    bool sat = false;
    master_feedback(p, gains, map, m, cues, tau, sat);
    // The plain formula.
    Wrench t = -(gains.k.cwiseProduct(m.x) + gains.b.cwiseProduct(m.xd));
    for (int i = 0; i < map.dof; ++i) t[map.axis[i]] += p.cue_gain * map.sign[i] * cues[i];
    bool ref_sat = false;
    const double f = t.head<3>().norm(), r = t.tail<3>().norm();
    if (f > p.max_force_N) t.head<3>() *= p.max_force_N / f, ref_sat = true;
    if (r > p.max_torque_Nm) t.tail<3>() *= p.max_torque_Nm / r, ref_sat = true;
    ASSERT_EQ(sat, ref_sat) << it;
    ASSERT_EQ(std::memcmp(tau.data(), t.data(), sizeof(double) * 6), 0) << it;
    saturated_count += sat;
  }
  EXPECT_GT(saturated_count, 1000);   // both sides of the limits were tried
  EXPECT_LT(saturated_count, 19000);
}
