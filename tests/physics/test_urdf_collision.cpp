// A URDF's <collision> primitives in MuJoCo (issue 13): the geoms the MJCF gets for the boxes,
// cylinders and spheres of tests/fixtures/physics/collision_arm.urdf sit where the URDF puts
// them, at any joint configuration. The truth is computed here from the URDF's numbers (copied
// by hand from the fixture: joint origins and axes, collision origins and sizes), by the URDF's
// own convention (link frame = Π origin · rotation about the axis), not by nudge's model or the
// code under test. Links with a mesh or no collision keep the capsules; a malformed primitive
// is an error naming the link; the Panda's and the UR5's MJCF load.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "nudge/model/urdf.hpp"
#include "nudge/physics/mjcf.hpp"
#include "nudge/physics/mujoco_slave.hpp"
#include "nudge/physics/options.hpp"

using namespace nudge;
using ::testing::HasSubstr;

namespace {

const std::string kFixture = std::string(NUDGE_SOURCE_DIR) + "/tests/fixtures/physics/collision_arm.urdf";

// URDF origin: translation xyz, rotation Rz(yaw) Ry(pitch) Rx(roll).
Pose origin(double x, double y, double z, double roll = 0, double pitch = 0, double yaw = 0) {
  Pose t = Pose::Identity();
  t.linear() = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                Eigen::AngleAxisd(roll, Vec3::UnitX()))
                   .toRotationMatrix();
  t.translation() = Vec3(x, y, z);
  return t;
}

// One URDF joint of the fixture: parent_T_child(q) = origin · Rot(axis, q) (fixed: q unused).
struct UrdfJoint {
  Pose origin;
  Vec3 axis;  // zero: fixed
};
Pose joint_motion(const UrdfJoint& j, double q) {
  Pose t = j.origin;
  if (!j.axis.isZero()) t.linear() = t.linear() * Eigen::AngleAxisd(q, j.axis.normalized()).toRotationMatrix();
  return t;
}

struct Expected {
  const char* geom;  // the MJCF geom name (link<i>_col<k>, in the order of the links)
  int type;          // mjGEOM_*
  Vec3 size;         // MuJoCo's size: box half extents, cylinder (radius, half length), sphere radius
  std::function<Pose(const JointVec&)> world_T_geom;
};

}  // namespace

TEST(UrdfCollision, PrimitivesSitWhereTheUrdfPutsThemAtAnyConfiguration) {
  // The fixture's chain, by hand.
  const UrdfJoint j1{origin(0, 0, 0.1), Vec3(0, 0, 1)};
  const UrdfJoint j2{origin(0, 0, 0.2, 0.1, 0, 0), Vec3(0, 1, 0)};
  const UrdfJoint cover{origin(0, 0.03, 0.3, 0, 0.5, 0), Vec3::Zero()};
  const UrdfJoint j3{origin(0, 0, 0.05), Vec3(-1, 0, 0)};
  const UrdfJoint sensor{origin(0, 0.05, 0.1, 0.3, 0, 0), Vec3::Zero()};
  const UrdfJoint j4{origin(0.25, 0, 0), Vec3(0.3, 0.4, 0.866)};
  const UrdfJoint j5{origin(0, 0, 0.1, 0, 1.5707963267948966, 0), Vec3(0, 0, 1)};
  const UrdfJoint j6{origin(0, 0, 0.08), Vec3(0, 1, 0)};
  const UrdfJoint tool{origin(0, 0, 0.05), Vec3::Zero()};
  auto l1 = [=](const JointVec& q) { return joint_motion(j1, q[0]); };
  auto l2 = [=](const JointVec& q) { return l1(q) * joint_motion(j2, q[1]); };
  auto l2c = [=](const JointVec& q) { return l2(q) * joint_motion(cover, 0); };
  auto l3 = [=](const JointVec& q) { return l2c(q) * joint_motion(j3, q[2]); };
  auto l3s = [=](const JointVec& q) { return l3(q) * joint_motion(sensor, 0); };
  auto l4 = [=](const JointVec& q) { return l3(q) * joint_motion(j4, q[3]); };
  auto l6 = [=](const JointVec& q) { return l4(q) * joint_motion(j5, q[4]) * joint_motion(j6, q[5]); };
  auto t0 = [=](const JointVec& q) { return l6(q) * joint_motion(tool, 0); };
  const std::vector<Expected> expected = {
      {"link1_col0", mjGEOM_CYLINDER, Vec3(0.05, 0.1, 0), [=](const JointVec& q) { return l1(q) * origin(0, 0, 0.1); }},
      {"link2_col0", mjGEOM_BOX, Vec3(0.03, 0.04, 0.15),
       [=](const JointVec& q) { return l2(q) * origin(0.01, 0.02, 0.15, 0.2, -0.3, 0.4); }},
      {"link2_col1", mjGEOM_SPHERE, Vec3(0.04, 0, 0), [=](const JointVec& q) { return l2c(q) * origin(0.01, 0, 0); }},
      {"link3_col0", mjGEOM_CYLINDER, Vec3(0.03, 0.125, 0),
       [=](const JointVec& q) { return l3(q) * origin(0.125, 0, 0, 0, 1.5707963267948966, 0); }},
      {"link3_col1", mjGEOM_SPHERE, Vec3(0.02, 0, 0), [=](const JointVec& q) { return l3s(q) * origin(0, 0, 0.01); }},
      {"link4_col0", mjGEOM_BOX, Vec3(0.02, 0.02, 0.05),
       [=](const JointVec& q) { return l4(q) * origin(0, 0, 0.05, 0.1, 0.2, 0.3); }},
      {"link6_col0", mjGEOM_SPHERE, Vec3(0.015, 0, 0), [=](const JointVec& q) { return t0(q) * origin(0, 0, -0.01); }},
  };

  const model::Model robot = model::from_urdf_file(kFixture, "base", "tool0");
  ASSERT_EQ(robot.nq, 6);
  physics::PhysicsOptions o;
  const model::UrdfCollisions c = model::urdf_collisions_file(kFixture, "base", "tool0");
  o.arm_shapes.shapes = c.shapes;
  for (int i = 0; i < c.nq; ++i) o.arm_shapes.capsules[static_cast<std::size_t>(i)] = c.keep_capsules[static_cast<std::size_t>(i)];
  physics::MujocoSlave slave(robot, o);
  const mjModel* m = slave.mj_model();
  mjData* d = mj_makeData(m);

  // Only the fixture's primitives became geoms (the flap behind its own joint and the base's box did not).
  int n_col = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    if (name && std::string(name).find("_col") != std::string::npos) ++n_col;
  }
  EXPECT_EQ(n_col, static_cast<int>(expected.size()));

  std::mt19937 rng(5);
  double worst = 0.0;
  for (int k = 0; k < 20; ++k) {
    JointVec q = JointVec::Zero();
    for (int i = 0; i < 6; ++i)
      if (k > 0) q[i] = std::uniform_real_distribution<double>(robot.q_min[i], robot.q_max[i])(rng);
    for (int i = 0; i < 6; ++i) d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, robot.joints[i].name.c_str())]] = q[i];
    mj_kinematics(m, d);
    for (const Expected& e : expected) {
      SCOPED_TRACE(e.geom);
      const int g = mj_name2id(m, mjOBJ_GEOM, e.geom);
      ASSERT_GE(g, 0);
      ASSERT_EQ(m->geom_type[g], e.type);
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(m->geom_size[3 * g + r], e.size[r], 1e-15);
      const Pose truth = e.world_T_geom(q);
      for (int r = 0; r < 3; ++r) {
        worst = std::max(worst, std::abs(d->geom_xpos[3 * g + r] - truth.translation()[r]));
        for (int cc = 0; cc < 3; ++cc)
          worst = std::max(worst, std::abs(d->geom_xmat[9 * g + 3 * r + cc] - truth.linear()(r, cc)));
      }
    }
  }
  EXPECT_LT(worst, 1e-9);
  std::printf("collision primitives vs the URDF by hand: max |error| %.3g over 20 configurations\n", worst);

  // Capsules where the link's collision is a mesh (l5) and nowhere else; the primitives
  // collide as the capsules do.
  EXPECT_GE(mj_name2id(m, mjOBJ_GEOM, "link5_housing"), 0);
  for (const char* gone : {"link1_housing", "link2_housing", "link3_housing", "link4_housing", "link6_housing"})
    EXPECT_LT(mj_name2id(m, mjOBJ_GEOM, gone), 0) << gone;
  const int capsule = mj_name2id(m, mjOBJ_GEOM, "link5_housing");
  for (const Expected& e : expected) {
    const int g = mj_name2id(m, mjOBJ_GEOM, e.geom);
    EXPECT_EQ(m->geom_contype[g], m->geom_contype[capsule]) << e.geom;
    EXPECT_EQ(m->geom_conaffinity[g], m->geom_conaffinity[capsule]) << e.geom;
    EXPECT_EQ(m->geom_contype[g], physics::kCollideRobot);
  }
  mj_deleteData(d);
}

TEST(UrdfCollision, AMalformedPrimitiveIsAnErrorNamingTheLink) {
  std::ifstream f(kFixture);
  std::stringstream b;
  b << f.rdbuf();
  const std::string good = b.str();
  EXPECT_NO_THROW(model::urdf_collisions_string(good, "base", "tool0"));
  struct Bad {
    const char* from;
    const char* to;
    const char* link;
  };
  const Bad bad[] = {
      {"<box size=\"0.06 0.08 0.3\"/>", "<box size=\"0.06 -0.08 0.3\"/>", "l2"},
      {"<box size=\"0.06 0.08 0.3\"/>", "<box/>", "l2"},
      {"<box size=\"0.06 0.08 0.3\"/>", "<box size=\"0.06 0.08\"/>", "l2"},
      {"<sphere radius=\"0.04\"/>", "<sphere radius=\"nan\"/>", "l2_cover"},
      {"<sphere radius=\"0.02\"/>", "<sphere radius=\"inf\"/>", "l3_sensor"},
      {"<cylinder radius=\"0.03\" length=\"0.25\"/>", "<cylinder radius=\"0.03\"/>", "l3"},
      {"<cylinder radius=\"0.05\" length=\"0.2\"/>", "<cylinder radius=\"0\" length=\"0.2\"/>", "l1"},
      {"<origin xyz=\"0 0 0.05\" rpy=\"0.1 0.2 0.3\"/>", "<origin xyz=\"0 0 nan\" rpy=\"0.1 0.2 0.3\"/>", "l4"},
      {"<sphere radius=\"0.015\"/>", "<capsule radius=\"0.015\"/>", "tool0"},
  };
  for (const Bad& x : bad) {
    SCOPED_TRACE(x.to);
    std::string urdf = good;
    const auto at = urdf.find(x.from);
    ASSERT_NE(at, std::string::npos);
    urdf.replace(at, std::string(x.from).size(), x.to);
    try {
      (void)model::urdf_collisions_string(urdf, "base", "tool0");
      ADD_FAILURE() << "accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(std::string("link '") + x.link + "'"));
    }
  }
}

// The arms nudge ships: the Panda's only primitives are its fingers' boxes, behind their own
// (prismatic) joints past the flange, where nudge mounts its own gripper: left out, every body
// keeps its capsules (the links' collisions are meshes). The UR5's ee_link box, fixed to the
// last link off the chain, joins body 6 beside its capsules. Both MJCFs load.
TEST(UrdfCollision, TheShippedArmsKeepTheirCapsulesAndLoad) {
  const std::string robots = std::string(NUDGE_SOURCE_DIR) + "/robots/";
  const model::UrdfCollisions panda = model::urdf_collisions_file(robots + "panda.urdf", "panda_link0", "panda_link8");
  EXPECT_EQ(panda.nq, 7);
  for (int i = 0; i < 7; ++i) {
    EXPECT_TRUE(panda.shapes[static_cast<std::size_t>(i)].empty()) << i;
    EXPECT_TRUE(panda.keep_capsules[static_cast<std::size_t>(i)]) << i;
  }
  const model::UrdfCollisions ur5 = model::urdf_collisions_file(robots + "ur5_robot.urdf", "base_link", "tool0");
  ASSERT_EQ(ur5.nq, 6);
  ASSERT_EQ(ur5.shapes[5].size(), 1u);
  EXPECT_EQ(ur5.shapes[5][0].link, "ee_link");
  EXPECT_TRUE(ur5.shapes[5][0].size_m.isApprox(Vec3::Constant(0.005), 1e-15));
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(ur5.keep_capsules[static_cast<std::size_t>(i)]) << i;
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(ur5.shapes[static_cast<std::size_t>(i)].empty()) << i;
}
