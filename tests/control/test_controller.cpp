#include <gtest/gtest.h>

#include "nudge/control/condition.hpp"
#include "nudge/control/master_dynamics.hpp"
#include "nudge/math/lie.hpp"
#include "nudge/model/robots.hpp"
#include "test_robot.hpp"

inline constexpr int kViperDof = 6;  // the 6-joint Viper S850 these tests drive

using namespace nudge;
using namespace nudge::control;

namespace {

using nudge::test::tool_transform;

JointVec ready_q() {
  JointVec q = JointVec::Zero();
  q << 0.2, -1.2, 2.6, 0.3, 1.0, -0.4, 0.0;
  return q;
}

// Places the object ahead of the tool, off its approach axis by `off_axis_rad`.
Pose object_near(const model::Model& m, const JointVec& q, double dist, double off_axis_rad) {
  model::Data d;
  model::forward_kinematics(m, q, d);
  const Vec3 dir_tool = Eigen::AngleAxisd(off_axis_rad, Vec3(1, 1, 0).normalized()) * Vec3::UnitZ();
  return make_pose(Mat3::Identity(), d.base_T_tool * (dir_tool * dist));
}

// Joint motion that moves the tool by exactly exp(eps·u) (body twist), by Newton iterations on
// forward kinematics only.
JointVec move_tool(const model::Model& m, const JointVec& q0, const Twist& u, double eps) {
  model::Data d;
  model::forward_kinematics(m, q0, d);
  const Pose target = make_pose(d.base_T_tool.linear() * exp_so3(u.tail<3>() * eps),
                                d.base_T_tool.translation() + d.base_T_tool.linear() * u.head<3>() * eps);
  JointVec q = q0;
  for (int it = 0; it < 20; ++it) {
    model::forward_kinematics(m, q, d);
    Twist err;
    err.head<3>() = target.translation() - d.base_T_tool.translation();
    err.tail<3>() = log_so3(target.linear() * d.base_T_tool.linear().transpose());
    Jacobian j;
    model::jacobian_base(m, d, model::Frame::kTool, j);
    q += j.fullPivLu().solve(err);
  }
  return q;
}

ControlInput input_at(const JointVec& q, const Pose& obj) {
  ControlInput in;
  in.q = q;
  in.base_T_object = obj;
  return in;
}

}  // namespace

TEST(Controller, SharedControlOrientsGripperToObject) {
  const model::Model m = model::viper850(tool_transform());
  const ControlSettings s = default_control_settings();
  Controller c = make_controller(m, s, parse_condition("S+PV"));
  JointVec q = ready_q();
  const Pose obj = object_near(m, q, 0.35, 0.5);
  ControlOutput out;
  for (int i = 0; i < 8000; ++i) {
    c.step(input_at(q, obj), out);
    q += out.qd_command * 1e-3;
  }
  EXPECT_LT(out.task.error, 1e-3);
  EXPECT_LT(out.qd_command.norm(), 1e-3);
  EXPECT_TRUE(model::within_limits(m, q));
}

TEST(Controller, CuesMatchFiniteDifferenceOfCostAlongEachDirection) {
  const model::Model m = model::viper850(tool_transform());
  ControlSettings s = default_control_settings();
  for (const char* label : {"S+PV", "T+VV"}) {
    Controller c = make_controller(m, s, parse_condition(label));
    JointVec q = ready_q();
    q[4] = 1.95;   // wrist inside its cue band (limit 2.094, band 0.35)
    q[2] = 4.25;   // elbow too (limit 4.468)
    ControlOutput out;
    c.step(input_at(q, object_near(m, q, 0.3, 0.2)), out);
    ASSERT_GT(out.cost, 0.0);
    for (int i = 0; i < out.task.basis.cols(); ++i) {
      const double h = 1e-5;
      const Twist n = out.task.basis.col(i);
      const double dh = (c.cost().value(move_tool(m, q, n, h)) - c.cost().value(move_tool(m, q, n, -h))) / (2 * h);
      // f_i = −dH/dλ_i: the cue pushes away from the limit with the rate H grows.
      EXPECT_NEAR(out.cues[i], -dh, 1e-5 * std::max(1.0, std::abs(dh))) << label << " direction " << i;
    }
  }
}

TEST(Controller, NoCueOutsideThreshold) {
  const model::Model m = model::viper850(tool_transform());
  Controller c = make_controller(m, default_control_settings(), parse_condition("S+VV"));
  ControlOutput out;
  c.step(input_at(ready_q(), object_near(m, ready_q(), 0.3, 0.2)), out);
  EXPECT_EQ(out.cost, 0.0);
  EXPECT_EQ(out.cues.norm(), 0.0);
}

TEST(Controller, PositionVelocityWithoutHandForceStopsTheSlave) {
  const model::Model m = model::viper850(tool_transform());
  const ControlSettings s = default_control_settings();
  Controller c = make_controller(m, s, parse_condition("S+PV"));
  MasterDynamics dev;
  MasterState start;
  start.x << 0.06, 0.03, -0.02, 0.2, 0.0, 0.0;
  dev.reset(start);
  JointVec q = ready_q();
  const Pose obj = object_near(m, q, 0.4, 0.0);
  ControlOutput out;
  double peak_speed = 0.0;
  for (int i = 0; i < 6000; ++i) {
    ControlInput in = input_at(q, obj);
    in.master = dev.state();
    c.step(in, out);
    q += out.qd_command * 1e-3;
    dev.step(out.master_wrench, Wrench::Zero(), 1e-3);
    peak_speed = std::max(peak_speed, out.qd_command.norm());
  }
  EXPECT_GT(peak_speed, 0.05);  // it did move while the handle was displaced
  EXPECT_LT(dev.state().x.norm(), 1e-3);
  EXPECT_LT(out.qd_command.norm(), 1e-3);
}

TEST(Controller, VelocityVelocityClutchHoldsTheSlave) {
  const model::Model m = model::viper850(tool_transform());
  Controller c = make_controller(m, default_control_settings(), parse_condition("T+VV"));
  JointVec q = ready_q();
  const Pose obj = object_near(m, q, 0.4, 0.0);
  ControlOutput out;
  ControlInput in = input_at(q, obj);
  in.master.xd << 0.2, 0.1, 0.0, 0.0, 0.3, 0.0;
  for (int i = 0; i < 500; ++i) c.step(in, out);
  EXPECT_GT(out.qd_command.norm(), 0.1);
  in.master.clutch = true;
  for (int i = 0; i < 2000; ++i) c.step(in, out);
  EXPECT_EQ(out.qd_command.norm(), 0.0);
  EXPECT_EQ(out.lambda.norm(), 0.0);
}

// S+VV: the clutch also pauses the autonomy, so the slave holds still (decelerating within
// the guard's limits) while the handle is repositioned, and the approach resumes on release.
TEST(Controller, SharedVelocityVelocityClutchHoldsTheSlave) {
  const model::Model m = model::viper850(tool_transform());
  const ControlSettings s = default_control_settings();
  Controller c = make_controller(m, s, parse_condition("S+VV"));
  JointVec q = ready_q();
  const Pose obj = object_near(m, q, 0.4, 0.5);  // well off the approach axis: the autonomy acts
  ControlInput in = input_at(q, obj);
  in.master.xd << 0.05, 0.0, 0.03, 0.2, 0.0, 0.0;
  ControlOutput out;
  for (int i = 0; i < 300; ++i) {
    in.q = q;
    c.step(in, out);
    q += out.qd_command * 1e-3;
  }
  ASSERT_GT(out.primary_twist.norm(), 0.05);
  ASSERT_GT(out.qd_command.norm(), 0.1);
  in.master.clutch = true;
  in.master.xd << -0.2, 0.1, -0.1, -0.5, 0.0, 0.0;  // the handle is being repositioned
  JointVec prev = out.qd_command;
  int ticks_to_rest = -1;
  model::Data d;
  model::forward_kinematics(m, q, d);
  const Vec3 tcp_at_clutch = d.base_T_tool.translation();
  JointVec q_at_rest = q;
  for (int i = 0; i < 2000; ++i) {
    in.q = q;
    c.step(in, out);
    EXPECT_EQ(out.lambda.norm(), 0.0);
    EXPECT_EQ(out.primary_twist.norm(), 0.0);
    for (int j = 0; j < kViperDof; ++j)
      ASSERT_LE(std::abs(out.qd_command[j] - prev[j]), m.qdd_max[j] * 1e-3 + 1e-12) << "tick " << i;
    prev = out.qd_command;
    q += out.qd_command * 1e-3;
    if (ticks_to_rest < 0 && out.qd_command.norm() == 0.0) {
      ticks_to_rest = i + 1;
      q_at_rest = q;
    }
  }
  // At rest within the time the acceleration limit needs (all joints together), and still.
  ASSERT_GT(ticks_to_rest, 0);
  EXPECT_LE(ticks_to_rest, 400);
  EXPECT_EQ(q, q_at_rest);
  model::forward_kinematics(m, q, d);
  EXPECT_LT((d.base_T_tool.translation() - tcp_at_clutch).norm(), 0.02);  // only the braking distance
  // Released with the handle still: the autonomy takes over again.
  in.master.clutch = false;
  in.master.xd.setZero();
  for (int i = 0; i < 200; ++i) {
    in.q = q;
    c.step(in, out);
    q += out.qd_command * 1e-3;
  }
  EXPECT_GT(out.primary_twist.norm(), 0.01);
  EXPECT_GT(out.qd_command.norm(), 0.01);
}

TEST(Controller, TeleopPushIntoJointLimitFeelsOpposingCueAndNeverPasses) {
  const model::Model m = model::viper850(tool_transform());
  const ControlSettings s = default_control_settings();
  Controller c = make_controller(m, s, parse_condition("T+PV"));
  JointVec q = ready_q();
  q[4] = 1.6;  // wrist just outside its cue band
  const Pose obj = object_near(m, q, 0.4, 0.0);
  // The master axis (tool-frame twist component) that drives q5 up the most.
  model::Data d;
  model::forward_kinematics(m, q, d);
  Jacobian j;
  model::jacobian_local(m, d, model::Frame::kTool, j);
  const Twist u5 = j.col(4);
  int axis = 3;
  for (int a = 3; a < 6; ++a)
    if (std::abs(u5[a]) > std::abs(u5[axis])) axis = a;
  const double push = u5[axis] > 0 ? 0.4 : -0.4;

  ControlInput in = input_at(q, obj);
  ControlOutput out;
  bool cue_opposed = false;
  double q5_peak = q[4];
  for (int i = 0; i < 10000; ++i) {
    in.q = q;
    in.master.x.setZero();
    in.master.x[axis] = push;
    c.step(in, out);
    q += out.qd_command * 1e-3;
    q5_peak = std::max(q5_peak, q[4]);
    if (out.cost > 0.0 && out.cues[axis] * push < 0.0) cue_opposed = true;
    ASSERT_TRUE(model::within_limits(m, q)) << "step " << i << " q " << q.transpose();
  }
  EXPECT_GT(q5_peak, m.q_max[4] - s.common.cost.q_threshold_rad);  // it did enter the band
  EXPECT_TRUE(cue_opposed);
}

TEST(Controller, DegenerateInputsGiveFiniteBoundedOutput) {
  const model::Model m = model::viper850(tool_transform());
  const ControlSettings s = default_control_settings();
  for (const Condition& cond : kPaperConditions) {
    Controller c = make_controller(m, s, cond);
    ControlOutput out;
    // Singular pose (wrist and q = 0), object at the gripper (d = 0).
    model::Data d;
    model::forward_kinematics(m, JointVec::Zero(), d);
    ControlInput in = input_at(JointVec::Zero(), d.base_T_tool);
    in.master.x << 0.1, 0.1, 0.1, 0.5, 0.5, 0.5;
    in.master.xd = in.master.x;
    for (int i = 0; i < 100; ++i) {
      EXPECT_FALSE(is_stop(c.step(in, out)));
      ASSERT_TRUE(out.qd_command.allFinite());
      ASSERT_TRUE(out.master_wrench.allFinite());
      ASSERT_TRUE((out.qd_command.array().abs() <= m.qd_max.array() * s.common.velocity_scale + 1e-12).all());
    }
    // NaN and Inf inputs: stop safely.
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    in.master.x[0] = nan;
    EXPECT_EQ(c.step(in, out), StepResult::kErrorInvalidInput);
    EXPECT_TRUE(out.qd_command.allFinite());
    EXPECT_EQ(out.master_wrench.norm(), 0.0);
    in.master.x[0] = 0;
    in.q[2] = inf;
    EXPECT_EQ(c.step(in, out), StepResult::kErrorInvalidInput);
    EXPECT_TRUE(out.qd_command.allFinite());
    in.q[2] = 0;
    in.base_T_object.translation().x() = nan;
    EXPECT_EQ(c.step(in, out), StepResult::kErrorInvalidInput);
    // The command decays to rest at the acceleration limit.
    for (int i = 0; i < 2000; ++i) c.step(in, out);
    EXPECT_EQ(out.qd_command.norm(), 0.0);
  }
}

// A stop request (lost link) overrides the law: rest within stop_time_s, no cue, and the
// arm speeds up again only under the acceleration limit once the request ends.
TEST(Controller, StopRequestReachesRestWithinStopTime) {
  const model::Model m = model::viper850(tool_transform());
  ControlSettings s = default_control_settings();
  s.common.stop_time_s = 0.004;
  Controller c = make_controller(m, s, kPaperConditions[3]);  // T+VV: master ẋ drives the arm
  ControlOutput out;
  JointVec q = JointVec::Zero();
  q << 0.1, -0.6, 1.9, 0.2, 0.8, 0.3, 0.0;
  model::Data d;
  model::forward_kinematics(m, q, d);
  ControlInput in = input_at(q, d.base_T_tool * Pose(Eigen::Translation3d(0, 0, 0.3)));
  in.master.xd << 0.2, -0.1, 0.15, 0.3, 0.0, -0.2;
  for (int i = 0; i < 500; ++i) c.step(in, out);
  ASSERT_GT(out.qd_command.cwiseAbs().maxCoeff(), 0.05);
  in.stop = true;
  int ticks = 0;
  while (out.qd_command.cwiseAbs().maxCoeff() > 0.0 && ticks < 100) {
    EXPECT_EQ(c.step(in, out), StepResult::kStopped);
    EXPECT_EQ(out.master_wrench.norm(), 0.0);
    EXPECT_TRUE(out.guard_flags & kGuardStopping);
    ++ticks;
  }
  EXPECT_EQ(ticks, 4);
  in.stop = false;
  c.step(in, out);
  EXPECT_TRUE(((out.qd_command.array().abs()) <= m.qdd_max.array() * 1e-3 + 1e-12).all());
}

TEST(ControlSettings, ErrorsNameTheKey) {
  auto load = [](const std::string& yaml) {
    config::Reader r = config::Reader::from_string(yaml);
    config::Reader sec = r.section("control");
    return read_control_settings(sec);
  };
  EXPECT_NO_THROW(load("control:\n  approach:\n    k_gain: 2.0\n"));
  auto expect_error = [&](const std::string& yaml, const std::string& needle) {
    try {
      load(yaml);
      ADD_FAILURE() << "no error for: " << yaml;
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("control:\n  aproach:\n    k_gain: 2.0\n", "control.aproach");
  expect_error("control:\n  approach:\n    k_gain: -1\n", "control.approach.k_gain");
  expect_error("control:\n  damping:\n    mu_arm_max_m: 1e300\n", "control.damping.mu_arm_max_m");
  expect_error("control:\n  coupling:\n    shared_pv:\n      k_lambda: [1, 2, 3]\n", "control.coupling.shared_pv.k_lambda");
  expect_error("control:\n  coupling:\n    teleop_vv:\n      b_damping: [1, 2, -3, 1, 1, 1]\n", "b_damping[2]");
  expect_error("control:\n  shared_axes:\n    axis: [0, 0, 1, 2]\n", "control.shared_axes.axis");
  expect_error("control:\n  velocity_scale: abc\n", "control.velocity_scale");
  expect_error("control:\n  shared_task: magic\n", "control.shared_task");
  const ControlSettings roll = load("control:\n  shared_task: approach_axis_roll\n");
  const model::Model m = model::viper850(tool_transform());
  Controller c = make_controller(m, roll, parse_condition("S+VV"));
  EXPECT_EQ(c.task().operator_dof(), 3);
}

namespace {
// A cost rising as joint 2 goes up: its gradient must show in the cues like ∇H's does.
class LinearCost final : public CostTerm {
 public:
  double evaluate(const JointVec& q, JointVec& g) const noexcept override {
    g.setZero();
    g[1] = 3.0;
    return 3.0 * q[1];
  }
};
class BrokenCost final : public CostTerm {
 public:
  double evaluate(const JointVec&, JointVec& g) const noexcept override {
    g.setConstant(std::numeric_limits<double>::quiet_NaN());
    return 1.0;
  }
};
}  // namespace

TEST(Controller, ExtraCostTermJoinsTheCues) {
  const model::Model m = model::viper850(tool_transform());
  Controller c = make_controller(m, default_control_settings(), parse_condition("S+PV"));
  const JointVec q = ready_q();
  ControlInput in = input_at(q, object_near(m, q, 0.3, 0.2));
  LinearCost lin;
  in.extra_cost = &lin;
  ControlOutput out;
  c.step(in, out);
  EXPECT_NEAR(out.cost, 3.0 * q[1], 1e-12);
  for (int i = 0; i < out.task.basis.cols(); ++i) {
    const double h = 1e-5;
    const Twist n = out.task.basis.col(i);
    const double dh = 3.0 * (move_tool(m, q, n, h)[1] - move_tool(m, q, n, -h)[1]) / (2 * h);
    EXPECT_NEAR(out.cues[i], -dh, 1e-5 * std::max(1.0, std::abs(dh)));
  }
  BrokenCost broken;
  in.extra_cost = &broken;
  c.step(in, out);
  EXPECT_TRUE(out.cues.allFinite());
  EXPECT_EQ(out.cost, 0.0);
}

// ControlInput::kinematics: a caller that has the forward kinematics at exactly q (the
// kinematic slave while it carries the block) hands them over, and the tick gives the same
// bits as when it computes them itself, in every condition and over a moving trajectory
// (with ticks at rest, where the controller's own cache takes over).
TEST(Controller, HandedOverKinematicsGiveTheSameBits) {
  const model::Model m = model::viper850(tool_transform());
  for (const Condition& cond : kPaperConditions) {
    Controller own = make_controller(m, default_control_settings(), cond);
    Controller handed = make_controller(m, default_control_settings(), cond);
    JointVec q = ready_q();
    const Pose obj = object_near(m, q, 0.4, 0.2);
    ControlInput in = input_at(q, obj);
    in.master.x << 0.01, -0.02, 0.0, 0.0, 0.05, 0.0;
    in.master.xd << 0.05, 0.02, 0.0, 0.1, 0.0, 0.0;
    ControlOutput out_own, out_handed;
    model::Data fk;
    for (int tick = 0; tick < 400; ++tick) {
      in.q = q;
      in.kinematics = nullptr;
      const StepResult r_own = own.step(in, out_own);
      model::forward_kinematics(m, q, fk);
      in.kinematics = &fk;
      const StepResult r_handed = handed.step(in, out_handed);
      ASSERT_EQ(r_own, r_handed) << to_string(cond) << " tick " << tick;
      ASSERT_EQ(out_own.qd_command, out_handed.qd_command) << to_string(cond) << " tick " << tick;
      ASSERT_EQ(out_own.master_wrench, out_handed.master_wrench) << to_string(cond) << " tick " << tick;
      ASSERT_EQ(out_own.cues, out_handed.cues) << to_string(cond) << " tick " << tick;
      ASSERT_EQ(out_own.base_T_tool.matrix(), out_handed.base_T_tool.matrix()) << to_string(cond) << " tick " << tick;
      if (tick % 50 >= 40) continue;  // ten ticks at rest in every fifty
      q += out_own.qd_command * 1e-3;
    }
    EXPECT_GT((q - ready_q()).norm(), 1e-3) << to_string(cond) << ": the arm moved";
    // And the handed-over data are what the tick uses (the caller's promise is not checked
    // on the 1 kHz path): kinematics of another q give another gripper pose.
    in.q = q;
    in.q.head<kViperDof>().array() += 0.01;
    model::forward_kinematics(m, q, fk);
    in.kinematics = &fk;
    EXPECT_FALSE(is_error(handed.step(in, out_handed)));
    EXPECT_EQ(out_handed.base_T_tool.matrix(), fk.base_T_tool.matrix());
    in.kinematics = nullptr;
    own.step(in, out_own);
    EXPECT_NE(out_own.base_T_tool.matrix(), fk.base_T_tool.matrix());
  }
}
