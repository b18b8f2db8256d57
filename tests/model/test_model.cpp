#include <gtest/gtest.h>

#include <random>

#include "nudge/math/lie.hpp"
#include "nudge/model/inverse.hpp"
#include "nudge/model/robots.hpp"
#include "test_helpers.hpp"

using namespace nudge;
using namespace nudge::model;

using test::fd_jacobian_base;
using test::random_q;

TEST(Viper850, FlangeAtZeroMatchesVispFact) {
  const Model m = viper850();
  Data d;
  forward_kinematics(m, JointVec::Zero(), d);
  EXPECT_TRUE(d.base_T_flange.linear().isApprox(Mat3::Identity(), 1e-12));
  EXPECT_NEAR(d.base_T_flange.translation().x(), 0.350, 1e-12);
  EXPECT_NEAR(d.base_T_flange.translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(d.base_T_flange.translation().z(), 0.9216, 1e-12);
  EXPECT_TRUE(m.spherical_wrist);
}

TEST(Viper850, JacobiansMatchFiniteDifferences) {
  Pose tool = Pose::Identity();
  tool.translate(Vec3(0.01, -0.02, 0.15));
  tool.rotate(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  const Model m = viper850(tool);
  std::mt19937 rng(7);
  for (int k = 0; k < 50; ++k) {
    const JointVec q = random_q(m, rng);
    Data d;
    forward_kinematics(m, q, d);
    for (Frame f : {Frame::kFlange, Frame::kTool}) {
      Jacobian jb, jl;
      jacobian_base(m, d, f, jb);
      jacobian_local(m, d, f, jl);
      const Jacobian jfd = fd_jacobian_base(m, q, f);
      EXPECT_LT((jb - jfd).cwiseAbs().maxCoeff(), 1e-7);
      const Mat3 rt = frame_pose(d, f).linear().transpose();
      Jacobian jl_expected;
      jl_expected.topRows<3>() = rt * jfd.topRows<3>();
      jl_expected.bottomRows<3>() = rt * jfd.bottomRows<3>();
      EXPECT_LT((jl - jl_expected).cwiseAbs().maxCoeff(), 1e-7);
    }
  }
}

TEST(Viper850, DeterminantMatchesClosedForm) {
  // det J = a2 (a3 s3 + d4 c3)(a1 + a2 c2 + d4 s23 − a3 c23) s5 (flange frame, base coordinates,
  // up to sign), from ViSP's vpViper850.
  const Model m = viper850();
  std::mt19937 rng(3);
  const double a1 = 0.075, a2 = 0.365, a3 = 0.090, d4 = 0.405;
  for (int k = 0; k < 30; ++k) {
    const JointVec q = random_q(m, rng);
    Data d;
    forward_kinematics(m, q, d);
    Jacobian j;
    jacobian_base(m, d, Frame::kFlange, j);
    const double expected = a2 * (a3 * std::sin(q[2]) + d4 * std::cos(q[2])) *
                            (a1 + a2 * std::cos(q[1]) + d4 * std::sin(q[1] + q[2]) - a3 * std::cos(q[1] + q[2])) *
                            std::sin(q[4]);
    EXPECT_NEAR(std::abs(j.determinant()), std::abs(expected), 1e-9);
  }
}

TEST(DampedInverse, EqualsInverseAwayFromSingularities) {
  Pose tool = Pose::Identity();
  tool.translate(Vec3(0.0, 0.0, 0.12));
  const Model m = viper850(tool);
  std::mt19937 rng(11);
  int checked = 0;
  for (int k = 0; k < 200 && checked < 50; ++k) {
    const JointVec q = random_q(m, rng);
    Data d;
    forward_kinematics(m, q, d);
    JointInverse j_inv;
    InverseInfo info;
    damped_inverse_local(m, d, Frame::kTool, DampingParams{}, j_inv, info);
    if (info.damped) continue;
    Jacobian jl;
    jacobian_local(m, d, Frame::kTool, jl);
    EXPECT_LT(((j_inv * jl).topLeftCorner<6, 6>() - Mat6::Identity()).cwiseAbs().maxCoeff(), 1e-9);
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

TEST(DampedInverse, FiniteAndBoundedAtSingularities) {
  const Model m = viper850();
  JointVec singular[] = {JointVec::Zero(), (JointVec() << 0.2, -0.5, 1.78947, 0.3, 0.0, 0.1, 0.0).finished()};
  for (const JointVec& q : singular) {
    Data d;
    forward_kinematics(m, q, d);
    JointInverse j_inv;
    InverseInfo info;
    damped_inverse_local(m, d, Frame::kFlange, DampingParams{}, j_inv, info);
    EXPECT_TRUE(j_inv.allFinite());
    EXPECT_TRUE(info.damped);
    EXPECT_LT(j_inv.norm(), 1e3);
  }
}

TEST(DampedInverse, SigmaEstimateBoundsTheSmallestSingularValue) {
  // The spherical-wrist path's σ_min estimate never exceeds the true σ_min of each block and
  // equals its closed form in the singular values (so it tends to σ_min at singularities).
  const Model m = viper850();
  std::mt19937 rng(21);
  for (int k = 0; k < 300; ++k) {
    JointVec q = random_q(m, rng);
    if (k % 3 == 0) q[4] = 1e-3 * (k % 7);   // near the wrist singularity
    if (k % 3 == 1) q[2] = 1.78947 + 1e-3 * (k % 5);  // near the elbow singularity
    Data d;
    forward_kinematics(m, q, d);
    Mat3 a, c;
    for (int i = 0; i < 3; ++i) {
      const Vec3 z = d.base_T_joint[i].linear().col(2);
      a.col(i) = z.cross(d.base_p_wrist - d.base_T_joint[i].translation());
      c.col(i) = d.base_T_joint[i + 3].linear().col(2);
    }
    const Vec3 va = Eigen::JacobiSVD<Mat3>(a).singularValues(), vc = Eigen::JacobiSVD<Mat3>(c).singularValues();
    const double sa = va[2], sc = vc[2];
    // The estimate is exactly σ3 / sqrt(1 + σ3² (1/σ1² + 1/σ2²)).
    auto expected = [](const Vec3& v) {
      return v[2] / std::sqrt(1.0 + v[2] * v[2] * (1.0 / (v[0] * v[0]) + 1.0 / (v[1] * v[1])));
    };
    JointInverse j_inv;
    InverseInfo info;
    damped_inverse_local(m, d, Frame::kFlange, DampingParams{}, j_inv, info);
    EXPECT_LE(info.sigma_min_arm, sa + 1e-12);
    EXPECT_LE(info.sigma_min_wrist, sc + 1e-12);
    EXPECT_NEAR(info.sigma_min_arm, expected(va), 1e-9 * sa + 1e-13);
    EXPECT_NEAR(info.sigma_min_wrist, expected(vc), 1e-9 * sc + 1e-13);
  }
}

// same_kinematics: what forward kinematics reads decides, names and limits do not.
TEST(Model, SameKinematicsComparesWhatForwardKinematicsReads) {
  const Pose tool = make_pose(Mat3::Identity(), Vec3(0.0, 0.0, 0.17));
  const Model a = viper850(tool);
  Model b = viper850(tool);
  EXPECT_TRUE(same_kinematics(a, b));
  b.name = "renamed";
  b.joints[2].q_max -= 0.1;
  b.joints[4].qd_max *= 0.5;
  finalize(b);
  EXPECT_TRUE(same_kinematics(a, b)) << "names and limits do not change the kinematics";
  EXPECT_FALSE(same_kinematics(a, viper850())) << "another tool";
  Model c = viper850(tool);
  c.joints[3].q_offset += 1e-12;
  EXPECT_FALSE(same_kinematics(a, c));
  Model d = viper850(tool);
  d.joints[1].parent_T_joint.translation().x() += 1e-9;
  finalize(d);
  EXPECT_FALSE(same_kinematics(a, d));
  Model e = viper850(tool);
  e.last_T_flange.linear() = e.last_T_flange.linear() * Eigen::AngleAxisd(1e-6, Vec3::UnitX()).toRotationMatrix();
  finalize(e);
  EXPECT_FALSE(same_kinematics(a, e)) << "a flange rotation that is no longer an axis permutation";
  // Where same_kinematics holds, forward kinematics agrees bit for bit.
  std::mt19937 rng(7);
  for (int n = 0; n < 100; ++n) {
    const JointVec q = random_q(a, rng);
    Data da, db;
    forward_kinematics(a, q, da);
    forward_kinematics(b, q, db);
    ASSERT_EQ(da.base_T_tool.matrix(), db.base_T_tool.matrix());
  }
}
