// A 7-joint arm (the Franka Panda, from its URDF): the law stays in task space, the inverse is
// the minimum-norm one, the redundancy drives a secondary objective in J's null space, and the
// force cues (eqs. 9, 14) use the same inverse.
//
// Independent truths: Eigen's complete orthogonal decomposition for the pseudo-inverse (for a
// wide J of full row rank the minimum-norm solution does not depend on how the rows are
// scaled, so it equals nudge's scaled, undamped inverse), finite differences of H along the
// joint motion each operator direction produces, and the tool pose itself.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <random>
#include <string>

#include "nudge/control/condition.hpp"
#include "nudge/model/inverse.hpp"
#include "nudge/model/urdf.hpp"

using namespace nudge;
using namespace nudge::control;

namespace {

const std::string kPanda = std::string(NUDGE_SOURCE_DIR) + "/robots/panda.urdf";

model::Model panda() { return model::from_urdf_file(kPanda, "panda_link0", "panda_hand_tcp"); }

JointVec random_q(const model::Model& m, std::mt19937& rng, double margin_rad) {
  JointVec q = JointVec::Zero();
  for (int i = 0; i < m.nq; ++i) q[i] = std::uniform_real_distribution<double>(m.q_min[i] + margin_rad, m.q_max[i] - margin_rad)(rng);
  return q;
}

Eigen::Matrix<double, 6, 7> tool_jacobian(const model::Model& m, const JointVec& q) {
  model::Data d;
  model::forward_kinematics(m, q, d);
  Jacobian j;
  model::jacobian_local(m, d, model::Frame::kTool, j);
  return j;
}

// A pose 0.4 m down the tool's approach axis: where the object is, for the tasks that need one.
ControlInput input_at(const model::Model& m, const JointVec& q) {
  model::Data d;
  model::forward_kinematics(m, q, d);
  ControlInput in;
  in.q = q;
  in.base_T_object = d.base_T_tool * Pose(Eigen::Translation3d(0, 0, 0.4));
  return in;
}

}  // namespace

TEST(Redundancy, PandaHasSevenJointsAndTheInverseIsTheMinimumNormOne) {
  const model::Model m = panda();
  ASSERT_EQ(m.nq, 7);
  std::mt19937 rng(3);
  int checked = 0;
  for (int k = 0; k < 200; ++k) {
    const JointVec q = random_q(m, rng, 0.1);
    model::Data d;
    model::forward_kinematics(m, q, d);
    JointInverse j_inv;
    JointMat null;
    model::InverseInfo info;
    model::damped_inverse_local(m, d, model::Frame::kTool, model::DampingParams{}, j_inv, info, &null);
    ASSERT_TRUE(j_inv.allFinite());
    if (info.damped) continue;
    const Eigen::Matrix<double, 6, 7> j = tool_jacobian(m, q);
    const Eigen::Matrix<double, 7, 6> pinv = j.completeOrthogonalDecomposition().pseudoInverse();
    EXPECT_LT((j_inv - pinv).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, pinv.cwiseAbs().maxCoeff())) << q.transpose();
    // N = I − J⁺J: J N = 0, N² = N, N symmetric.
    EXPECT_LT((j * null).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((null * null - null).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((null - null.transpose()).cwiseAbs().maxCoeff(), 1e-12);
    ++checked;
  }
  EXPECT_GE(checked, 100);  // the rest are near a singularity (damped)
}

TEST(Redundancy, TheTaskTwistIsRealisedExactlyDespiteTheSecondaryMotion) {
  const model::Model m = panda();
  const ControlSettings s = default_control_settings();
  std::mt19937 rng(5);
  int exact_ticks = 0;
  for (const char* cond : {"T+VV", "S+VV", "S+PV"}) {
    for (int trial = 0; trial < 5; ++trial) {
      Controller c = make_controller(m, s, parse_condition(cond));
      JointVec q = random_q(m, rng, 0.3);
      ControlInput in = input_at(m, q);
      in.master.x << 0.02, -0.01, 0.01, 0.1, 0.0, -0.1;
      in.master.xd << 0.03, 0.02, -0.01, 0.05, -0.1, 0.08;
      ControlOutput out;
      for (int k = 0; k < 400; ++k) {
        in.q = q;
        ASSERT_FALSE(is_error(c.step(in, out))) << cond;
        ASSERT_TRUE(out.qd_command.allFinite());
        if (out.guard_flags == kGuardNone && !out.inverse.damped) {
          const Twist achieved = tool_jacobian(m, q) * out.qd_command;
          EXPECT_LT((achieved - out.tool_twist).cwiseAbs().maxCoeff(), 1e-9) << cond << " tick " << k;
          ++exact_ticks;
        }
        q += out.qd_command * s.common.dt_s;
      }
    }
  }
  EXPECT_GE(exact_ticks, 1000);  // most ticks are neither ramped by the guard nor damped
}

TEST(Redundancy, NullSpaceMotionLeavesTheToolStillAndMovesAwayFromTheLimits) {
  const model::Model m = panda();
  ControlSettings s = default_control_settings();
  // Joint 3 (the upper-arm roll, which the self-motion turns most) deep in its limit zone,
  // every other joint clear of its own.
  JointVec q0 = JointVec::Zero();
  q0 << 0.1, 0.3, 2.75, -1.8, 0.2, 2.0, 0.8;
  ASSERT_TRUE(model::within_limits(m, q0));
  auto run = [&](double k_limits, double k_center, double seconds, double& cost0, double& cost1,
                 double& drift_m, double& turn_rad) {
    s.common.redundancy.k_limits = k_limits;
    s.common.redundancy.k_center = k_center;
    Controller c = make_controller(m, s, parse_condition("T+VV"));  // no autonomy, operator at rest
    JointVec q = q0;
    ControlInput in = input_at(m, q);
    ControlOutput out;
    model::Data d0, d1;
    model::forward_kinematics(m, q0, d0);
    cost0 = c.cost().value(q0);
    const int n = static_cast<int>(seconds / s.common.dt_s);
    for (int k = 0; k < n; ++k) {
      in.q = q;
      ASSERT_FALSE(is_error(c.step(in, out)));
      q += out.qd_command * s.common.dt_s;
    }
    cost1 = c.cost().value(q);
    model::forward_kinematics(m, q, d1);
    drift_m = (d1.base_T_tool.translation() - d0.base_T_tool.translation()).norm();
    turn_rad = Eigen::AngleAxisd(d1.base_T_tool.linear() * d0.base_T_tool.linear().transpose()).angle();
  };
  double h0 = 0, h1 = 0, drift = 0, turn = 0;
  run(0.05, 0.1, 3.0, h0, h1, drift, turn);
  EXPECT_GT(h0, 0.0);
  EXPECT_LT(h1, 0.1 * h0) << "the secondary objective lowers the joint-limit cost H";
  // Only null-space motion: the tool stays where it was (first-order integration error only).
  EXPECT_LT(drift, 2e-3);
  EXPECT_LT(turn, 5e-3);
  // Without the secondary objective, nothing moves.
  run(0.0, 0.0, 1.0, h0, h1, drift, turn);
  EXPECT_DOUBLE_EQ(h1, h0);
  EXPECT_EQ(drift, 0.0);
}

TEST(Redundancy, ForceCuesAreMinusTheSlopeOfHAlongEachOperatorDirection) {
  // f_i = −∇Hᵀ J⁺ n_i: the rate at which H grows when the operator pushes along n_i, with the
  // joint motion J⁺ n_i from the independent pseudo-inverse, differentiated numerically.
  const model::Model m = panda();
  const ControlSettings s = default_control_settings();
  std::mt19937 rng(11);
  int checked = 0;
  for (const char* cond : {"S+VV", "T+VV"}) {
    for (int k = 0; k < 60; ++k) {
      Controller c = make_controller(m, s, parse_condition(cond));
      JointVec q = random_q(m, rng, 0.02);
      // Pull the three roll joints into their limit zones so H has a gradient (pulling the
      // pitch joints there would stretch the arm into a singularity).
      for (int i : {0, 2, 6}) q[i] = m.q_max[i] - 0.05 - 0.1 * std::uniform_real_distribution<double>(0, 1)(rng);
      ControlInput in = input_at(m, q);
      ControlOutput out;
      ASSERT_FALSE(is_error(c.step(in, out)));
      if (out.inverse.damped || c.cost().value(q) <= 0.0) continue;
      const Eigen::Matrix<double, 7, 6> pinv = tool_jacobian(m, q).completeOrthogonalDecomposition().pseudoInverse();
      for (int i = 0; i < out.task.basis.cols(); ++i) {
        const JointVec dq = pinv * out.task.basis.col(i);
        const double h = 1e-6;
        const double slope = (c.cost().value(q + h * dq) - c.cost().value(q - h * dq)) / (2 * h);
        EXPECT_NEAR(out.cues[i], -slope, 1e-5 * std::max(1.0, std::abs(slope))) << cond << " direction " << i;
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 60);
}
