// "Near a singularity it slows down gracefully; it never stops dead": a constant gripper
// twist (T+VV, tool frame: λ = ẋ_M is the twist) driven through the Viper S850's wrist,
// elbow and shoulder singularities. Every tick the command must be finite and within the
// joint velocity limits, and the achieved TCP motion J_G(q) q̇ along the wanted direction
// must stay above a floor.
//
// The wanted twists are columns of the tool-frame Jacobian at the start pose, u = c·J_G(q0) e_j:
// in the tool frame column j depends only on the joints after j, so u is realised exactly by
// q̇_j alone all along the path, which therefore runs straight through the singularity (q5
// through 0, q3 through the elbow's 1.789 rad, the wrist centre across axis 1). The undamped
// inverse is exact there too, so any slow-down is the damping's (or the guard's) doing.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "nudge/control/condition.hpp"
#include "nudge/model/inverse.hpp"
#include "nudge/model/robots.hpp"
#include "test_robot.hpp"

using namespace nudge;
using namespace nudge::control;

namespace {

using nudge::test::tool_transform;

struct RunStats {
  double min_v_ratio = 1e9, min_w_ratio = 1e9;  // achieved / wanted speed along the wanted direction
  double max_v_ratio = -1e9, max_w_ratio = -1e9;
  double min_sigma_arm = 1e9, min_sigma_wrist = 1e9;
  bool all_finite = true, within_limits = true;
  JointVec q_end = JointVec::Zero();
  JointVec q_min_seen = JointVec::Constant(1e9), q_max_seen = JointVec::Constant(-1e9);
  double min_wrist_axis1_m = 1e9;  // horizontal distance of the wrist centre from axis 1
  double max_wrist_axis1_m = -1e9;
};

// Runs `ticks` ticks of T+VV with the constant tool twist u, from q0; speed ratios are taken
// after `settle` ticks (the acceleration ramp).
RunStats drive(const model::Model& m, const JointVec& q0, const Twist& u, int ticks, int settle) {
  const ControlSettings s = default_control_settings();
  Controller c = make_controller(m, s, parse_condition("T+VV"));
  const JointVec qd_lim = m.qd_max * s.common.velocity_scale;
  RunStats r;
  JointVec q = q0;
  model::Data d;
  model::forward_kinematics(m, q, d);
  ControlInput in;
  in.base_T_object = d.base_T_tool * Pose(Eigen::Translation3d(0, 0, 0.4));
  in.master.xd = u;
  ControlOutput out;
  for (int k = 0; k < ticks; ++k) {
    in.q = q;
    c.step(in, out);
    const JointVec& qd = out.qd_command;
    r.all_finite = r.all_finite && qd.allFinite();
    r.within_limits = r.within_limits && (qd.cwiseAbs().array() <= qd_lim.array() * (1 + 1e-12)).all();
    model::forward_kinematics(m, q, d);
    Jacobian j;
    model::jacobian_local(m, d, model::Frame::kTool, j);
    const Twist t = j * qd;
    r.min_sigma_arm = std::min(r.min_sigma_arm, out.inverse.sigma_min_arm);
    r.min_sigma_wrist = std::min(r.min_sigma_wrist, out.inverse.sigma_min_wrist);
    const double axis1 = d.base_p_wrist.head<2>().norm();
    r.min_wrist_axis1_m = std::min(r.min_wrist_axis1_m, axis1);
    r.max_wrist_axis1_m = std::max(r.max_wrist_axis1_m, axis1);
    if (k >= settle) {
      if (u.head<3>().norm() > 1e-9) {
        const double v = t.head<3>().dot(u.head<3>()) / u.head<3>().squaredNorm();
        r.min_v_ratio = std::min(r.min_v_ratio, v);
        r.max_v_ratio = std::max(r.max_v_ratio, v);
      }
      if (u.tail<3>().norm() > 1e-9) {
        const double w = t.tail<3>().dot(u.tail<3>()) / u.tail<3>().squaredNorm();
        r.min_w_ratio = std::min(r.min_w_ratio, w);
        r.max_w_ratio = std::max(r.max_w_ratio, w);
      }
    }
    q += qd * 1e-3;
    r.q_min_seen = r.q_min_seen.cwiseMin(q);
    r.q_max_seen = r.q_max_seen.cwiseMax(q);
  }
  r.q_end = q;
  return r;
}

Twist column_twist(const model::Model& m, const JointVec& q0, int joint, double joint_rate) {
  model::Data d;
  model::forward_kinematics(m, q0, d);
  Jacobian j;
  model::jacobian_local(m, d, model::Frame::kTool, j);
  return j.col(joint) * joint_rate;
}

void expect_healthy(const RunStats& r, double floor, const std::string& what) {
  EXPECT_TRUE(r.all_finite) << what;
  EXPECT_TRUE(r.within_limits) << what;
  if (r.min_v_ratio < 1e8) {
    EXPECT_GE(r.min_v_ratio, floor) << what << ": translation along the wanted direction";
  }
  if (r.min_w_ratio < 1e8) {
    EXPECT_GE(r.min_w_ratio, floor) << what << ": rotation along the wanted axis";
  }
}

constexpr int kSettle = 100;  // 0.1 s: the guard's acceleration ramp (q̈ ≤ 10.5 rad/s²)

}  // namespace

// q5 from +0.3 through 0 (axes 4 and 6 aligned) to -0.3 under the twist of joint 5 at 0.5 rad/s.
TEST(Singularity, ConstantTwistThroughTheWristSingularityKeepsItsSpeed) {
  const model::Model m = model::viper850(tool_transform());
  JointVec q0 = JointVec::Zero();
  q0 << 0.2, -1.2, 2.6, 0.3, 0.3, -0.4, 0.0;
  const RunStats r = drive(m, q0, column_twist(m, q0, 4, -0.5), 1300, kSettle);
  EXPECT_LT(r.q_min_seen[4], -0.2);       // it went through q5 = 0 ...
  EXPECT_LT(r.min_sigma_wrist, 1e-3);     // ... right through the singular pose
  expect_healthy(r, 0.95, "wrist");       // measured ≥ 0.989
}

// q3 towards the elbow singularity (1.789 rad) under the twist of joint 3 at 0.3 rad/s: the
// damped inverse trades joint motion for TCP motion (q2 takes over), the TCP keeps going.
TEST(Singularity, ConstantTwistIntoTheElbowSingularityKeepsItsSpeed) {
  const model::Model m = model::viper850(tool_transform());
  JointVec q0 = JointVec::Zero();
  q0 << 0.2, -1.2, 2.04, 0.3, 1.0, -0.4, 0.0;
  const RunStats r = drive(m, q0, column_twist(m, q0, 2, -0.3), 1800, kSettle);
  EXPECT_LT(r.min_sigma_arm, 0.05);  // inside the damping band (sigma_arm_threshold_m)
  expect_healthy(r, 0.95, "elbow");  // measured ≥ 0.990
}

// The wrist centre swept across axis 1 (shoulder singularity) by the twist of joint 2.
TEST(Singularity, ConstantTwistThroughTheShoulderSingularityKeepsItsSpeed) {
  const model::Model m = model::viper850(tool_transform());
  JointVec q0 = JointVec::Zero();
  q0 << 0.2, -1.858, 2.6, 0.3, 1.0, -0.4, 0.0;  // wrist centre on axis 1 at q2 ≈ -2.108
  const RunStats r = drive(m, q0, column_twist(m, q0, 1, -0.3), 1800, kSettle);
  EXPECT_LT(r.min_wrist_axis1_m, 1e-3);  // it passed over axis 1
  EXPECT_LT(r.q_min_seen[1], -2.2);      // and beyond
  expect_healthy(r, 0.95, "shoulder");   // measured ≥ 0.999
}

// Generic twists (±x, ±y, ±z of the TCP and a mixed twist) started at 0.02 rad from the
// wrist singularity, on the elbow singularity and with the wrist centre on axis 1: the part
// of the motion along a lost direction slows (damped), but the TCP never stops dead. Floor:
// 5 % of the wanted speed along the wanted direction on every tick after the ramp (measured
// ≥ 15.9 %, for the TCP pushed along the lost direction at the shoulder).
TEST(Singularity, TranslationsStartedAtEachSingularityNeverStopDead) {
  const model::Model m = model::viper850(tool_transform());
  const JointVec starts[3] = {(JointVec() << 0.2, -1.2, 2.6, 0.3, 0.02, -0.4, 0.0).finished(),
                              (JointVec() << 0.2, -1.2, 1.80, 0.3, 1.0, -0.4, 0.0).finished(),
                              (JointVec() << 0.2, -2.108, 2.6, 0.3, 1.0, -0.4, 0.0).finished()};
  const char* names[3] = {"wrist", "elbow", "shoulder"};
  Twist mixed;
  mixed << 0.06, -0.04, 0.08, 0.25, -0.15, 0.3;
  for (int k = 0; k < 3; ++k) {
    for (int axis = 0; axis < 3; ++axis) {
      for (double sign : {1.0, -1.0}) {
        Twist u = Twist::Zero();
        u[axis] = 0.1 * sign;  // m/s
        const RunStats r = drive(m, starts[k], u, 800, kSettle);
        expect_healthy(r, 0.05, std::string(names[k]) + " axis " + std::to_string(axis) + (sign > 0 ? "+" : "-"));
      }
    }
    for (double sign : {1.0, -1.0}) {
      const RunStats r = drive(m, starts[k], mixed * sign, 800, kSettle);
      // The rotation of a mixed twist started at the wrist singularity dips to ~0.96.
      expect_healthy(r, 0.05, std::string(names[k]) + (sign > 0 ? " mixed+" : " mixed-"));
    }
  }
}

// Pure rotations about each tool axis started 0.02 rad from the wrist singularity. The wrist
// centre must move (the TCP is 0.18 m beyond it), and the arm joints that move it also turn
// the tool about the axis the wrist has lost. The block-wise damping let that side effect
// through (about tool x the rotation went the wrong way, at −0.36 of the wanted rate); the
// joint-space damped least squares cannot reverse a motion (J J# is positive semi-definite).
// Floor 0.5 (measured ≥ 0.766).
TEST(Singularity, PureRotationsStartedAtTheWristSingularityNeverReverse) {
  const model::Model m = model::viper850(tool_transform());
  JointVec q0 = JointVec::Zero();
  q0 << 0.2, -1.2, 2.6, 0.3, 0.02, -0.4, 0.0;
  for (int axis = 3; axis < 6; ++axis)
    for (double sign : {1.0, -1.0}) {
      Twist u = Twist::Zero();
      u[axis] = 0.5 * sign;  // rad/s
      const RunStats r = drive(m, q0, u, 800, kSettle);
      expect_healthy(r, 0.5, "rotation about tool axis " + std::to_string(axis - 3) + (sign > 0 ? "+" : "-"));
      EXPECT_LT(r.max_w_ratio, 1.1);
    }
}
