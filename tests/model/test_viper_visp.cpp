// nudge's Viper S850 directly against ViSP's vpViper850 at random joint vectors (other
// seeds than the committed fixture), when ViSP is found at build time.
#include <gtest/gtest.h>

#include "nudge/model/robots.hpp"
#include "test_helpers.hpp"
#include "visp_viper850.hpp"


using namespace nudge;
using namespace nudge::model;
using namespace nudge::model::test;

TEST(Viper850VispLive, LimitsMatch) {
  double lo[6], hi[6];
  nudge_test::visp_viper850_limits(lo, hi);
  const Model m = viper850();
  for (int i = 0; i < kViperDof; ++i) {
    EXPECT_NEAR(lo[i], m.q_min[i], 1e-12);
    EXPECT_NEAR(hi[i], m.q_max[i], 1e-12);
  }
}

TEST(Viper850VispLive, ForwardKinematicsAndJacobiansMatch) {
  const Model m = viper850();
  std::mt19937 rng(2024);
  for (int k = 0; k < 1000; ++k) {
    const JointVec q = random_q(m, rng);
    double fMe[16], fJe[36], eJe[36];
    nudge_test::visp_viper850(q.data(), fMe, fJe, eJe);
    Data d;
    forward_kinematics(m, q, d);
    Jacobian jb, jl;
    jacobian_base(m, d, Frame::kFlange, jb);
    jacobian_local(m, d, Frame::kFlange, jl);
    const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> ref_T(fMe);
    const Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> ref_jb(fJe), ref_jl(eJe);
    EXPECT_LT(max_abs(d.base_T_flange.matrix() - ref_T), 1e-9) << q.transpose();
    EXPECT_LT(max_abs(jb.leftCols<6>() - ref_jb), 1e-9) << q.transpose();
    EXPECT_LT(max_abs(jl.leftCols<6>() - ref_jl), 1e-9) << q.transpose();
  }
}
