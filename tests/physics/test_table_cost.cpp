// Table-proximity cost: gradient against finite differences, and its points against the
// MJCF gripper geometry.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <random>

#include "nudge/physics/mjcf.hpp"
#include "nudge/physics/table_cost.hpp"
#include "nudge/slaves/physics_scene.hpp"
#include "physics_test_util.hpp"

inline constexpr int kViperDof = 6;  // the 6-joint Viper S850 these tests drive

namespace nudge::physics {
namespace {

TEST(TableCost, ZeroHighAbovePositiveNearTheTable) {
  const auto s = test::scene();
  const model::Model m = test::robot(s);
  const PhysicsOptions o = slaves::physics_options(s);
  const TableCost cost(m, o.scene, o.gripper);
  EXPECT_GT(cost.min_height(s.q_home), cost.params().h_min_m);
  EXPECT_EQ(cost.value(s.q_home), 0.0);
  EXPECT_EQ(cost.gradient(s.q_home), JointVec::Zero());
  // Gripper pointing down with its tips 1 cm above the table.
  model::Data fk;
  model::forward_kinematics(m, s.q_home, fk);
  JointVec q = s.q_home;
  ASSERT_TRUE(test::solve_ik(m, test::top_grasp(test::object_rest(s), 0.01, fk.base_T_tool), q));
  EXPECT_NEAR(cost.min_height(q), 0.01, 1e-9);
  const double e = cost.params().h_min_m - 0.01;
  EXPECT_NEAR(cost.value(q), 4 * cost.params().k * e * e, 1e-9);  // the four fingertip corners
}

TEST(TableCost, GradientMatchesFiniteDifferences) {
  const auto s = test::scene();
  const model::Model m = test::robot(s);
  const PhysicsOptions o = slaves::physics_options(s);
  const TableCost cost(m, o.scene, o.gripper);
  model::Data fk;
  model::forward_kinematics(m, s.q_home, fk);
  std::mt19937 rng(3);
  int active = 0;
  for (int trial = 0; trial < 40; ++trial) {
    JointVec q = s.q_home;
    Pose goal = test::top_grasp(test::object_rest(s), std::uniform_real_distribution<double>(-0.01, 0.04)(rng),
                                fk.base_T_tool);
    goal.linear() = goal.linear() * exp_so3(Vec3(std::uniform_real_distribution<double>(-0.4, 0.4)(rng),
                                                 std::uniform_real_distribution<double>(-0.4, 0.4)(rng), 0.0));
    if (!test::solve_ik(m, goal, q)) continue;
    if (cost.value(q) <= 0.0) continue;
    ++active;
    const JointVec g = cost.gradient(q);
    const double h = 1e-6;
    for (int i = 0; i < kViperDof; ++i) {
      JointVec qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const double fd = (cost.value(qp) - cost.value(qm)) / (2 * h);
      EXPECT_NEAR(g[i], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "joint " << i;
    }
  }
  EXPECT_GT(active, 20);
}

TEST(TableCost, FingertipPointsAreTheMjcfPadCornersAtFullOpening) {
  const auto s = test::scene();
  const model::Model m = test::robot(s);
  const PhysicsOptions o = slaves::physics_options(s);
  const TableCost cost(m, o.scene, o.gripper);
  MujocoSlave slave(m, o);
  slave.reset(s.q_home, test::object_rest(s));  // gripper open
  const mjModel* mm = slave.mj_model();
  const mjData* d = slave.mj_data();
  model::Data fk;
  model::forward_kinematics(m, s.q_home, fk);
  for (const char* pad : {mjcf_names::kPadGeomLeft, mjcf_names::kPadGeomRight}) {
    const int g = mj_name2id(mm, mjOBJ_GEOM, pad);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(d->geom_xmat + 9 * g);
    const Vec3 c(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
    const Vec3 half(mm->geom_size[3 * g], mm->geom_size[3 * g + 1], mm->geom_size[3 * g + 2]);
    // Outer tip corners of this pad (outer face, tip end along +z of the tool).
    for (int sy : {-1, 1}) {
      const Vec3 tool_x = fk.base_T_tool.linear().col(0);
      const double sx = (c - fk.base_T_tool.translation()).dot(tool_x) > 0 ? 1.0 : -1.0;
      const Vec3 corner_base = c + r * Vec3(0, sy * half.y(), half.z()) + sx * half.x() * tool_x;
      const Vec3 corner_tool = fk.base_T_tool.inverse() * corner_base;
      double best = 1e9;
      for (int k = 0; k < cost.point_count(); ++k) best = std::min(best, (cost.tool_p_point(k) - corner_tool).norm());
      EXPECT_LT(best, 1e-9) << pad;
    }
  }
}

}  // namespace
}  // namespace nudge::physics
