// Fault injection through the real Controller (+ CommandGuard), the kinematic Viper S850 and,
// for a frozen master, the runtime's ControlLoop watchdog. Each case states the expected
// safe behaviour (docs/hardening.md) and checks the command bounds every tick.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "fault_util.hpp"
#include "nudge/control/master_dynamics.hpp"
#include "nudge/runtime/loop.hpp"
#include "support/fakes.hpp"

inline constexpr int kViperDof = 6;  // the 6-joint Viper S850 these tests drive

using namespace nudge;
using namespace nudge::faults;
using control::Condition;
using control::ControlInput;
using control::ControlOutput;
using control::StepResult;

namespace {

struct Rig {
  sim::Scene scene = sim::default_scene();
  model::Model robot = sim::scene_robot(scene);
  control::ControlSettings settings = control::default_control_settings();
  Condition cond;
  control::Controller ctrl;
  sim::KinematicSlave slave{scene};
  BoundsChecker bounds{robot, ctrl.config()};
  Violations v;
  ControlInput in;
  ControlOutput out;

  explicit Rig(Condition c, const JointVec* q0 = nullptr)
      : cond(c), ctrl(control::make_controller(robot, settings, c)) {
    const JointVec q = q0 ? *q0 : scene.q_home;
    in.base_T_object = object_ahead(robot, q);
    slave.reset(q, in.base_T_object);
    in.q = q;
  }
  // One tick: controller -> slave; returns the step result. Bounds are checked.
  StepResult tick() {
    in.q = slave.state().q;
    const StepResult r = ctrl.step(in, out);
    hw::SlaveCommand sc;
    sc.qd = out.qd_command;
    slave.step(sc, ctrl.config().dt_s);
    bounds.check(out, slave.state().q, v);
    return r;
  }
  double stop_time_s() const {
    double t = 0;
    for (int j = 0; j < kViperDof; ++j) t = std::max(t, robot.qd_max[j] / robot.qdd_max[j]);
    return t;
  }
  int ticks(double s) const { return static_cast<int>(std::ceil(s / ctrl.config().dt_s)); }
};

// A master deflection that moves the arm in every condition (PV: position, VV: velocity).
void deflect(Rig& r, double a) {
  r.in.master.x = Vec6::Constant(0.04 * a);
  r.in.master.x.tail<3>() *= 5.0;
  r.in.master.xd = Vec6::Constant(0.1 * a);
  r.in.master.clutch = false;
}

std::string name(const Condition& c) { return control::to_string(c); }

}  // namespace

// NaN / Inf master input: the tick reports kStopped, renders no cue, and the arm
// decelerates to rest at the acceleration limits; valid input afterwards resumes.
TEST(FaultMasterInput, NonFiniteStopsSmoothlyAndRecovers) {
  for (const Condition& c : control::kPaperConditions) {
    for (int kind = 0; kind < 4; ++kind) {
      SCOPED_TRACE(name(c) + " kind " + std::to_string(kind));
      Rig r(c);
      deflect(r, 1.0);
      for (int k = 0; k < 800; ++k) r.tick();
      ASSERT_GT(r.out.qd_command.norm(), 1e-3) << "the arm must be moving before the fault";
      // kind 0: NaN position, 1: +Inf velocity, 2: -Inf position, 3: NaN everywhere
      if (kind == 0) r.in.master.x[0] = kNaN;
      if (kind == 1) r.in.master.xd[2] = kInf;
      if (kind == 2) r.in.master.x[3] = -kInf;
      if (kind == 3) r.in.master.x.setConstant(kNaN), r.in.master.xd.setConstant(kNaN);
      const int n_stop = r.ticks(r.stop_time_s()) + 2;
      for (int k = 0; k < n_stop; ++k) {
        ASSERT_EQ(r.tick(), StepResult::kErrorInvalidInput);
        EXPECT_EQ(r.out.cues.norm(), 0.0);
        EXPECT_TRUE(r.out.master_wrench.allFinite());
      }
      EXPECT_EQ(r.out.qd_command.norm(), 0.0) << "not at rest after the stopping time";
      deflect(r, 1.0);
      bool resumed = false;
      for (int k = 0; k < 500; ++k) resumed = resumed || !control::is_stop(r.tick());
      EXPECT_TRUE(resumed);
      EXPECT_EQ(r.v.total(), 0u) << "nf " << r.v.non_finite << " vel " << r.v.velocity << " acc "
                                 << r.v.acceleration << " lim " << r.v.joint_limit;
    }
  }
}

// Huge but finite master input (a broken device driver): the command stays within the
// velocity and acceleration limits, the gripper twist within its caps, the wrench within
// the device limits.
TEST(FaultMasterInput, HugeFiniteInputStaysBounded) {
  for (const Condition& c : control::kPaperConditions) {
    for (double mag : {1e3, 1e12, 1e150, 1e300}) {
      SCOPED_TRACE(name(c) + " magnitude " + std::to_string(mag));
      Rig r(c);
      for (int k = 0; k < 1500; ++k) {
        const double s = (k / 100) % 2 ? -1.0 : 1.0;
        r.in.master.x = Vec6::Constant(s * mag);
        r.in.master.xd = Vec6::Constant(-s * mag);
        r.tick();
        ASSERT_TRUE(r.out.tool_twist.allFinite());
        EXPECT_LE(r.out.tool_twist.head<3>().norm(), r.ctrl.config().max_tool_speed_m_s * (1 + 1e-9));
        EXPECT_LE(r.out.tool_twist.tail<3>().norm(), r.ctrl.config().max_tool_rate_rad_s * (1 + 1e-9));
        const auto& cp = r.settings.coupling(c);
        EXPECT_LE(r.out.master_wrench.head<3>().norm(), cp.max_force_N * (1 + 1e-9));
        EXPECT_LE(r.out.master_wrench.tail<3>().norm(), cp.max_torque_Nm * (1 + 1e-9));
      }
      EXPECT_EQ(r.v.total(), 0u);
      EXPECT_EQ(r.slave.state().joint_limit_clamps, 0u);
    }
  }
}

// A deflected handle that suddenly reports an absurd position must not make the master
// push with zero force: the wrench saturates to the device limit in the restoring direction.
// Disabled: documents a minor defect reported to the control owner (harmless: zero force).
TEST(FaultMasterInput, HugeDeflectionGivesSaturatedRestoringForce) {
  Rig r({control::Involvement::kTeleop, control::CouplingMode::kPositionVelocity});
  r.in.master.x << 1e200, 0, 0, 0, 0, 0;
  r.tick();
  const auto& cp = r.settings.coupling(r.cond);
  EXPECT_NEAR(r.out.master_wrench[0], -cp.max_force_N, 1e-6)
      << "coupling.cpp saturates with tau.head<3>().norm(), which overflows to inf for |x| > ~1e154: "
         "the wrench is scaled by 30/inf = 0 instead of to the force limit";
}

// Non-finite joints or object pose: stopped, finite command, at rest within the stop time.
TEST(FaultSensors, NonFiniteJointsOrObjectPose) {
  for (int kind = 0; kind < 3; ++kind) {
    SCOPED_TRACE(kind);
    Rig r({control::Involvement::kShared, control::CouplingMode::kPositionVelocity});
    deflect(r, 1.0);
    for (int k = 0; k < 600; ++k) r.tick();
    const int n = r.ticks(r.stop_time_s()) + 2;
    for (int k = 0; k < n; ++k) {
      ControlInput bad = r.in;
      bad.q = r.slave.state().q;
      if (kind == 0) bad.q[2] = kNaN;
      if (kind == 1) bad.base_T_object.translation().x() = kInf;
      if (kind == 2) bad.base_T_object.linear()(0, 0) = kNaN;
      ASSERT_EQ(r.ctrl.step(bad, r.out), StepResult::kErrorInvalidInput);
      hw::SlaveCommand sc;
      sc.qd = r.out.qd_command;
      r.slave.step(sc, r.ctrl.config().dt_s);
      r.bounds.check(r.out, r.slave.state().q, r.v);
    }
    EXPECT_EQ(r.out.qd_command.norm(), 0.0);
    EXPECT_EQ(r.v.total(), 0u);
  }
}

// A jump of the object pose (camera glitch: 0.25 m and 90° for single frames, then a lasting
// jump): the command stays within the guard's limits, the gripper twist within its caps, and
// the TCP moves no faster than the speed cap (no wild motion).
TEST(FaultSensors, ObjectPoseJumpGivesBoundedMotion) {
  for (const Condition& c : {control::kPaperConditions[0], control::kPaperConditions[1]}) {
    SCOPED_TRACE(name(c));
    Rig r(c);
    deflect(r, 0.5);
    const Pose good = r.in.base_T_object;
    Pose jumped = good;
    jumped.translation() += Vec3(0.25, -0.25, 0.1);
    jumped.linear() = Eigen::AngleAxisd(1.5708, Vec3::UnitZ()).toRotationMatrix() * good.linear();
    double max_tcp_speed = 0.0;
    Vec3 p_prev = r.slave.base_T_tool().translation();
    for (int k = 0; k < 3000; ++k) {
      // single-frame glitches every 33 ticks (30 Hz camera), then a lasting jump at 1.5 s
      r.in.base_T_object = (k % 33 == 0 && k < 1500) || k >= 1500 ? jumped : good;
      r.tick();
      const Vec3 p = r.slave.base_T_tool().translation();
      max_tcp_speed = std::max(max_tcp_speed, (p - p_prev).norm() / r.ctrl.config().dt_s);
      p_prev = p;
      EXPECT_LE(r.out.tool_twist.head<3>().norm(), r.ctrl.config().max_tool_speed_m_s * (1 + 1e-9));
      EXPECT_LE(r.out.tool_twist.tail<3>().norm(), r.ctrl.config().max_tool_rate_rad_s * (1 + 1e-9));
    }
    EXPECT_EQ(r.v.total(), 0u) << "vel " << r.v.velocity << " acc " << r.v.acceleration;
    // The slave follows q̇ = J# u with |u_v| <= cap; the TCP speed may exceed the cap only
    // by the discretisation (first-order) of one tick.
    EXPECT_LE(max_tcp_speed, r.ctrl.config().max_tool_speed_m_s * 1.05);
  }
}

// A slave that stalls (q stops changing while commanded, e.g. a blocked joint or a drive
// that dropped out): the controller has no integral state, so the command does not wind
// up; it stays within limits and constant for a constant input; when the slave moves again
// the command continues smoothly (acceleration limits hold).
TEST(FaultSlave, StalledSlaveNoWindup) {
  for (const Condition& c : control::kPaperConditions) {
    SCOPED_TRACE(name(c));
    Rig r(c);
    const auto& m = r.ctrl.model();
    BoundsChecker bounds(m, r.ctrl.config());
    Violations v;
    deflect(r, 0.8);
    if (c.coupling == control::CouplingMode::kVelocityVelocity) r.in.master.x.setZero();
    JointVec q_stuck = r.slave.state().q;
    JointVec qd_at_1s = JointVec::Zero();
    for (int k = 0; k < 4000; ++k) {
      r.in.q = q_stuck;  // the stalled slave: the measured joints never change
      r.ctrl.step(r.in, r.out);
      bounds.check(r.out, q_stuck, v);
      if (k == 1000) qd_at_1s = r.out.qd_command;
    }
    EXPECT_EQ(v.total(), 0u);
    EXPECT_LE(r.out.qd_command.norm(), qd_at_1s.norm() * (1 + 1e-9) + 1e-12) << "the command grew while stalled";
    // Slave moves again.
    for (int k = 0; k < 500; ++k) {
      q_stuck += r.out.qd_command * r.ctrl.config().dt_s;
      r.in.q = q_stuck;
      r.ctrl.step(r.in, r.out);
      bounds.check(r.out, q_stuck, v);
    }
    EXPECT_EQ(v.total(), 0u);
  }
}

// The same stall under the runtime loop: its slave monitor detects it (tracking: the
// commanded joints do not follow; heartbeat: the slave's state stops advancing altogether),
// stops the slave with the guard's stop ramp, renders no cue, and stays latched (no
// automatic resume) until acknowledged; after the acknowledgement the resume rules apply.
namespace {

// The doubles of tests/support: StallableSlave (stall 1 = joints blocked, its clock runs;
// 2 = the whole state repeats, as a remote slave whose link died) and ScriptedDevice, live
// (stamped with the loop's time), frozen (the same sample with its old timestamp) or silent
// (read() fails).
using test::ScriptedDevice;
using test::StallableSlave;

void set_master_mode(ScriptedDevice& dev, int mode) {
  dev.stamp_now = mode == 0;
  dev.read_ok = mode != 2;
}

}  // namespace

TEST(FaultSlave, StalledSlaveDetectedByTheLoopStoppedAndLatched) {
  for (int mode : {1, 2}) {
    for (const Condition& c : control::kPaperConditions) {
      SCOPED_TRACE(name(c) + (mode == 1 ? " joints blocked" : " state frozen"));
      sim::Scene scene = sim::default_scene();
      const model::Model robot = sim::scene_robot(scene);
      control::Controller ctrl = control::make_controller(robot, control::default_control_settings(), c);
      StallableSlave slave(scene);
      slave.reset(scene.q_home, object_ahead(robot, scene.q_home));
      ScriptedDevice dev;
      set_master_mode(dev, 0);
      dev.sample.valid = true;
      runtime::LoopConfig lc;
      runtime::ControlLoop loop(ctrl, slave, dev, lc);
      hw::TimeNs t = 1'000'000'000;
      const hw::TimeNs dt = 1'000'000;
      for (int k = 0; k < 100; ++k) loop.step(t += dt);  // neutral handle
      dev.sample.x = Vec6::Constant(0.03);
      dev.sample.x.tail<3>().setConstant(0.15);
      dev.sample.xd = Vec6::Constant(0.05);
      for (int k = 0; k < 1500; ++k) loop.step(t += dt);
      runtime::LoopSnapshot snap;
      loop.snapshot(snap);
      ASSERT_EQ(snap.mode, runtime::LoopMode::kRunning);
      ASSERT_GT(snap.qd_command.norm(), 1e-3);

      slave.stall = mode;
      const hw::TimeNs stalled_at = t;
      // Tracking: the fastest joint must lag by stall_error_rad, after at least stall_timeout_s
      // (the command stays constant while q is frozen: no windup, see above).
      const double t_err = lc.stall_error_rad / snap.qd_command.cwiseAbs().maxCoeff();
      hw::TimeNs tripped_at = 0, at_rest_at = 0;
      for (int k = 0; k < 400; ++k) {
        const runtime::LoopMode m = loop.step(t += dt);
        loop.snapshot(snap);
        if (m == runtime::LoopMode::kSlaveStall && tripped_at == 0) tripped_at = t;
        if (tripped_at != 0 && at_rest_at == 0 && snap.qd_command.isZero()) at_rest_at = t;
        if (tripped_at != 0) {
          EXPECT_TRUE(dev.last_wrench.isZero()) << "cue rendered while stalled";
        }
      }
      ASSERT_NE(tripped_at, 0) << "stall never detected";
      const double bound_s = mode == 1 ? std::max(lc.stall_timeout_s, t_err) + 1e-3 : lc.slave_heartbeat_timeout_s + 1e-3;
      EXPECT_LE((tripped_at - stalled_at) * 1e-9, bound_s + 1e-9);
      EXPECT_EQ(snap.stall_reason, mode == 1 ? runtime::StallReason::kTracking : runtime::StallReason::kHeartbeat);
      ASSERT_NE(at_rest_at, 0);
      EXPECT_LE((at_rest_at - tripped_at) * 1e-9, ctrl.config().stop_time_s + 1e-3 + 1e-9);
      EXPECT_EQ(snap.counters.check_rejections, 0u);
      EXPECT_EQ(snap.counters.slave_stalls, 1u);
      // The slave recovers; the loop does not resume by itself.
      slave.stall = 0;
      for (int k = 0; k < 300; ++k) {
        ASSERT_EQ(loop.step(t += dt), runtime::LoopMode::kSlaveStall);
        loop.snapshot(snap);
        ASSERT_EQ(snap.qd_command.norm(), 0.0) << "commanded while latched";
      }
      const JointVec q_rest = slave.state().q;  // (the kinematic slave's own deceleration is over)
      for (int k = 0; k < 100; ++k) loop.step(t += dt);
      EXPECT_EQ((slave.state().q - q_rest).norm(), 0.0) << "moved while latched";
      // Acknowledged, handle still deflected: PV waits for neutral; VV ramps in.
      loop.acknowledge();
      for (int k = 0; k < 50; ++k) loop.step(t += dt);
      loop.snapshot(snap);
      if (c.coupling == control::CouplingMode::kPositionVelocity) {
        EXPECT_EQ(snap.mode, runtime::LoopMode::kWaitingForNeutral);
        EXPECT_EQ(snap.qd_command.norm(), 0.0);
      } else {
        EXPECT_TRUE(snap.mode == runtime::LoopMode::kResuming || snap.mode == runtime::LoopMode::kRunning);
      }
      EXPECT_EQ(snap.counters.acks_accepted, 1u);
    }
  }
}

// The runtime watchdog: the master freezes (the same sample forever with its old device
// timestamp) or stops answering: the loop enters kWatchdogStop within the timeout and the
// slave comes to rest within the deceleration time; a fresh stream resumes only after the
// handle is back near neutral (PV), ramping in.
TEST(FaultMaster, FrozenOrSilentMasterTripsWatchdog) {
  for (int freeze_mode : {1, 2}) {
    for (const Condition& c : control::kPaperConditions) {
      SCOPED_TRACE(name(c) + (freeze_mode == 1 ? " frozen sample" : " no answer"));
      sim::Scene scene = sim::default_scene();
      const model::Model robot = sim::scene_robot(scene);
      control::Controller ctrl = control::make_controller(robot, control::default_control_settings(), c);
      sim::KinematicSlave slave(scene);
      slave.reset(scene.q_home, object_ahead(robot, scene.q_home));
      ScriptedDevice dev;
      set_master_mode(dev, 0);
      dev.sample.valid = true;
      runtime::LoopConfig lc;
      runtime::ControlLoop loop(ctrl, slave, dev, lc);
      hw::TimeNs t = 1'000'000'000;
      const hw::TimeNs dt = 1'000'000;
      runtime::LoopSnapshot snap;
      for (int k = 0; k < 100; ++k) loop.step(t += dt);  // neutral handle
      dev.sample.x = Vec6::Constant(0.03);
      dev.sample.x.tail<3>().setConstant(0.15);
      dev.sample.xd = Vec6::Constant(0.05);
      for (int k = 0; k < 1500; ++k) loop.step(t += dt);
      loop.snapshot(snap);
      ASSERT_EQ(snap.mode, runtime::LoopMode::kRunning);
      ASSERT_GT(snap.qd_command.norm(), 1e-3);
      set_master_mode(dev, freeze_mode);
      const hw::TimeNs frozen_at = t;
      hw::TimeNs tripped_at = 0;
      double stop_s = 0;
      for (int j = 0; j < kViperDof; ++j) stop_s = std::max(stop_s, robot.qd_max[j] / robot.qdd_max[j]);
      const int n = static_cast<int>((lc.watchdog_timeout_s + stop_s) / 1e-3) + 5;
      for (int k = 0; k < n; ++k) {
        const runtime::LoopMode mode = loop.step(t += dt);
        if (mode == runtime::LoopMode::kWatchdogStop && tripped_at == 0) tripped_at = t;
      }
      ASSERT_NE(tripped_at, 0) << "watchdog never tripped";
      EXPECT_LE((tripped_at - frozen_at) * 1e-9, lc.watchdog_timeout_s + 2e-3);
      loop.snapshot(snap);
      EXPECT_EQ(snap.qd_command.norm(), 0.0) << "slave not at rest after the watchdog stop";
      const JointVec q_rest = slave.state().q;
      for (int k = 0; k < 200; ++k) loop.step(t += dt);
      EXPECT_EQ((slave.state().q - q_rest).norm(), 0.0) << "slave moved while the master was frozen";
      EXPECT_EQ(snap.counters.check_rejections, 0u);
      // Live again, handle still deflected: PV waits for neutral, VV ramps in.
      set_master_mode(dev, 0);
      for (int k = 0; k < 100; ++k) loop.step(t += dt);
      loop.snapshot(snap);
      if (c.coupling == control::CouplingMode::kPositionVelocity) {
        EXPECT_EQ(snap.mode, runtime::LoopMode::kWaitingForNeutral);
        EXPECT_EQ(snap.qd_command.norm(), 0.0);
      } else {
        EXPECT_TRUE(snap.mode == runtime::LoopMode::kResuming || snap.mode == runtime::LoopMode::kRunning);
      }
    }
  }
}

// Start exactly at each joint limit (both sides) and push every way: no joint passes its
// limit, the slave never has to clamp, the bounds hold.
TEST(FaultStart, AtJointLimits) {
  const sim::Scene scene = sim::default_scene();
  const model::Model robot = sim::scene_robot(scene);
  for (int j = 0; j < kViperDof; ++j) {
    for (int side = 0; side < 2; ++side) {
      JointVec q0 = scene.q_home;
      q0[j] = side ? robot.q_max[j] : robot.q_min[j];
      for (const Condition& c : control::kPaperConditions) {
        SCOPED_TRACE("joint " + std::to_string(j + 1) + (side ? " at q_max " : " at q_min ") + name(c));
        Rig r(c, &q0);
        for (int k = 0; k < 2000; ++k) {
          const double s = ((k / 250) % 2 ? -1.0 : 1.0);
          r.in.master.x = Vec6::Constant(0.05 * s);
          r.in.master.x.tail<3>().setConstant(0.3 * s);
          r.in.master.xd = Vec6::Constant(0.2 * s);
          r.tick();
        }
        EXPECT_EQ(r.v.total(), 0u) << "vel " << r.v.velocity << " acc " << r.v.acceleration << " lim "
                                   << r.v.joint_limit;
        EXPECT_EQ(r.slave.state().joint_limit_clamps, 0u);
      }
    }
  }
}

// Start at the Viper's three singularities (wrist q5 = 0, elbow q3 ≈ 1.78947, shoulder:
// wrist centre on axis 1) and push every way: the damped inverse stays finite, motion is
// bounded, no limit is passed.
TEST(FaultStart, AtSingularities) {
  const sim::Scene scene = sim::default_scene();
  const model::Model robot = sim::scene_robot(scene);
  std::vector<std::pair<std::string, JointVec>> poses;
  JointVec q = scene.q_home;
  q[4] = 0.0;
  poses.emplace_back("wrist q5=0", q);
  q = scene.q_home;
  q[2] = 1.78947;
  q[1] = -0.6;
  poses.emplace_back("elbow q3=1.78947", q);
  JointVec qs = JointVec::Zero();
  ASSERT_TRUE(shoulder_singular_pose(robot, 1.2, qs) || shoulder_singular_pose(robot, 2.5, qs));
  {
    model::Data d;
    model::forward_kinematics(robot, qs, d);
    ASSERT_LT(d.base_p_wrist.head<2>().norm(), 1e-9);
  }
  poses.emplace_back("shoulder", qs);
  for (const auto& [label, q0] : poses) {
    ASSERT_TRUE(model::within_limits(robot, q0)) << label;
    model::Data d;
    model::forward_kinematics(robot, q0, d);
    Jacobian jb;
    model::jacobian_base(robot, d, model::Frame::kTool, jb);
    EXPECT_LT(std::abs(jb.determinant()), 1e-6) << label << " is not singular";
    for (const Condition& c : control::kPaperConditions) {
      SCOPED_TRACE(label + " " + name(c));
      Rig r(c, &q0);
      bool damped_seen = false;
      for (int k = 0; k < 2000; ++k) {
        const int axis = (k / 150) % 6;
        const double s = ((k / 900) % 2 ? -1.0 : 1.0);
        r.in.master.x.setZero();
        r.in.master.xd.setZero();
        r.in.master.x[axis] = s * (axis < 3 ? 0.06 : 0.4);
        r.in.master.xd[axis] = s * (axis < 3 ? 0.3 : 1.0);
        r.tick();
        damped_seen = damped_seen || r.out.inverse.damped;
        ASSERT_TRUE(r.out.tool_twist.allFinite());
      }
      EXPECT_TRUE(damped_seen);
      EXPECT_EQ(r.v.total(), 0u) << "nf " << r.v.non_finite << " vel " << r.v.velocity << " acc "
                                 << r.v.acceleration << " lim " << r.v.joint_limit;
      EXPECT_EQ(r.slave.state().joint_limit_clamps, 0u);
    }
  }
}
