// The generated MJCF against nudge's kinematic model (one source of truth) and MuJoCo's
// own view of the compiled model.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <random>
#include <stdexcept>

#include "nudge/physics/mjcf.hpp"
#include "nudge/slaves/physics_scene.hpp"
#include "physics_test_util.hpp"

inline constexpr int kViperDof = 6;  // the 6-joint Viper S850 these tests drive

namespace nudge::physics {
namespace {

Pose site_pose(const mjModel* m, const mjData* d, const char* name) {
  const int id = mj_name2id(m, mjOBJ_SITE, name);
  Pose t = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    t.translation()[r] = d->site_xpos[3 * id + r];
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = d->site_xmat[9 * id + 3 * r + c];
  }
  return t;
}

TEST(Mjcf, SitesMatchNudgeForwardKinematicsAtRandomConfigurations) {
  const auto s = test::scene();
  const model::Model robot = test::robot(s);
  MujocoSlave slave(robot, slaves::physics_options(s));
  const mjModel* m = slave.mj_model();
  mjData* d = mj_makeData(m);
  std::mt19937 rng(7);
  model::Data fk;
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    JointVec q = JointVec::Zero();
    for (int i = 0; i < kViperDof; ++i)
      q[i] = std::uniform_real_distribution<double>(robot.q_min[i], robot.q_max[i])(rng);
    for (int i = 0; i < kViperDof; ++i) d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, robot.joints[i].name.c_str())]] = q[i];
    mj_kinematics(m, d);
    model::forward_kinematics(robot, q, fk);
    const Pose flange = site_pose(m, d, mjcf_names::kFlangeSite), tool = site_pose(m, d, mjcf_names::kToolSite);
    worst = std::max({worst, (flange.matrix() - fk.base_T_flange.matrix()).cwiseAbs().maxCoeff(),
                      (tool.matrix() - fk.base_T_tool.matrix()).cwiseAbs().maxCoeff()});
    // Joint frames too: body i's frame is joint i's frame after its motion.
    for (int i = 0; i < kViperDof; ++i) {
      const int b = mj_name2id(m, mjOBJ_BODY, ("link" + std::to_string(i + 1)).c_str());
      const Vec3 p(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]);
      const Vec3 z(d->xmat[9 * b + 2], d->xmat[9 * b + 5], d->xmat[9 * b + 8]);
      worst = std::max({worst, (p - fk.base_T_joint[i].translation()).cwiseAbs().maxCoeff(),
                        (z - fk.base_T_joint[i].linear().col(2)).cwiseAbs().maxCoeff()});
    }
  }
  EXPECT_LT(worst, 1e-9);
  // The ViSP fact from platform.md: at q = 0 the flange is at (0.350, 0, 0.9216) with identity rotation.
  for (int i = 0; i < m->nq; ++i) d->qpos[i] = m->qpos0[i];
  for (int i = 0; i < kViperDof; ++i) d->qpos[i] = 0.0;
  mj_kinematics(m, d);
  const Pose f0 = site_pose(m, d, mjcf_names::kFlangeSite);
  EXPECT_NEAR((f0.translation() - Vec3(0.350, 0.0, 0.9216)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((f0.linear() - Mat3::Identity()).norm(), 0.0, 1e-12);
  mj_deleteData(d);
}

TEST(Mjcf, JointRangesMassesAndContactFiltering) {
  const auto s = test::scene();
  const model::Model robot = test::robot(s);
  const PhysicsOptions opt = slaves::physics_options(s);
  MujocoSlave slave(robot, opt);
  const mjModel* m = slave.mj_model();
  for (int i = 0; i < kViperDof; ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, robot.joints[i].name.c_str());
    ASSERT_GE(j, 0);
    EXPECT_TRUE(m->jnt_limited[j]);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j], robot.q_min[i]);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j + 1], robot.q_max[i]);
  }
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.001);
  EXPECT_EQ(m->opt.cone, mjCONE_ELLIPTIC);
  EXPECT_DOUBLE_EQ(m->opt.impratio, 5.0);
  // Moving arm + gripper mass, and the block's mass as the paper's 0.28 kg.
  const int obj = mj_name2id(m, mjOBJ_BODY, mjcf_names::kObjectBody);
  EXPECT_DOUBLE_EQ(m->body_mass[obj], 0.28);
  double robot_mass = 0.0;
  for (int b = 1; b < obj; ++b) robot_mass += m->body_mass[b];
  const double expected = [&] {
    double sum = opt.gripper.palm_mass_kg + 2 * opt.gripper.finger_mass_kg;
    for (int k = 0; k < robot.nq; ++k) sum += opt.arm.link_mass_kg[k];  // the arm's own links
    return sum;
  }();
  EXPECT_NEAR(robot_mass, expected, 1e-9);
  EXPECT_NEAR(robot_mass + opt.arm.base_mass_kg, 28.0, 1.5);  // Viper S850 data sheet: ~28 kg
  // No robot geom collides with another robot geom.
  for (int a = 0; a < m->ngeom; ++a)
    for (int b = a + 1; b < m->ngeom; ++b) {
      const int ba = m->geom_bodyid[a], bb = m->geom_bodyid[b];
      if (ba < 1 || bb < 1 || ba >= obj || bb >= obj) continue;
      EXPECT_FALSE((m->geom_contype[a] & m->geom_conaffinity[b]) || (m->geom_contype[b] & m->geom_conaffinity[a]))
          << "robot geoms " << a << " and " << b << " would collide";
    }
  // The MJCF mentions the model's name and is what was compiled.
  EXPECT_NE(slave.mjcf().find("nudge_viper850"), std::string::npos);
}

TEST(Mjcf, BadOptionsAreRejectedWithTheirName) {
  const auto s = test::scene();
  const model::Model robot = test::robot(s);
  PhysicsOptions o = slaves::physics_options(s);
  o.timestep_s = -1;
  try {
    make_mjcf(robot, o);
    FAIL() << "negative timestep accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("timestep_s"), std::string::npos);
  }
  o = slaves::physics_options(s);
  o.gripper.max_opening_m = std::nan("");
  EXPECT_THROW(make_mjcf(robot, o), std::invalid_argument);
  o = slaves::physics_options(s);
  o.scene.object_mass_kg = 0.0;
  EXPECT_THROW(MujocoSlave(robot, o), std::invalid_argument);
}

TEST(Mjcf, OptionsFromSceneCarryTheScene) {
  auto s = test::scene();
  s.object.mass_kg = 0.3;
  s.gripper.grip_force_N = 25.0;
  s.gripper.max_opening_m = 0.11;
  const PhysicsOptions o = slaves::physics_options(s);
  EXPECT_DOUBLE_EQ(o.scene.object_mass_kg, 0.3);
  EXPECT_DOUBLE_EQ(o.gripper.finger_force_N, 25.0);
  EXPECT_DOUBLE_EQ(o.gripper.max_opening_m, 0.11);
  EXPECT_NEAR((2.0 * o.scene.object_half_size_m - s.object.size_m).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace nudge::physics
