// Grasp and lift of the wooden block decided by contact and friction: a scripted approach
// (IK by Newton on nudge's model, min-jerk joint moves), close, lift and hold.
#include <gtest/gtest.h>

#include "physics_test_util.hpp"

namespace nudge::physics {
namespace {

using test::object_rest;
using test::robot;
using test::scene;

struct LiftResult {
  double lift_m = 0.0;          // block centre above its rest height after the hold
  bool grasped_at_end = false;
  bool grasped_throughout_hold = true;
  bool closed = false;
  double opening_m = 0.0;
  std::uint64_t table_ticks = 0;
};

LiftResult scripted_lift(const PhysicsOptions& opt, double overlap_m = 0.022) {
  const auto s = scene();
  const model::Model m = robot(s);
  MujocoSlave slave(m, opt);
  const Pose obj = object_rest(s);
  slave.reset(s.q_home, obj);
  model::Data fk;
  model::forward_kinematics(m, s.q_home, fk);
  const double z_grasp = s.object.size_m.z() - overlap_m;  // fingertips this far below the top
  JointVec q_pre = s.q_home;
  EXPECT_TRUE(test::solve_ik(m, test::top_grasp(obj, z_grasp + 0.10, fk.base_T_tool), q_pre));
  JointVec q_grasp = q_pre;
  EXPECT_TRUE(test::solve_ik(m, test::top_grasp(obj, z_grasp, fk.base_T_tool), q_grasp));
  JointVec q_lift = q_grasp;
  EXPECT_TRUE(test::solve_ik(m, test::top_grasp(obj, z_grasp + 0.10, fk.base_T_tool), q_lift));

  test::move_joints(slave, q_pre, 1.5, false);
  test::move_joints(slave, q_grasp, 1.0, false);
  test::hold(slave, 0.5, true);
  LiftResult r;
  r.closed = slave.state().gripper_closed;
  test::move_joints(slave, q_lift, 1.0, true);
  test::hold(slave, 1.0, true, [&] { r.grasped_throughout_hold = r.grasped_throughout_hold && slave.state().object_grasped; });
  r.lift_m = slave.state().base_T_object.translation().z() - obj.translation().z();
  r.grasped_at_end = slave.state().object_grasped;
  r.opening_m = slave.state().gripper_opening_m;
  r.table_ticks = slave.table_contact_ticks();
  return r;
}

TEST(MujocoGrasp, CloseAndLiftRaisesTheBlockAndHoldsIt) {
  const auto s = scene();
  const LiftResult r = scripted_lift(options_from_scene(s));
  EXPECT_TRUE(r.closed);  // stalled on the block
  EXPECT_GE(r.lift_m, 0.05);
  EXPECT_GE(r.lift_m, 0.09);  // followed the 10 cm lift without slipping much
  EXPECT_TRUE(r.grasped_at_end);
  EXPECT_TRUE(r.grasped_throughout_hold);
  EXPECT_NEAR(r.opening_m, s.object.size_m.y(), 0.004);  // fingers on the 9 cm sides (pads compress slightly)
  EXPECT_EQ(r.table_ticks, 0u);
}

TEST(MujocoGrasp, TooLittleFingerForceSlipsAndTheLiftFails) {
  PhysicsOptions weak = options_from_scene(scene());
  // 2 fingers · μ 0.6 · 1 N = 1.2 N of friction < 0.28 kg · g = 2.75 N.
  weak.gripper.finger_force_n = 1.0;
  const LiftResult r = scripted_lift(weak);
  EXPECT_LT(r.lift_m, 0.01);
  EXPECT_FALSE(r.grasped_at_end);
}

TEST(MujocoGrasp, FingertipsAboveTheBlockGraspNothing) {
  // Closing 2 cm above the block's top: the fingers close fully, the block stays put.
  const LiftResult r = scripted_lift(options_from_scene(scene()), -0.02);
  EXPECT_LT(r.lift_m, 0.005);
  EXPECT_FALSE(r.grasped_at_end);
  EXPECT_LT(r.opening_m, 0.01);
}

}  // namespace
}  // namespace nudge::physics
