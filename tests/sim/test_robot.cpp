// Any arm in a trial: the robot as a parameter of the scene (robot: section, set_robot), its
// automatic home pose, the reach check, and whole trials on the UR5, the Panda (7 joints) and
// the Jaco 2 with the kinematic slave.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <string>

#include "nudge/config/reader.hpp"
#include "nudge/control/cost.hpp"
#include "nudge/sim/kinematic_slave.hpp"
#include "nudge/sim/robot.hpp"
#include "nudge/sim/trial.hpp"

using namespace nudge;
using namespace nudge::sim;
using ::testing::HasSubstr;

namespace {

const std::string kRobots = std::string(NUDGE_SOURCE_DIR) + "/robots/";

RobotSpec urdf_robot(const std::string& file, const std::string& base, const std::string& tip) {
  RobotSpec s;
  s.urdf = kRobots + file;
  s.base_link = base;
  s.tip_link = tip;
  return s;
}

struct Arm {
  const char* name;
  RobotSpec spec;
  int nq;
};

std::vector<Arm> arms() {
  return {{"ur5", urdf_robot("ur5_robot.urdf", "base_link", "tool0"), 6},
          {"panda", urdf_robot("panda.urdf", "panda_link0", "panda_link8"), 7},
          {"jaco2", urdf_robot("kinova_j2s6s200.urdf", "j2s6s200_link_base", "j2s6s200_end_effector"), 6}};
}

std::string message(const auto& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

TEST(Robot, AutomaticHomeIsInsideTheLimitsPointsDownAndIsDeterministic) {
  for (const Arm& a : arms()) {
    SCOPED_TRACE(a.name);
    Scene s = default_scene();
    set_robot(s, a.spec);
    const model::Model m = scene_robot(s);
    ASSERT_EQ(m.nq, a.nq);
    EXPECT_TRUE(model::within_limits(m, s.q_home));
    for (int i = m.nq; i < kMaxDof; ++i) EXPECT_EQ(s.q_home[i], 0.0) << "padding";
    // The tool pose the rule asks for, reached exactly.
    model::Data d;
    model::forward_kinematics(m, s.q_home, d);
    const Pose goal = auto_home_tool_pose(s);
    EXPECT_LT((d.base_T_tool.translation() - goal.translation()).norm(), 1e-8);
    EXPECT_GT(d.base_T_tool.linear().col(2).dot(-Vec3::UnitZ()), 1.0 - 1e-9) << "Z_G points down";
    // Out of every joint's cue band where the arm allows it (the UR5 and the Panda); the Jaco 2's
    // short-range second and third joints leave one in the band, with a small cost H.
    const double band = control::JointLimitCostParams{}.q_threshold_rad;
    control::JointLimitCost cost;
    cost.q_min = m.q_min;
    cost.q_max = m.q_max;
    if (std::string(a.name) != "jaco2") {
      for (int i = 0; i < m.nq; ++i) {
        EXPECT_GE(s.q_home[i] - m.q_min[i], band) << "joint " << i;
        EXPECT_GE(m.q_max[i] - s.q_home[i], band) << "joint " << i;
      }
    }
    EXPECT_LT(cost.value(s.q_home), 0.1);
    // Elbow and wrist well above the table (0.25 m), so the tool can go down to the block
    // without the arm reaching the table (MuJoCo, a real table).
    for (int i = 2; i < m.nq; ++i) EXPECT_GE(d.base_T_joint[static_cast<std::size_t>(i)].translation().z(), 0.25) << i;
    EXPECT_GE(d.base_T_flange.translation().z(), 0.25);
    // The same pose again.
    Scene again = default_scene();
    set_robot(again, a.spec);
    EXPECT_EQ(again.q_home, s.q_home);
  }
}

TEST(Robot, TheDefaultTrialSucceedsOnEachArm) {
  // The population-mean virtual subject, every condition, the kinematic slave: the scene and
  // home adapt to the arm without hand tuning.
  for (const Arm& a : arms()) {
    TrialConfig cfg = default_trial_config();
    cfg.trial.log_enabled = false;
    set_robot(cfg.scene, a.spec);
    for (const control::Condition c : control::kPaperConditions) {
      SCOPED_TRACE(std::string(a.name) + " " + control::to_string(c));
      KinematicSlave slave(cfg.scene);
      const TrialResult r = run_trial(cfg, c, default_subject(), slave, nullptr, 3);
      EXPECT_TRUE(r.success) << "completion " << r.completion_time_s << " s";
      EXPECT_GT(r.completion_time_s, 1.0);
      EXPECT_LT(r.completion_time_s, cfg.trial.time_limit_s);
    }
  }
}

// robot.place_object: auto on a block far out of every arm's reach (1.15-1.6 m from the base):
// the block moves along its bearing, keeps its yaw, lands where the rule says (the first of
// its order of preference), its top grasp is reachable within the limits (checked by forward
// kinematics of an IK solve from the home), and the population-mean subject completes the task there.
TEST(Robot, PlaceObjectAutoMovesAnUnreachableBlockWithinReachOnItsBearing) {
  std::vector<Arm> all = arms();
  all.push_back({"viper850", RobotSpec{}, 6});
  for (Arm a : all) {
    SCOPED_TRACE(a.name);
    a.spec.place_object = ObjectPlacement::kWithinReach;
    TrialConfig cfg = default_trial_config();
    cfg.trial.log_enabled = false;
    // The URDF arms' automatic home follows the block; the Viper keeps the paper's home, so its
    // block stays on the paper's bearing (another bearing is another task for the Viper).
    const bool viper = a.spec.is_builtin();
    const Vec3 far = viper ? Vec3(Vec3(0.55, 0.10, 0.0).normalized() * 1.15) : Vec3(1.15, 1.1, 0.0);
    cfg.scene.object_x_m = far.x();
    cfg.scene.object_y_m = far.y();
    const double yaw = cfg.scene.object_yaw_rad;
    Scene before = cfg.scene;
    before.robot = a.spec;
    set_robot(cfg.scene, a.spec);
    const Scene& s = cfg.scene;
    const Vec3 p(s.object_x_m, s.object_y_m, 0.0), u = far.normalized();
    EXPECT_LT(p.cross(u).norm(), 1e-12) << "on the bearing";
    EXPECT_GT(p.dot(u), kPlaceMin_m - 1e-12);
    EXPECT_LT(p.norm(), 1.0) << "moved in";
    EXPECT_EQ(s.object_yaw_rad, yaw);
    // The rule: the first of the preferred order (the first whose home exists), and that order
    // is the documented one: rank (well conditioned and out of the cue bands, well
    // conditioned, the rest), then σ_min.
    const model::Model m = scene_robot(s);
    std::vector<ObjectDistance> d = object_distances(m, before);
    ASSERT_FALSE(d.empty());
    for (std::size_t i = 1; i < d.size(); ++i) EXPECT_GT(d[i].r_m, d[i - 1].r_m) << "near to far";
    double best = 0.0;
    for (const ObjectDistance& x : d) best = std::max(best, x.sigma_min);
    sort_by_placement_preference(d);
    const auto rank = [&](const ObjectDistance& x) { return x.sigma_min >= 0.9 * best ? (x.out_of_cue_bands ? 0 : 1) : 2; };
    for (std::size_t i = 1; i < d.size(); ++i) {
      EXPECT_LE(rank(d[i - 1]), rank(d[i]));
      if (rank(d[i - 1]) == rank(d[i])) {
        EXPECT_GE(d[i - 1].sigma_min, d[i].sigma_min);
      }
    }
    EXPECT_NEAR(p.norm(), d.front().r_m, 1e-9) << "the most preferred distance (its home exists)";
    EXPECT_GE(d.front().sigma_min, 0.9 * best);
    // Reachable: the top grasp solved from the home, checked by forward kinematics.
    Pose grasp = object_rest_pose(s);
    grasp.linear() = grasp.linear() * Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()).toRotationMatrix();
    JointVec q = s.q_home;
    ASSERT_TRUE(solve_tool_ik(m, grasp, q));
    model::Data fk;
    model::forward_kinematics(m, q, fk);
    EXPECT_LT((fk.base_T_tool.translation() - grasp.translation()).norm(), 1e-8);
    EXPECT_GT((fk.base_T_tool.linear().transpose() * grasp.linear()).trace(), 3.0 - 1e-8);
    EXPECT_TRUE(model::within_limits(m, q));
    // Deterministic.
    Scene again = before;
    set_robot(again, a.spec);
    EXPECT_EQ(again.object_x_m, s.object_x_m);
    EXPECT_EQ(again.q_home, s.q_home);
    // The task works there.
    for (const control::Condition c : control::kPaperConditions) {
      SCOPED_TRACE(control::to_string(c));
      KinematicSlave slave(cfg.scene);
      const TrialResult r = run_trial(cfg, c, default_subject(), slave, nullptr, 3);
      EXPECT_TRUE(r.success) << "completion " << r.completion_time_s << " s";
    }
  }
}

TEST(Robot, PlaceObjectIsAKeyOfTheRobotSection) {
  const std::string ur5 = "robot: {urdf: " + kRobots + "ur5_robot.urdf, base: base_link, tip: tool0";
  const TrialConfig c = parse_trial_config(ur5 + ", place_object: auto}\nscene: {object: {x_m: 1.15, y_m: 1.1}}\n");
  EXPECT_EQ(c.scene.robot.place_object, ObjectPlacement::kWithinReach);
  EXPECT_LT(std::hypot(c.scene.object_x_m, c.scene.object_y_m), 1.0);
  EXPECT_EQ(parse_trial_config(ur5 + "}\n").scene.robot.place_object, ObjectPlacement::kGiven);
  EXPECT_THAT(message([&] { parse_trial_config(ur5 + ", place_object: sideways}\n"); }), HasSubstr("place_object"));
}

// robot.mount_xyz_m / mount_rpy_deg: the gripper mounted off the flange axis. The tool pose is
// flange · mount · (tcp_offset along the mount's z), with the URDF rpy convention written out
// here by hand; the automatic home and the task adapt (the mean subject succeeds with a 15°
// tilted mount on the UR5).
TEST(Robot, TheGripperMountSitsBetweenTheFlangeAndTheTcp) {
  const auto rx = [](double a) { Mat3 r; r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a); return r; };
  const auto ry = [](double a) { Mat3 r; r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a); return r; };
  const auto rz = [](double a) { Mat3 r; r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1; return r; };
  const double d = std::numbers::pi / 180.0;
  RobotSpec spec = arms()[0].spec;  // UR5
  spec.mount_xyz_m = {0.01, -0.02, 0.03};
  spec.mount_rpy_deg = {10.0, -20.0, 30.0};
  spec.home_deg = {0, -90, 90, -90, -90, 0};
  Scene s = default_scene();
  set_robot(s, spec);
  const model::Model m = scene_robot(s);
  const Mat3 r_mount = rz(30 * d) * ry(-20 * d) * rx(10 * d);
  const Vec3 p_mount(0.01, -0.02, 0.03);
  for (int k = 0; k < 10; ++k) {
    JointVec q = JointVec::Zero();
    for (int i = 0; i < m.nq; ++i) q[i] = 0.3 * std::sin(1.7 * k + i);
    model::Data fk;
    model::forward_kinematics(m, q, fk);
    const Mat3 r_flange = fk.base_T_flange.linear();
    const Vec3 want_p = fk.base_T_flange.translation() + r_flange * (p_mount + r_mount * Vec3(0, 0, s.gripper.tcp_offset_m));
    EXPECT_LT((fk.base_T_tool.translation() - want_p).norm(), 1e-12) << k;
    EXPECT_LT((fk.base_T_tool.linear() - r_flange * r_mount).norm(), 1e-12) << k;
  }
  // A tilted mount: the automatic home still points the tool down, and the task works.
  TrialConfig cfg = default_trial_config();
  cfg.trial.log_enabled = false;
  RobotSpec tilted = arms()[0].spec;
  tilted.mount_rpy_deg = {15.0, 0.0, 0.0};
  set_robot(cfg.scene, tilted);
  model::Data home;
  model::forward_kinematics(scene_robot(cfg.scene), cfg.scene.q_home, home);
  EXPECT_GT(home.base_T_tool.linear().col(2).dot(-Vec3::UnitZ()), 1.0 - 1e-9);
  EXPECT_LT(home.base_T_flange.linear().col(2).dot(-Vec3::UnitZ()), std::cos(10 * d)) << "the flange is tilted";
  for (const control::Condition c : control::kPaperConditions) {
    SCOPED_TRACE(control::to_string(c));
    KinematicSlave slave(cfg.scene);
    EXPECT_TRUE(run_trial(cfg, c, default_subject(), slave, nullptr, 3).success);
  }
  // The keys, and their bounds.
  const std::string ur5 = "robot: {urdf: " + kRobots + "ur5_robot.urdf, base: base_link, tip: tool0";
  const TrialConfig y = parse_trial_config(ur5 + ", mount_xyz_m: [0.01, -0.02, 0.03], mount_rpy_deg: [10, -20, 30]}\n");
  EXPECT_EQ(y.scene.robot.mount_rpy_deg[1], -20.0);
  EXPECT_LT((flange_T_tool(y.scene).linear() - r_mount).norm(), 1e-12);
  EXPECT_THAT(message([&] { parse_trial_config(ur5 + ", mount_xyz_m: [2, 0, 0]}\n"); }), HasSubstr("mount_xyz_m"));
}

TEST(Robot, TheBuiltInViperIsUnchanged) {
  Scene s = default_scene();
  const JointVec home = s.q_home;
  set_robot(s, RobotSpec{});
  EXPECT_EQ(s.q_home, home);
  EXPECT_EQ(scene_robot(s).name, model::viper850().name);
}

TEST(Robot, YamlSectionWithAPathRelativeToTheConfigFile) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "nudge_test_robot_yaml";
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(kRobots + "ur5_robot.urdf", dir / "ur5.urdf",
                             std::filesystem::copy_options::overwrite_existing);
  const std::filesystem::path cfg_path = dir / "ur5.yaml";
  std::ofstream(cfg_path) << "robot: {urdf: ur5.urdf, base: base_link, tip: tool0, home_deg: [0, -90, 90, -90, -90, 0]}\n";
  const TrialConfig c = load_trial_config(cfg_path.string());
  EXPECT_EQ(c.scene.robot.urdf, (dir / "ur5.urdf").string());
  EXPECT_NEAR(c.scene.q_home[1], -std::numbers::pi / 2, 1e-12);
  EXPECT_EQ(scene_robot(c.scene).nq, 6);
  std::filesystem::remove_all(dir);
}

TEST(Robot, BadRobotsAreClearErrors) {
  EXPECT_THAT(message([] { parse_trial_config("robot: {builtin: puma560}\n"); }), HasSubstr("robot.builtin"));
  EXPECT_THAT(message([] { parse_trial_config("robot: {urdf: x.urdf}\n"); }), HasSubstr("needs base and tip"));
  EXPECT_THAT(message([] { parse_trial_config("robot: {base: a, tip: b}\n"); }), HasSubstr("give urdf too"));
  const std::string ur5 = "robot: {urdf: " + kRobots + "ur5_robot.urdf, base: base_link, tip: tool0";
  EXPECT_THAT(message([&] { parse_trial_config(ur5 + ", home_deg: [0, 0, 0]}\n"); }),
              HasSubstr("3 numbers for a 6-joint arm"));
  EXPECT_THAT(message([&] { parse_trial_config(ur5 + ", home_deg: [0, 0, 0, 0, 0, 400]}\n"); }),
              HasSubstr("outside the robot's joint limits"));
  // The Viper's home key with another arm.
  EXPECT_THAT(message([&] { parse_trial_config(ur5 + "}\nscene: {q_home_deg: [0, 0, 0, 0, 0, 0]}\n"); }),
              HasSubstr("robot.home_deg"));
  // A block far out of the UR5's 0.85 m reach.
  EXPECT_THAT(message([&] { parse_trial_config(ur5 + "}\nscene: {object: {x_m: 1.15, y_m: 1.1}}\n"); }),
              ::testing::AnyOf(HasSubstr("out of reach"), HasSubstr("no home pose")));
  EXPECT_THAT(message([&] { parse_trial_config("robot: {urdf: /nonexistent.urdf, base: a, tip: b}\n"); }),
              HasSubstr("nonexistent.urdf"));
}

TEST(Robot, FingerprintChangesWithTheFile) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / "nudge_test_fingerprint.urdf";
  std::filesystem::copy_file(kRobots + "ur5_robot.urdf", p, std::filesystem::copy_options::overwrite_existing);
  const std::string a = file_fingerprint(p.string());
  EXPECT_EQ(a.size(), 16u);
  EXPECT_EQ(a, file_fingerprint(p.string()));
  std::ofstream(p, std::ios::app) << " ";
  EXPECT_NE(a, file_fingerprint(p.string()));
  std::filesystem::remove(p);
}

// The link's arm check (docs/robots.md): the identity follows the URDF's bytes (not its path),
// the chain and the joint count, and the built-in arm is none of the URDF arms.
TEST(Robot, ArmIdentityCoversTheBytesTheChainAndTheJointCount) {
  RobotSpec ur5;
  ur5.urdf = kRobots + "ur5_robot.urdf";
  ur5.base_link = "base_link";
  ur5.tip_link = "tool0";
  const ArmIdentity a = arm_identity(ur5, 6);
  EXPECT_NE(a.fingerprint, 0u);
  EXPECT_EQ(a.fingerprint, arm_identity(ur5, 6).fingerprint);
  EXPECT_THAT(a.description, HasSubstr("ur5_robot.urdf (base_link -> tool0), 6 joints"));

  const std::filesystem::path copy = std::filesystem::temp_directory_path() / "nudge_test_arm_copy.urdf";
  std::filesystem::copy_file(ur5.urdf, copy, std::filesystem::copy_options::overwrite_existing);
  RobotSpec moved = ur5;
  moved.urdf = copy.string();
  EXPECT_EQ(arm_identity(moved, 6).fingerprint, a.fingerprint) << "the same bytes elsewhere are the same arm";
  std::ofstream(copy, std::ios::app) << " ";
  EXPECT_NE(arm_identity(moved, 6).fingerprint, a.fingerprint) << "one byte more is another arm";
  std::filesystem::remove(copy);

  RobotSpec other_tip = ur5;
  other_tip.tip_link = "wrist_3_link";
  RobotSpec other_base = ur5;
  other_base.base_link = "base";
  const RobotSpec viper;  // the built-in
  std::set<std::uint64_t> seen{a.fingerprint};
  for (const std::uint64_t f : {arm_identity(other_tip, 6).fingerprint, arm_identity(other_base, 6).fingerprint,
                                arm_identity(ur5, 7).fingerprint, arm_identity(viper, 6).fingerprint})
    EXPECT_TRUE(seen.insert(f).second) << "a different arm got a fingerprint already seen";
  EXPECT_THAT(arm_identity(viper, 6).description, HasSubstr("viper850, 6 joints"));
}
