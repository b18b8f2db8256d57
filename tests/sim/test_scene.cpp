#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "nudge/math/lie.hpp"
#include "nudge/model/inverse.hpp"
#include "nudge/sim/kinematic_slave.hpp"
#include "nudge/sim/scene.hpp"

inline constexpr int kViperDof = 6;  // the 6-joint Viper S850 these tests drive

namespace nudge::sim {
namespace {

// The ideal top grasp of the block at o: Z_G = −Z_O, X_G = Y_O, TCP at the centre.
Pose ideal_grasp(const Pose& o) {
  Mat3 r;
  r.col(0) = o.linear().col(1);
  r.col(1) = o.linear().col(0);
  r.col(2) = -o.linear().col(2);
  return make_pose(r, o.translation());
}

TEST(Scene, HomePoseIsRegularAndAwayFromTheBlock) {
  const Scene s = default_scene();
  const model::Model m = scene_robot(s);
  ASSERT_TRUE(model::within_limits(m, s.q_home));
  model::Data d;
  model::forward_kinematics(m, s.q_home, d);
  const Vec3 to_obj = object_rest_pose(s).translation() - d.base_T_tool.translation();
  EXPECT_GT(to_obj.norm(), 0.3);
  EXPECT_LT(to_obj.norm(), 0.4);
  const double off_axis = std::acos(d.base_T_tool.linear().col(2).dot(to_obj.normalized()));
  EXPECT_GT(off_axis, 0.3);  // not pointing at the block
  JointInverse j_inv;
  model::InverseInfo info;
  model::damped_inverse_local(m, d, model::Frame::kTool, {}, j_inv, info);
  EXPECT_FALSE(info.damped);
  EXPECT_GT(std::abs(std::sin(s.q_home[4])), 0.5);       // wrist
  EXPECT_GT(std::abs(s.q_home[2] - 1.78947), 0.5);       // elbow
  EXPECT_GT(s.gripper.max_opening_m, s.object.size_m.y());
}

TEST(Scene, GraspCheckClosedForms) {
  const Scene s = default_scene();
  const Pose o = object_rest_pose(s);
  const Pose g = ideal_grasp(o);
  const double open = s.gripper.max_opening_m;
  EXPECT_TRUE(check_grasp(s, g, o, open).ok);
  // Fingers the other way round hold it too.
  Pose g2 = g;
  g2.linear() = g.linear() * rot_z(std::numbers::pi);
  EXPECT_TRUE(check_grasp(s, g2, o, open).ok);
  // Tilted 20° about X_G: the approach axis is off by exactly 20°.
  Pose tilt = g;
  tilt.linear() = g.linear() * Eigen::AngleAxisd(20.0 * std::numbers::pi / 180, Vec3::UnitX()).toRotationMatrix();
  const GraspCheck ct = check_grasp(s, tilt, o, open);
  EXPECT_NEAR(ct.axis_angle_rad, 20.0 * std::numbers::pi / 180, 1e-9);
  EXPECT_STREQ(ct.failed, "axis");
  // Turned 20° about Z_G: fingers across the block at 20°.
  Pose turn = g;
  turn.linear() = g.linear() * rot_z(20.0 * std::numbers::pi / 180);
  EXPECT_NEAR(check_grasp(s, turn, o, open).finger_angle_rad, 20.0 * std::numbers::pi / 180, 1e-9);
  EXPECT_STREQ(check_grasp(s, turn, o, open).failed, "finger");
  // Across: room is (0.12 − 0.09)/2 = 1.5 cm either side.
  Pose across = g;
  across.translation() += o.linear().col(1) * 0.014;
  EXPECT_TRUE(check_grasp(s, across, o, open).ok);
  across.translation() += o.linear().col(1) * 0.002;
  EXPECT_STREQ(check_grasp(s, across, o, open).failed, "across");
  // Too high: fingertips overlap the block by less than 8 mm.
  Pose high = g;
  high.translation().z() += 0.008;
  EXPECT_NEAR(check_grasp(s, high, o, open).finger_overlap_m, 0.007, 1e-12);
  EXPECT_STREQ(check_grasp(s, high, o, open).failed, "depth");
  // Closing from a half-open gripper narrower than the block.
  EXPECT_STREQ(check_grasp(s, g, o, 0.085).failed, "opening");
}

TEST(KinematicSlave, RespectsRateAndPositionLimits) {
  const Scene s = default_scene();
  KinematicSlave slave(s);
  const model::Model& m = slave.robot();
  hw::SlaveCommand cmd;
  cmd.qd = JointVec::Constant(100.0);  // far above every limit
  JointVec prev_qd = slave.state().qd;
  for (int k = 0; k < 5000; ++k) {
    slave.step(cmd, 1e-3);
    const hw::SlaveState& st = slave.state();
    for (int i = 0; i < kViperDof; ++i) {
      EXPECT_LE(std::abs(st.qd[i]), m.qd_max[i] + 1e-12);
      if (st.qd[i] != 0.0) {
        EXPECT_LE(std::abs(st.qd[i] - prev_qd[i]), m.qdd_max[i] * 1e-3 + 1e-12);
      }
      EXPECT_LE(st.q[i], m.q_max[i]);
      EXPECT_GE(st.q[i], m.q_min[i]);
    }
    prev_qd = st.qd;
  }
  EXPECT_GT(slave.state().joint_limit_clamps, 0u);
  // NaN command: stop (decelerate), no NaN in the state.
  cmd.qd[0] = std::nan("");
  slave.step(cmd, 1e-3);
  EXPECT_TRUE(slave.state().q.allFinite());
}

// The slave evaluates its kinematics only when needed (table contact is skipped while a
// motion bound proves the TCP is above the table). Against forward kinematics computed here
// on every tick: table contact is exact on every tick, through random joint motions that
// take the TCP down through the table top and back.
TEST(KinematicSlave, TableContactIsExactOnEveryTickWithoutKinematicsOnEveryTick) {
  const Scene s = default_scene();
  KinematicSlave slave(s);
  const model::Model& m = slave.robot();
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  model::Data d;
  int contact = 0, free = 0;
  hw::SlaveCommand cmd;
  Jacobian j;
  JointVec noise = JointVec::Zero();
  for (int k = 0; k < 20000; ++k) {
    if (k % 200 == 0)
      for (int i = 0; i < kViperDof; ++i) noise[i] = 0.2 * n(rng);
    // Down the gradient of the TCP height for 1.5 s, then up for 1.5 s, plus a random drift.
    model::forward_kinematics(m, slave.state().q, d);
    model::jacobian_base(m, d, model::Frame::kTool, j);
    const double down = (k / 1500) % 2 == 0 ? 1.0 : -1.0;
    cmd.qd = -down * 0.8 * j.row(2).transpose().normalized() + noise;
    slave.step(cmd, 1e-3);
    model::forward_kinematics(m, slave.state().q, d);
    const bool below = d.base_T_tool.translation().z() < 0.0;
    ASSERT_EQ(slave.state().table_contact, below) << "tick " << k << " z " << d.base_T_tool.translation().z();
    (below ? contact : free)++;
    if (k % 1000 == 999) {
      ASSERT_TRUE(slave.base_T_tool().isApprox(d.base_T_tool, 1e-15));
    }
  }
  EXPECT_GT(contact, 200);  // both sides of the table top were visited
  EXPECT_GT(free, 200);
}

// Speeding up at the rated acceleration, braking (toward a slower command, or to rest before a
// reversal) at brake_decel_scale times it: a stop ramp of the guard is followed in a few ticks.
TEST(KinematicSlave, AcceleratesAtTheRatedLimitAndBrakesFaster) {
  Scene s = default_scene();
  s.brake_decel_scale = 10.0;
  KinematicSlave slave(s);
  const model::Model& m = slave.robot();
  const double a = m.qdd_max[0], dt = 1e-3;
  hw::SlaveCommand cmd;
  cmd.qd[0] = 0.5;
  slave.step(cmd, dt);
  EXPECT_NEAR(slave.state().qd[0], a * dt, 1e-12);
  for (int k = 0; k < 1000; ++k) slave.step(cmd, dt);
  ASSERT_NEAR(slave.state().qd[0], 0.5, 1e-12);
  cmd.qd[0] = 0.45;  // slower: one braking tick reaches it (0.05 < 10·a·dt)
  slave.step(cmd, dt);
  EXPECT_NEAR(slave.state().qd[0], 0.45, 1e-12);
  cmd.qd[0] = 0.0;
  slave.step(cmd, dt);
  EXPECT_NEAR(slave.state().qd[0], 0.45 - 10.0 * a * dt, 1e-12);
  int ticks = 1;
  while (slave.state().qd[0] != 0.0 && ticks < 1000) {
    slave.step(cmd, dt);
    ++ticks;
  }
  EXPECT_EQ(ticks, static_cast<int>(std::ceil(0.45 / (10.0 * a * dt))));
  // Reversal: brakes to rest fast, then speeds up the other way at the rated limit only.
  for (int k = 0; k < 1000; ++k) slave.step(hw::SlaveCommand{JointVec::Unit(0) * 0.2, false}, dt);
  cmd.qd[0] = -0.2;
  double prev = slave.state().qd[0];
  bool crossed = false;
  for (int k = 0; k < 200; ++k) {
    slave.step(cmd, dt);
    const double v = slave.state().qd[0];
    if (prev <= 0.0) {
      EXPECT_LE(std::abs(v - prev), a * dt + 1e-12);
      crossed = true;
    }
    prev = v;
  }
  EXPECT_TRUE(crossed);
  EXPECT_NEAR(slave.state().qd[0], -0.2, 1e-12);
}

TEST(KinematicSlave, GripperStrokeAndGraspOnlyWhenPlaced) {
  Scene s = default_scene();
  KinematicSlave slave(s);
  hw::SlaveCommand cmd;
  cmd.close_gripper = true;
  // Far from the block: the fingers close fully, nothing is held.
  const double full_ticks = s.gripper.close_time_s / 1e-3;
  for (int k = 0; k < full_ticks - 5; ++k) slave.step(cmd, 1e-3);
  EXPECT_FALSE(slave.state().gripper_closed);
  for (int k = 0; k < 10; ++k) slave.step(cmd, 1e-3);
  EXPECT_TRUE(slave.state().gripper_closed);
  EXPECT_FALSE(slave.state().object_grasped);
  EXPECT_NEAR(slave.state().gripper_opening_m, s.gripper.min_opening_m, 1e-12);
  // Reset with the block placed exactly at the TCP in the ideal grasp orientation.
  slave.reset(s.q_home, Pose::Identity());
  const Pose tool = slave.base_T_tool();
  Mat3 r_o;  // block axes from the tool axes: X_O = Y_G, Y_O = X_G, Z_O = −Z_G
  r_o.col(0) = tool.linear().col(1);
  r_o.col(1) = tool.linear().col(0);
  r_o.col(2) = -tool.linear().col(2);
  slave.reset(s.q_home, make_pose(r_o, tool.translation()));
  for (int k = 0; k < 300; ++k) slave.step(cmd, 1e-3);
  EXPECT_TRUE(slave.state().object_grasped);
  EXPECT_NEAR(slave.state().gripper_opening_m, s.object.size_m.y(), 1e-12);
  // The held block follows the gripper.
  hw::SlaveCommand move = cmd;
  move.qd[1] = -0.2;
  for (int k = 0; k < 200; ++k) slave.step(move, 1e-3);
  const Pose rel = slave.base_T_tool().inverse() * slave.state().base_T_object;
  EXPECT_LT(rel.translation().norm(), 1e-9);
  // Opening drops it flat on the table.
  hw::SlaveCommand open;
  slave.step(open, 1e-3);
  EXPECT_FALSE(slave.state().object_grasped);
  EXPECT_NEAR(slave.state().base_T_object.translation().z(), 0.5 * s.object.size_m.z(), 1e-12);
}

}  // namespace
}  // namespace nudge::sim
