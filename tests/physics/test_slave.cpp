// Joint-level behaviour of the MuJoCo slave: gravity compensation, velocity tracking,
// joint limits, bad input, and contact of the gripper with the table.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include <mujoco/mujoco.h>

#include "physics_test_util.hpp"

namespace nudge::physics {
namespace {

using test::object_rest;
using test::robot;
using test::scene;

double max_drift_under_zero_command(const PhysicsOptions& opt, double seconds) {
  const auto s = scene();
  MujocoSlave slave(robot(s), opt);
  slave.reset(s.q_home, object_rest(s));
  const JointVec q0 = slave.state().q;
  double worst = 0.0;
  test::hold(slave, seconds, false, [&] { worst = std::max(worst, (slave.state().q - q0).cwiseAbs().maxCoeff()); });
  return worst;
}

TEST(MujocoSlave, GravityCompensationHoldsTheArmStill) {
  const PhysicsOptions opt = slaves::physics_options(scene());
  EXPECT_LT(max_drift_under_zero_command(opt, 1.5), 2e-5);
  // Without the qfrc_bias term the same PD sags visibly: the compensation does the work.
  PhysicsOptions no_comp = opt;
  no_comp.control.gravity_compensation = false;
  EXPECT_GT(max_drift_under_zero_command(no_comp, 1.5), 1e-3);
}

TEST(MujocoSlave, TheBlockRestsOnTheTable) {
  const auto s = scene();
  MujocoSlave slave(robot(s), slaves::physics_options(s));
  slave.reset(s.q_home, object_rest(s));
  test::hold(slave, 1.0, false);
  const Pose& obj = slave.state().base_T_object;
  EXPECT_LT((obj.translation() - object_rest(s).translation()).norm(), 5e-4);
  EXPECT_LT(Eigen::AngleAxisd(obj.linear() * object_rest(s).linear().transpose()).angle(), 1e-3);
  EXPECT_TRUE(slave.contacts().object_on_table);
  EXPECT_FALSE(slave.state().object_grasped);
  EXPECT_FALSE(slave.state().table_contact);
  EXPECT_EQ(slave.table_contact_ticks(), 0u);
}

TEST(MujocoSlave, TracksJointVelocityCommands) {
  const auto s = scene();
  MujocoSlave slave(robot(s), slaves::physics_options(s));
  slave.reset(s.q_home, object_rest(s));
  const JointVec amp = (JointVec() << 0.4, 0.3, 0.4, 0.8, 0.8, 1.0, 0.0).finished();
  const double f_hz = 0.5, dt = 1e-3;
  JointVec q_int = slave.state().q;
  double sq_err = 0.0, pos_err = 0.0;
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * dt;
    hw::SlaveCommand cmd;
    cmd.qd = amp * std::sin(2 * std::numbers::pi * f_hz * t);
    ASSERT_EQ(slave.step(cmd, dt), hw::SlaveStatus::kOk);
    q_int += cmd.qd * dt;
    if (t > 0.2) {
      sq_err += (slave.state().qd - cmd.qd).squaredNorm();
      pos_err = std::max(pos_err, (slave.state().q - q_int).cwiseAbs().maxCoeff());
      ++n;
    }
  }
  EXPECT_LT(std::sqrt(sq_err / n), 0.005);  // rad/s RMS over all joints
  EXPECT_LT(pos_err, 3e-4);                 // rad: the arm stays on the integrated command
  EXPECT_NEAR(slave.state().t_s, 2.0, 1e-9);
}

TEST(MujocoSlave, LongerDtRunsSeveralPhysicsSteps) {
  const auto s = scene();
  MujocoSlave slave(robot(s), slaves::physics_options(s));
  slave.reset(s.q_home, object_rest(s));
  hw::SlaveCommand cmd;
  cmd.qd[0] = 0.2;
  EXPECT_EQ(slave.step(cmd, 0.004), hw::SlaveStatus::kOk);
  EXPECT_NEAR(slave.state().t_s, 0.004, 1e-12);
}

TEST(MujocoSlave, JointLimitStopsAndCountsClamps) {
  const auto s = scene();
  const model::Model m = robot(s);
  MujocoSlave slave(m, slaves::physics_options(s));
  JointVec q0 = s.q_home;
  q0[0] = m.q_max[0] - 0.02;
  slave.reset(q0, object_rest(s));
  hw::SlaveCommand cmd;
  cmd.qd[0] = 0.5;
  int clamped = 0;
  for (int k = 0; k < 300; ++k)
    if (slave.step(cmd, 1e-3) == hw::SlaveStatus::kClamped) ++clamped;
  // 0.02 rad at 0.5 rad/s takes 40 ms; the other ~260 ticks push against the limit.
  EXPECT_GT(clamped, 240);
  EXPECT_EQ(slave.state().joint_limit_clamps, static_cast<std::uint64_t>(clamped));
  EXPECT_LE(slave.state().q[0], m.q_max[0] + 1e-3);
  EXPECT_GT(slave.state().q[0], m.q_max[0] - 2e-3);
  // Moving back inward is not a clamp.
  cmd.qd[0] = -0.5;
  EXPECT_EQ(slave.step(cmd, 1e-3), hw::SlaveStatus::kOk);
}

TEST(MujocoSlave, NonFiniteInputIsAFaultWithoutMotion) {
  const auto s = scene();
  MujocoSlave slave(robot(s), slaves::physics_options(s));
  slave.reset(s.q_home, object_rest(s));
  const JointVec q0 = slave.state().q;
  hw::SlaveCommand cmd;
  cmd.qd[2] = std::nan("");
  EXPECT_EQ(slave.step(cmd, 1e-3), hw::SlaveStatus::kFault);
  EXPECT_EQ(slave.step(hw::SlaveCommand{}, std::nan("")), hw::SlaveStatus::kFault);
  EXPECT_EQ(slave.step(hw::SlaveCommand{}, -1e-3), hw::SlaveStatus::kFault);
  EXPECT_EQ(slave.state().q, q0);
  EXPECT_EQ(slave.state().t_s, 0.0);
  JointVec bad = s.q_home;
  bad[1] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(slave.reset(bad, object_rest(s)), std::invalid_argument);
}

// A MuJoCo fatal error (mju_error) inside a step: here the mjData stack made too small, so
// MuJoCo's next stack allocation fails. Without nudge's hook MuJoCo prints, waits for Enter
// and exits the process; with it the step is a fault and the slave stays usable after reset().
TEST(MujocoSlave, MujocoFatalErrorInAStepIsAFaultNotAnExit) {
  const auto s = scene();
  MujocoSlave slave(robot(s), slaves::physics_options(s));
  slave.reset(s.q_home, object_rest(s));
  mjData* d = slave.mj_data_mutable();
  const int nstack = d->nstack;
  d->nstack = d->pstack + 4;
  EXPECT_EQ(slave.step(hw::SlaveCommand{}, 1e-3), hw::SlaveStatus::kFault);
  EXPECT_EQ(slave.fatal_errors(), 1u);
  EXPECT_NE(std::string(slave.last_fatal_error()).find("Stack overflow"), std::string::npos) << slave.last_fatal_error();
  EXPECT_TRUE(slave.state().q.allFinite());
  EXPECT_EQ(slave.step(hw::SlaveCommand{}, 1e-3), hw::SlaveStatus::kFault) << "still broken";
  d->nstack = nstack;
  slave.reset(s.q_home, object_rest(s));
  hw::SlaveCommand move;
  move.qd[0] = 0.1;
  for (int k = 0; k < 20; ++k) ASSERT_NE(slave.step(move, 1e-3), hw::SlaveStatus::kFault) << k;
  EXPECT_GT(slave.state().q[0], s.q_home[0]);
  EXPECT_EQ(slave.fatal_errors(), 1u);
}

TEST(MujocoSlaveDeathTest, MujocoFatalErrorOutsideAGuardedCallAbortsWithTheMessage) {
  const auto s = scene();
  MujocoSlave slave(robot(s), slaves::physics_options(s));  // installs the hook
  EXPECT_DEATH(mju_error("synthetic fatal error"), "MuJoCo fatal error outside a guarded call: synthetic fatal error");
}

TEST(MujocoSlave, DrivingTheGripperIntoTheTableIsDetected) {
  const auto s = scene();
  const model::Model m = robot(s);
  MujocoSlave slave(m, slaves::physics_options(s));
  const Pose obj = object_rest(s);
  slave.reset(s.q_home, obj);
  // A spot on the table 20 cm beside the block, gripper pointing down.
  Pose spot = obj;
  spot.translation() += Vec3(0.0, -0.2, 0.0);
  model::Data fk;
  model::forward_kinematics(m, s.q_home, fk);
  JointVec q_above = s.q_home, q_below = s.q_home;
  ASSERT_TRUE(test::solve_ik(m, test::top_grasp(spot, 0.08, fk.base_T_tool), q_above));
  q_below = q_above;
  ASSERT_TRUE(test::solve_ik(m, test::top_grasp(spot, -0.03, fk.base_T_tool), q_below));
  test::move_joints(slave, q_above, 1.5, false);
  EXPECT_FALSE(slave.state().table_contact);
  EXPECT_EQ(slave.table_contact_ticks(), 0u);
  bool seen = false;
  test::move_joints(slave, q_below, 1.0, false, [&] { seen = seen || slave.state().table_contact; });
  EXPECT_TRUE(seen);
  EXPECT_TRUE(slave.state().table_contact);
  EXPECT_TRUE(slave.contacts().robot_on_table);
  EXPECT_GT(slave.table_contact_ticks(), 100u);
  // The table stops the fingertips (contact is soft: a few mm at most), the block is untouched.
  EXPECT_GT(slave.base_T_tool().translation().z(), -0.006);
  EXPECT_LT((slave.state().base_T_object.translation() - obj.translation()).norm(), 1e-3);
}

}  // namespace
}  // namespace nudge::physics
