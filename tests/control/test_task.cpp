#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <cstring>
#include <random>

#include "nudge/control/task.hpp"
#include "nudge/math/lie.hpp"

using namespace nudge;
using namespace nudge::control;

namespace {

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}

// Bearing s of a fixed object point from a tool pose.
Vec3 bearing(const Pose& base_T_tool, const Vec3& base_p_obj) {
  return (base_T_tool.linear().transpose() * (base_p_obj - base_T_tool.translation())).normalized();
}

// Moves a pose by a tool-frame twist u for time dt (exact exponential of a constant body twist,
// integrated finely).
Pose integrate(const Pose& t, const Twist& u, double dt) {
  Pose out = t;
  const int n = 20;
  for (int i = 0; i < n; ++i) {
    out.translation() += out.linear() * u.head<3>() * (dt / n);
    out.linear() = (out.linear() * exp_so3(u.tail<3>() * (dt / n))).eval();
  }
  return out;
}

}  // namespace

TEST(BearingTask, NullBasisAnnihilatedAndRankTwo) {
  std::mt19937 rng(1);
  for (int k = 0; k < 100; ++k) {
    const Vec3 s = random_unit(rng);
    const double d = std::uniform_real_distribution<double>(0.05, 2.0)(rng);
    const auto l = interaction_matrix(s, d);
    const auto n = bearing_null_basis(s, d);
    EXPECT_LT((l * n).cwiseAbs().maxCoeff(), 1e-12);
    Eigen::JacobiSVD<Eigen::Matrix<double, 3, 6>> svd(l);
    EXPECT_GT(svd.singularValues()[1], 1e-3);
    EXPECT_LT(svd.singularValues()[2], 1e-12);
    // n1..n4 are independent, so with the 2 task directions they span the whole twist space.
    Eigen::JacobiSVD<Eigen::Matrix<double, 6, 4>> svd_n(n);
    EXPECT_GT(svd_n.singularValues()[3], 1e-3);
  }
}

TEST(BearingTask, ClosedFormPseudoInverseMatchesNumeric) {
  std::mt19937 rng(2);
  for (int k = 0; k < 100; ++k) {
    const Vec3 s = random_unit(rng);
    const double d = std::uniform_real_distribution<double>(0.02, 3.0)(rng);
    const Eigen::Matrix<double, 3, 6> l = interaction_matrix(s, d);
    Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, 3, 6>> cod(l);
    cod.setThreshold(1e-9);
    const Eigen::Matrix<double, 6, 3> numeric = cod.pseudoInverse();
    EXPECT_LT((interaction_pseudo_inverse(s, d) - numeric).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(BearingTask, InteractionMatrixMatchesFiniteDifference) {
  // ṡ = L_s u for a tool-frame twist u, checked by moving the tool.
  std::mt19937 rng(3);
  const Vec3 obj(0.6, 0.1, 0.02);
  for (int k = 0; k < 30; ++k) {
    const Pose t = make_pose(exp_so3(random_unit(rng) * 0.7), obj + random_unit(rng) * 0.4);
    const Vec3 s = bearing(t, obj);
    const double d = (obj - t.translation()).norm();
    Twist u;
    u << random_unit(rng) * 0.1, random_unit(rng) * 0.3;
    const double h = 1e-6;
    const Vec3 sdot = (bearing(integrate(t, u, h), obj) - bearing(integrate(t, -u, h), obj)) / (2 * h);
    EXPECT_LT((sdot - interaction_matrix(s, d) * u).norm(), 1e-6);
  }
}

TEST(BearingTask, OperatorDirectionsDoNotDisturbTheBearing) {
  std::mt19937 rng(4);
  const Vec3 obj(0.5, -0.2, 0.0);
  for (int k = 0; k < 30; ++k) {
    const Pose t = make_pose(exp_so3(random_unit(rng)), obj + random_unit(rng) * 0.5);
    const Vec3 s0 = bearing(t, obj);
    const auto n = bearing_null_basis(s0, (obj - t.translation()).norm());
    for (int i = 0; i < 4; ++i) {
      // First order: moving by ε along n_i changes s by O(ε²).
      const double eps = 1e-4;
      const Vec3 ds = bearing(integrate(t, n.col(i), eps), obj) - s0;
      EXPECT_LT(ds.norm(), 50 * eps * eps) << "direction n" << i + 1;
    }
  }
}

TEST(ApproachAxisTask, DrivesBearingToApproachAxisFromRandomStarts) {
  std::mt19937 rng(5);
  ApproachAxisTask task(ApproachParams{1.5, 0.02, 0.1, 0.1});
  const Vec3 obj(0.55, 0.05, 0.015);
  for (int k = 0; k < 50; ++k) {
    TaskInput in;
    in.base_T_object = make_pose(Mat3::Identity(), obj);
    in.base_T_tool = make_pose(exp_so3(random_unit(rng) * 3.0), obj + random_unit(rng) * 0.4);
    TaskOutput out;
    task.evaluate(in, out);
    const double d0 = out.distance_m;
    const double theta0 = out.error;
    if (out.status != TaskStatus::kOk) continue;
    for (int i = 0; i < 3000; ++i) {  // 3 s at 1 kHz
      task.evaluate(in, out);
      in.base_T_tool = integrate(in.base_T_tool, out.primary, 1e-3);
    }
    task.evaluate(in, out);
    // ṡ = k L_s L_s⁺ (s_d − s) = k P_s s_d, so the angle obeys θ̇ = −k sin θ:
    // tan(θ/2) = tan(θ0/2)·e^(−k t).
    const double expected = 2.0 * std::atan(std::tan(theta0 / 2) * std::exp(-1.5 * 3.0));
    // Euler steps of 1 ms add a relative error of about k²·dt·t/2 = 3.4e-3.
    EXPECT_NEAR(out.error, expected, 5e-3 * expected + 1e-9) << "start " << k;
    // The primary task only turns the gripper and moves it over the sphere: d is kept.
    EXPECT_NEAR(out.distance_m, d0, 1e-3);
  }
}

TEST(ApproachAxisTask, OperatorDirectionsKeepTheBearingFromTheAimPoint) {
  // With the aim point r behind the TCP, the tool-frame basis still leaves s unchanged to
  // first order, and the primary twist still obeys eq. 2 for the bearing seen from F_V.
  std::mt19937 rng(8);
  const double r = 0.1;
  ApproachAxisTask task(ApproachParams{1.0, 0.02, 0.1, r});
  const Vec3 obj(0.5, -0.2, 0.0);
  auto bearing_v = [&](const Pose& t) {
    return Vec3((t.linear().transpose() * (obj - t.translation()) + r * Vec3::UnitZ()).normalized());
  };
  for (int k = 0; k < 30; ++k) {
    TaskInput in;
    in.base_T_object = make_pose(Mat3::Identity(), obj);
    in.base_T_tool = make_pose(exp_so3(random_unit(rng)), obj + random_unit(rng) * 0.3);
    TaskOutput out;
    task.evaluate(in, out);
    EXPECT_LT((out.s - bearing_v(in.base_T_tool)).norm(), 1e-12);
    for (int i = 0; i < 4; ++i) {
      const double eps = 1e-4;
      const Vec3 ds = bearing_v(integrate(in.base_T_tool, out.basis.col(i), eps)) - out.s;
      EXPECT_LT(ds.norm(), 100 * eps * eps) << "direction n" << i + 1;
    }
    const double h = 1e-6;
    const Vec3 sdot = (bearing_v(integrate(in.base_T_tool, out.primary, h)) -
                       bearing_v(integrate(in.base_T_tool, -out.primary, h))) / (2 * h);
    const Vec3 s_d = Vec3::UnitZ();
    EXPECT_LT((sdot - (s_d - out.s.dot(s_d) * out.s)).norm(), 1e-6);  // ṡ = k P_s s_d
  }
}

TEST(ApproachAxisTask, StaysRegularWithTheTcpAtTheObject) {
  ApproachAxisTask task(ApproachParams{1.0, 0.02, 0.1, 0.10});  // the aim point 10 cm behind the TCP
  TaskInput in;
  in.base_T_object = in.base_T_tool;
  TaskOutput out;
  task.evaluate(in, out);
  EXPECT_EQ(out.status, TaskStatus::kOk);
  EXPECT_NEAR(out.distance_m, task.params().aim_offset_m, 1e-12);
  EXPECT_LT(out.basis.cwiseAbs().maxCoeff(), 1.0 / task.params().aim_offset_m + 1.0);
}

// The paper's eq. 1 at F_G: within d_min of the object the bearing is not regulated and the
// operator's directions are those of the regulated state (s = Z_G) at d_min, wherever the
// object is inside that ball: they do not spin with the ill-defined bearing.
TEST(ApproachAxisTask, InsideTheGuardTheDirectionsDoNotTurnWithTheBearing) {
  ApproachAxisTask task(ApproachParams{1.0, 0.02, 0.1, 0.0});  // aim_offset_m 0, d_min_m 0.02
  TaskInput in;
  TaskOutput regulated;
  in.base_T_object = make_pose(Mat3::Identity(), Vec3(0, 0, task.params().d_min_m));  // on Z_G at d_min
  task.evaluate(in, regulated);
  ASSERT_EQ(regulated.status, TaskStatus::kOk);
  for (const Vec3& p : {Vec3(0.01, 0.0, 0.005), Vec3(-0.004, 0.012, -0.01), Vec3(0.0, 0.0, -0.015)}) {
    in.base_T_object = make_pose(Mat3::Identity(), p);
    TaskOutput out;
    task.evaluate(in, out);
    EXPECT_EQ(out.status, TaskStatus::kNearObject) << p.transpose();
    EXPECT_EQ(out.primary.norm(), 0.0);
    EXPECT_LT((out.basis - regulated.basis).cwiseAbs().maxCoeff(), 1e-12) << p.transpose();
  }
}

TEST(ApproachAxisTask, DegenerateGeometryGivesFiniteOutput) {
  ApproachAxisTask task(ApproachParams{1.0, 0.02, 0.1, 0.0});  // eqs. 1-5 exactly at F_G
  TaskInput in;
  TaskOutput out;
  in.base_T_object = in.base_T_tool;  // d = 0
  task.evaluate(in, out);
  EXPECT_EQ(out.status, TaskStatus::kNearObject);
  EXPECT_TRUE(out.primary.allFinite());
  EXPECT_TRUE(out.basis.allFinite());
  EXPECT_EQ(out.primary.norm(), 0.0);
  // Object straight behind the gripper: escapes instead of stalling.
  in.base_T_object = make_pose(Mat3::Identity(), Vec3(0, 0, -0.3));
  task.evaluate(in, out);
  EXPECT_EQ(out.status, TaskStatus::kAntipodal);
  EXPECT_GT(out.primary.norm(), 0.1);
  EXPECT_TRUE(out.basis.allFinite());
}

TEST(ApproachAxisRollTask, AlignsFingersAcrossTheObject) {
  ApproachAxisRollTask task(ApproachParams{1.5, 0.02, 0.1}, 2.0);
  TaskInput in;
  in.base_T_object = make_pose(Eigen::AngleAxisd(0.6, Vec3::UnitZ()).toRotationMatrix(), Vec3(0.5, 0, 0));
  in.base_T_tool = make_pose(Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix() *
                                 Eigen::AngleAxisd(0.2, Vec3::UnitY()).toRotationMatrix(),
                             Vec3(0.45, 0.05, 0.35));
  TaskOutput out;
  for (int i = 0; i < 8000; ++i) {
    task.evaluate(in, out);
    in.base_T_tool = integrate(in.base_T_tool, out.primary, 1e-3);
  }
  task.evaluate(in, out);
  EXPECT_EQ(out.basis.cols(), 3);
  EXPECT_LT(out.error, 1e-3);
  const Vec3 x_g = in.base_T_tool.linear().col(0), y_o = in.base_T_object.linear().col(1);
  const Vec3 s_b = in.base_T_tool.linear().col(2);
  const Vec3 y_proj = (y_o - y_o.dot(s_b) * s_b).normalized();
  EXPECT_GT(std::abs(x_g.dot(y_proj)), 1.0 - 1e-6);
}

TEST(TeleopTask, BasisIsIdentityOrBaseAxes) {
  TaskInput in;
  in.base_T_tool = make_pose(exp_so3(Vec3(0.3, -0.4, 1.0)), Vec3(0.4, 0.1, 0.3));
  TaskOutput out;
  TeleopTask(TeleopTask::CommandFrame::kTool).evaluate(in, out);
  EXPECT_TRUE(out.basis.isApprox(Mat6::Identity()));
  EXPECT_EQ(out.primary.norm(), 0.0);
  TeleopTask(TeleopTask::CommandFrame::kBase).evaluate(in, out);
  // A unit base-x command moves the tool along base x.
  const Twist u = out.basis.col(0);
  EXPECT_TRUE((in.base_T_tool.linear() * u.head<3>()).isApprox(Vec3::UnitX()));
}

// want_error = false skips the error (left NaN) and nothing else: every other output of every
// task is the same bit for bit, approaching (every status) and holding. With it true the
// error is a finite angle, and for the bearing tasks at least the angle between s and Z_G.
TEST(PrimaryTasks, SkippingTheErrorLeavesEveryOtherOutputBitForBit) {
  const ApproachParams aim{1.0, 0.02, 0.10, 0.10};  // autonomous_grasp needs an aim offset
  const TaskKind kinds[] = {TaskKind::kTeleop, TaskKind::kApproachAxis, TaskKind::kApproachAxisRoll,
                            TaskKind::kApproachLine, TaskKind::kAutonomousGrasp};
  auto same_bits = [](const auto& a, const auto& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
  };
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0, statuses[3] = {};  // bearing tasks approaching: kOk, kNearObject, kAntipodal
  for (const TaskKind kind : kinds) {
    for (const bool hold : {false, true}) {
      const auto with = make_task(kind, aim, 1.0, AutonomyParams{});
      const auto without = make_task(kind, aim, 1.0, AutonomyParams{});
      with->set_hold(hold);
      without->set_hold(hold);
      for (int trial = 0; trial < 200; ++trial) {
        TaskInput in;
        in.base_T_tool = make_pose(exp_so3(Vec3(u(rng), u(rng), u(rng)) * 3.0), Vec3(u(rng), u(rng), u(rng)) * 0.5);
        // Objects anywhere around the gripper, and some within d_min of the aim point F_V (0.10
        // behind the TCP on Z_G) or straight behind it, for the near-object and antipodal statuses.
        Vec3 tool_p_object = Vec3(u(rng), u(rng), u(rng)) * 0.4;
        if (trial % 10 == 0) tool_p_object = Vec3(0.0, 0.0, -0.10) + Vec3(u(rng), u(rng), u(rng)) * 0.005;
        if (trial % 10 == 1) tool_p_object = Vec3(0.0, 0.0, -0.5);
        in.base_T_object = make_pose(exp_so3(Vec3(u(rng), u(rng), u(rng)) * 3.0), in.base_T_tool * tool_p_object);
        TaskOutput a, b;
        with->evaluate(in, a);
        in.want_error = false;
        without->evaluate(in, b);
        ASSERT_TRUE(std::isfinite(a.error)) << task_name(kind);
        EXPECT_GE(a.error, 0.0);
        if (kind != TaskKind::kAutonomousGrasp || !hold) {
          EXPECT_GE(a.error, std::atan2(a.s.cross(Vec3::UnitZ()).norm(), a.s.dot(Vec3::UnitZ())) * (1 - 1e-12))
              << task_name(kind);
        }
        EXPECT_TRUE(std::isnan(b.error)) << task_name(kind);
        EXPECT_TRUE(same_bits(a.primary, b.primary)) << task_name(kind) << " hold " << hold;
        EXPECT_TRUE(same_bits(a.basis, b.basis)) << task_name(kind) << " hold " << hold;
        EXPECT_TRUE(same_bits(a.s, b.s)) << task_name(kind);
        EXPECT_EQ(std::memcmp(&a.distance_m, &b.distance_m, sizeof(double)), 0);
        EXPECT_EQ(a.status, b.status);
        if (kind != TaskKind::kTeleop && !hold) ++statuses[static_cast<int>(a.status)];
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 5 * 2 * 200);
  for (int st = 0; st < 3; ++st) EXPECT_GT(statuses[st], 0) << "status " << st << " never reached";
}
