// The URDF loader against Orocos KDL (kdl_parser builds its own chain from the same file):
// forward kinematics and the base Jacobian (KDL's ChainJntToJacSolver: reference point at
// the tip, base coordinates, rows [v; ω]) at many random q.
#include <gtest/gtest.h>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "nudge/model/urdf.hpp"
#include "test_helpers.hpp"

using namespace nudge;
using namespace nudge::model;
using namespace nudge::model::test;

namespace {

const std::string kUr5 = std::string(NUDGE_SOURCE_DIR) + "/robots/ur5_robot.urdf";

KDL::Chain kdl_chain(const std::string& base, const std::string& tip) {
  KDL::Tree tree;
  if (!kdl_parser::treeFromFile(kUr5, tree)) throw std::runtime_error("kdl_parser failed on " + kUr5);
  KDL::Chain chain;
  if (!tree.getChain(base, tip, chain)) throw std::runtime_error("KDL has no chain " + base + " -> " + tip);
  return chain;
}

}  // namespace

TEST(UrdfKdl, Ur5ForwardKinematicsAndBaseJacobianMatchKdl) {
  const Model m = from_urdf_file(kUr5, "base_link", "tool0");
  const KDL::Chain chain = kdl_chain("base_link", "tool0");
  ASSERT_EQ(chain.getNrOfJoints(), 6u);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  std::mt19937 rng(41);
  double worst_fk = 0, worst_j = 0;
  for (int k = 0; k < 300; ++k) {
    const JointVec q = random_q(m, rng);
    KDL::JntArray qk(6);
    for (int i = 0; i < 6; ++i) qk(i) = q[i];
    KDL::Frame f;
    ASSERT_GE(fk.JntToCart(qk, f), 0);
    KDL::Jacobian jk(6);
    ASSERT_GE(jac.JntToJac(qk, jk), 0);

    Eigen::Matrix4d ref = Eigen::Matrix4d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) ref(r, c) = f.M(r, c);
      ref(r, 3) = f.p(r);
    }
    Data d;
    forward_kinematics(m, q, d);
    Jacobian jb;
    jacobian_base(m, d, Frame::kFlange, jb);
    const double e_fk = max_abs(d.base_T_flange.matrix() - ref);
    const double e_j = max_abs(jb - jk.data);
    EXPECT_LT(e_fk, 1e-9) << q.transpose();
    EXPECT_LT(e_j, 1e-9) << q.transpose();
    worst_fk = std::max(worst_fk, e_fk);
    worst_j = std::max(worst_j, e_j);
  }
  RecordProperty("worst_fk", std::to_string(worst_fk));
  RecordProperty("worst_jacobian_base", std::to_string(worst_j));
}

TEST(UrdfKdl, Ur5OtherTipMatchesKdl) {
  // ee_link hangs off wrist_3_link by another fixed joint (rotated by π/2 about z).
  const Model m = from_urdf_file(kUr5, "base_link", "ee_link");
  const KDL::Chain chain = kdl_chain("base_link", "ee_link");
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  std::mt19937 rng(43);
  for (int k = 0; k < 50; ++k) {
    const JointVec q = random_q(m, rng);
    KDL::JntArray qk(6);
    for (int i = 0; i < 6; ++i) qk(i) = q[i];
    KDL::Frame f;
    fk.JntToCart(qk, f);
    KDL::Jacobian jk(6);
    jac.JntToJac(qk, jk);
    Data d;
    forward_kinematics(m, q, d);
    Jacobian jb;
    jacobian_base(m, d, Frame::kFlange, jb);
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(d.base_T_flange.translation()[r], f.p(r), 1e-9);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(d.base_T_flange.linear()(r, c), f.M(r, c), 1e-9);
    }
    EXPECT_LT(max_abs(jb - jk.data), 1e-9);
  }
}
