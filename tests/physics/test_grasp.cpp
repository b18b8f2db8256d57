// Grasp and lift of the wooden block decided by contact and friction: a scripted approach
// (IK by Newton on nudge's model, min-jerk joint moves), close, lift and hold; the friction
// threshold of that lift; and the pneumatic gripper's closing time.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>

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
  bool pads_on_block_before_lift = false;  // both pads touch the block when the lift starts
  double opening_before_lift_m = 0.0;
  double opening_m = 0.0;
  std::uint64_t table_ticks = 0;
};

// The scripted close lasts the scene's closing time plus 0.35 s: enough for the fingers to
// reach the block and the pressure to settle at any squeeze force, because the physics
// options derived from the scene (options_from_scene) keep the closing time whatever the force.
LiftResult scripted_lift(const sim::Scene& s, double overlap_m = 0.022, double lift_s = 1.0) {
  const model::Model m = robot(s);
  MujocoSlave slave(m, slaves::physics_options(s));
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
  test::hold(slave, s.gripper.close_time_s + 0.35, true);
  LiftResult r;
  r.closed = slave.state().gripper_closed;
  r.pads_on_block_before_lift = slave.contacts().left_pad_on_object && slave.contacts().right_pad_on_object;
  r.opening_before_lift_m = slave.state().gripper_opening_m;
  test::move_joints(slave, q_lift, lift_s, true);
  test::hold(slave, 1.0, true, [&] { r.grasped_throughout_hold = r.grasped_throughout_hold && slave.state().object_grasped; });
  r.lift_m = slave.state().base_T_object.translation().z() - obj.translation().z();
  r.grasped_at_end = slave.state().object_grasped;
  r.opening_m = slave.state().gripper_opening_m;
  r.table_ticks = slave.table_contact_ticks();
  return r;
}

// Coulomb threshold of the two-pad grasp: each pad presses with the finger force F, so the
// two pads hold up to 2 μ F; the block needs m g. MuJoCo combines two geoms' frictions by
// taking the larger (equal priorities), g is the model's.
double coulomb_finger_force_N(const sim::Scene& s) {
  const PhysicsOptions o = slaves::physics_options(s);
  const double mu = std::max(o.gripper.pad_friction, o.scene.object_friction);
  const MujocoSlave slave(robot(s), o);
  const double g = std::abs(slave.mj_model()->opt.gravity[2]);
  return o.scene.object_mass_kg * g / (2.0 * mu);
}

sim::Scene scene_with_force(double finger_force_N) {
  sim::Scene s = scene();
  s.gripper.grip_force_N = finger_force_N;
  return s;
}

TEST(MujocoGrasp, CloseAndLiftRaisesTheBlockAndHoldsIt) {
  const auto s = scene();
  const LiftResult r = scripted_lift(s);
  EXPECT_TRUE(r.closed);  // stalled on the block
  EXPECT_TRUE(r.pads_on_block_before_lift);
  EXPECT_GE(r.lift_m, 0.05);
  EXPECT_GE(r.lift_m, 0.09);  // followed the 10 cm lift without slipping much
  EXPECT_TRUE(r.grasped_at_end);
  EXPECT_TRUE(r.grasped_throughout_hold);
  EXPECT_NEAR(r.opening_m, s.object.size_m.y(), 0.004);  // fingers on the 9 cm sides (pads compress slightly)
  EXPECT_EQ(r.table_ticks, 0u);
}

TEST(MujocoGrasp, TooLittleFingerForceSlipsAndTheLiftFails) {
  // 1 N per finger: 2 · μ 0.6 · 1 N = 1.2 N of friction < 0.28 kg · g = 2.75 N. The scene's
  // force goes through options_from_scene, so the finger damping (closing speed) matches it.
  const auto s = scene_with_force(1.0);
  const LiftResult r = scripted_lift(s);
  // The fingers did reach the block: the failure below is friction, not a gripper too slow.
  ASSERT_TRUE(r.pads_on_block_before_lift);
  EXPECT_TRUE(r.closed);
  EXPECT_NEAR(r.opening_before_lift_m, s.object.size_m.y(), 0.004);
  EXPECT_LT(r.lift_m, 0.01);
  EXPECT_FALSE(r.grasped_at_end);
}

TEST(MujocoGrasp, FrictionThresholdBracketsTheCoulombForce) {
  const double f_star = coulomb_finger_force_N(scene());
  EXPECT_NEAR(f_star, 0.28 * 9.81 / (2 * 0.6), 1e-9);  // the scene's numbers, for the record
  {
    const auto s = scene_with_force(0.8 * f_star);
    const LiftResult r = scripted_lift(s);
    ASSERT_TRUE(r.pads_on_block_before_lift);
    EXPECT_NEAR(r.opening_before_lift_m, s.object.size_m.y(), 0.004);
    EXPECT_LT(r.lift_m, 0.01) << "0.8 F* = " << 0.8 * f_star << " N";
    EXPECT_FALSE(r.grasped_at_end);
  }
  {
    const auto s = scene_with_force(1.5 * f_star);
    const LiftResult r = scripted_lift(s);
    ASSERT_TRUE(r.pads_on_block_before_lift);
    EXPECT_GE(r.lift_m, 0.09) << "1.5 F* = " << 1.5 * f_star << " N";
    EXPECT_TRUE(r.grasped_at_end);
    EXPECT_TRUE(r.grasped_throughout_hold);
  }
}

TEST(MujocoGrasp, FingertipsAboveTheBlockGraspNothing) {
  // Closing 2 cm above the block's top: the fingers close fully, the block stays put.
  const LiftResult r = scripted_lift(scene(), -0.02);
  EXPECT_FALSE(r.pads_on_block_before_lift);
  EXPECT_LT(r.lift_m, 0.005);
  EXPECT_FALSE(r.grasped_at_end);
  EXPECT_LT(r.opening_m, 0.01);
}

// Measurement, not a check: bisects the squeeze force between a slip and a lift (the trial's
// success test: block >= lift_height_m up and grasped at the end of the hold) and prints
// the effective threshold next to the Coulomb one. Run with
//   nudge_physics_tests --gtest_also_run_disabled_tests --gtest_filter='*MeasureFrictionThreshold*'
TEST(MujocoGrasp, DISABLED_MeasureFrictionThreshold) {
  const double f_star = coulomb_finger_force_N(scene());
  const double lift_height = scene().lift_height_m;
  // The 10 cm min-jerk lift in 1 s peaks at 0.58 m/s² (m (g + a) / (2 μ) = 1.059 F*); in 3 s
  // at 0.064 m/s² (1.007 F*).
  for (double lift_s : {1.0, 3.0}) {
    double lo = 0.5, hi = 1.5;  // in units of F*
    for (int it = 0; it < 10; ++it) {
      const double mid = 0.5 * (lo + hi);
      const LiftResult r = scripted_lift(scene_with_force(mid * f_star), 0.022, lift_s);
      const bool lifted = r.lift_m >= lift_height && r.grasped_at_end;
      std::printf("lift in %.0f s, F = %.4f F* = %.4f N: lift %.4f m, pads on block %d, grasped %d/%d\n", lift_s, mid,
                  mid * f_star, r.lift_m, r.pads_on_block_before_lift, r.grasped_at_end, r.grasped_throughout_hold);
      (lifted ? hi : lo) = mid;
    }
    std::printf("lift in %.0f s: F* (Coulomb) = %.4f N; lift succeeds from %.4f F* = %.4f N\n", lift_s, f_star, hi,
                hi * f_star);
  }
}

// Measurement, not a check: how deep the fingertips must reach below the block's top for the
// 40 N squeeze to hold it (shallower, the pads press on the top edge and squeeze the block
// out sideways). Run with --gtest_also_run_disabled_tests --gtest_filter='*ShallowGrasp*'.
TEST(MujocoGrasp, DISABLED_MeasureShallowGraspDepth) {
  for (double overlap : {0.002, 0.003, 0.004, 0.005, 0.008, 0.012}) {
    const LiftResult r = scripted_lift(scene(), overlap);
    std::printf("fingertips %.3f m below the top: opening before the lift %.4f m, lift %.4f m, grasped %d\n", overlap,
                r.opening_before_lift_m, r.lift_m, r.grasped_at_end);
  }
}

// Free fingers (nothing between them, the arm at rest high above the table): time from the
// valve command to the opening reaching the closed stop (within 1 % of the stroke). The
// scene's close_time_s counts from the valve command, so it includes the valve's dead time
// and the pressure build-up.
struct CloseTiming {
  double opening_open_m = 0.0;  // after 0.1 s pushed open at full pressure
  double t_closed_s = -1.0;     // opening <= min + 1 % of the stroke
  double opening_at_half_time_m = 0.0;
  bool touched_block = false;
};

CloseTiming time_free_close(const sim::Scene& s) {
  MujocoSlave slave(robot(s), slaves::physics_options(s));
  slave.reset(s.q_home, object_rest(s));
  CloseTiming c;
  hw::SlaveCommand cmd;
  test::hold(slave, 0.1, false);
  c.opening_open_m = slave.state().gripper_opening_m;
  const double stroke = s.gripper.max_opening_m - s.gripper.min_opening_m;
  const double t0 = slave.state().t_s;
  const long half_tick = std::lround(0.5 * s.gripper.close_time_s / 1e-3);
  cmd.close_gripper = true;
  for (long k = 1; k <= std::lround(2.0 * s.gripper.close_time_s / 1e-3); ++k) {
    slave.step(cmd, 1e-3);
    c.touched_block = c.touched_block || slave.contacts().left_pad_on_object || slave.contacts().right_pad_on_object;
    if (k == half_tick) c.opening_at_half_time_m = slave.state().gripper_opening_m;
    if (c.t_closed_s < 0 && slave.state().gripper_opening_m <= s.gripper.min_opening_m + 0.01 * stroke)
      c.t_closed_s = slave.state().t_s - t0;
  }
  return c;
}

// Closed form of the same gripper model (options.hpp): after the dead time the pressure goes
// from -1 toward +1 with time constant τ, p(s) = 1 − 2 e^{−s/τ}; a free finger moves at
// p F / c once p > 0 (its mass lag m / c, below 1.5 ms at 10 N and more, is ignored here),
// so the opening falls by 2 (F / c) ∫ max(p, 0) ds.
double closed_form_opening(const sim::Scene& s, double t_s) {
  const PhysicsOptions o = slaves::physics_options(s);
  const GripperSpec& g = o.gripper;
  const double tau = g.pressure_time_constant_s, s_t = t_s - g.valve_dead_time_s, s0 = tau * std::log(2.0);
  if (s_t <= s0) return g.max_opening_m;
  const double travel = (s_t - s0) - 2.0 * tau * (std::exp(-s0 / tau) - std::exp(-s_t / tau));
  return std::max(g.min_opening_m, g.max_opening_m - 2.0 * g.finger_force_N / g.finger_damping_Ns_per_m * travel);
}

TEST(MujocoGripper, FreeFingersCrossTheStrokeInTheScenesCloseTime) {
  // The default scene (40 N, 12 cm, 0.25 s), another one (10 N, 10 cm, 0.4 s) and a weak
  // squeeze (1 N, where the finger's mass lag is ~25 ms and must be in the damping): the
  // finger damping follows the scene. Tolerance 5 ms (2 % of 0.25 s); the 1 % end
  // criterion alone makes it ~2 ms early.
  sim::Scene other = scene();
  other.gripper.grip_force_N = 10.0;
  other.gripper.max_opening_m = 0.10;
  other.gripper.close_time_s = 0.4;
  for (const sim::Scene& s : {scene(), other, scene_with_force(1.0)}) {
    SCOPED_TRACE("grip_force_N " + std::to_string(s.gripper.grip_force_N));
    const CloseTiming c = time_free_close(s);
    EXPECT_FALSE(c.touched_block);
    // Pushed open at full pressure, the fingers stay at the stroke's end (stiff joint limit).
    EXPECT_NEAR(c.opening_open_m, s.gripper.max_opening_m, 5e-4);
    EXPECT_NEAR(c.t_closed_s, s.gripper.close_time_s, 0.005);
    // Mid-stroke the opening follows the closed form of the valve + lag + damper model.
    if (s.gripper.grip_force_N >= 10.0) {
      EXPECT_NEAR(c.opening_at_half_time_m, closed_form_opening(s, 0.5 * s.gripper.close_time_s), 0.002);
    }
  }
}

}  // namespace
}  // namespace nudge::physics
