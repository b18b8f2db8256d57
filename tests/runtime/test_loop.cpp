// The control loop driven tick by tick with a fake clock (no thread): watchdog, resume
// rules, final command check, counters, snapshot and log.
#include <gtest/gtest.h>

#include <cmath>

#include "support/fakes.hpp"

using namespace nudge;
using namespace nudge::runtime;
using nudge::test::IntegratorSlave;
using nudge::test::ScriptedDevice;

namespace {

constexpr TimeNs kMs = 1'000'000;

struct Rig {
  explicit Rig(const char* condition, LoopConfig cfg = {})
      : model(model::viper850()),
        settings(control::default_control_settings()),
        controller(control::make_controller(model, settings, control::parse_condition(condition))) {
    slave.reset(test::kHome, test::object_in_front(model, test::kHome));
    loop = std::make_unique<ControlLoop>(controller, slave, device, cfg);
  }
  // One tick at t = tick·1 ms; the device's sample is stamped now unless stale.
  LoopMode tick(bool fresh = true) {
    now += kMs;
    if (fresh) device.sample.t_ns = now;
    return loop->step(now);
  }
  void set_handle(const Vec6& x, const Vec6& xd = Vec6::Zero()) {
    device.sample.x = x;
    device.sample.xd = xd;
    device.sample.valid = true;
  }
  model::Model model;
  control::ControlSettings settings;
  control::Controller controller;
  IntegratorSlave slave;
  ScriptedDevice device;
  std::unique_ptr<ControlLoop> loop;
  TimeNs now = 1'000 * kMs;
};

Vec6 axis(int i, double v) {
  Vec6 x = Vec6::Zero();
  x[i] = v;
  return x;
}

}  // namespace

TEST(ControlLoop, RejectsBadConfiguration) {
  auto m = model::viper850();
  auto c = control::make_controller(m, control::default_control_settings(), control::parse_condition("T+PV"));
  IntegratorSlave s;
  ScriptedDevice d;
  LoopConfig cfg;
  cfg.period_s = 2e-3;  // controller dt is 1 ms
  EXPECT_THROW(ControlLoop(c, s, d, cfg), std::invalid_argument);
  cfg = {};
  cfg.watchdog_timeout_s = 0.0;
  EXPECT_THROW(ControlLoop(c, s, d, cfg), std::invalid_argument);
}

TEST(ControlLoop, WaitsForInputThenForNeutralHandleInPV) {
  Rig r("T+PV");
  r.device.sample.valid = false;
  EXPECT_EQ(r.tick(), LoopMode::kWaitingForInput);
  EXPECT_TRUE(r.slave.last_cmd.qd.isZero());
  // Handle held off-centre at start-up: nothing moves.
  r.set_handle(axis(0, 0.05));
  for (int i = 0; i < 50; ++i) EXPECT_EQ(r.tick(), LoopMode::kWaitingForNeutral);
  EXPECT_TRUE(r.slave.last_cmd.qd.isZero());
  EXPECT_TRUE(r.device.last_wrench.isZero());
  // Back near zero: ramps in over resume_ramp_s (0.5 s), then runs.
  r.set_handle(axis(0, 0.005));
  EXPECT_EQ(r.tick(), LoopMode::kResuming);
  LoopSnapshot snap;
  double prev_gain = -1.0;
  int ticks = 1;
  while (r.tick() == LoopMode::kResuming) {
    ASSERT_TRUE(r.loop->snapshot(snap));
    EXPECT_GE(snap.input_gain, prev_gain);
    prev_gain = snap.input_gain;
    ++ticks;
    ASSERT_LT(ticks, 1000);
  }
  EXPECT_NEAR(ticks, 500, 2);
  EXPECT_EQ(r.loop->mode(), LoopMode::kRunning);
  EXPECT_EQ(r.loop->counters().watchdog_trips, 0u);
}

TEST(ControlLoop, WatchdogStopRampsToRestWithinStopTimeAndCountsOnce) {
  Rig r("T+PV");
  r.set_handle(Vec6::Zero());
  r.tick();
  r.set_handle(axis(0, 0.03));  // 3 cm forward: the gripper moves
  for (int i = 0; i < 700; ++i) r.tick();
  ASSERT_EQ(r.loop->mode(), LoopMode::kRunning);
  ASSERT_GT(r.slave.last_cmd.qd.norm(), 1e-3);

  // The device keeps answering but its timestamp stops advancing.
  const TimeNs last_stamp = r.device.sample.t_ns;
  JointVec qd_moving = r.slave.last_cmd.qd;  // the last command before the stop
  while (r.tick(false) == LoopMode::kRunning) qd_moving = r.slave.last_cmd.qd;
  // Stops at the first tick whose input is older than 10 ms.
  EXPECT_EQ(r.now - last_stamp, 11 * kMs);
  EXPECT_EQ(r.loop->mode(), LoopMode::kWatchdogStop);
  EXPECT_TRUE(r.device.last_wrench.isZero());
  LoopSnapshot snap;
  ASSERT_TRUE(r.loop->snapshot(snap));
  EXPECT_NE(snap.guard_flags & control::kGuardStopping, 0u);
  EXPECT_EQ(snap.step_result, control::StepResult::kStopped);

  // The stop ramp: every joint's |q̇| shrinks monotonically, without reversing, all joints
  // in proportion (q̇ / q̇_moving equal across joints), faster than q̈_max allows (it is an
  // emergency stop), and q̇ = 0 no later than watchdog_timeout + stop_time + 1 tick after
  // the last fresh sample.
  const double stop_time = r.controller.config().stop_time_s;
  const TimeNs deadline = last_stamp + static_cast<TimeNs>(std::llround((0.010 + stop_time + 1e-3) * 1e9));
  // Joints slower than what q̈_max removes over the ramp stop sooner (the guard never brakes
  // more gently than q̈_max); the others share one ratio.
  const double ramp_ticks = std::ceil(stop_time / 1e-3 - 1e-9);
  int ref = 0;
  qd_moving.cwiseAbs().maxCoeff(&ref);
  bool exceeded_qdd = false;
  JointVec prev = qd_moving;
  for (int n = 0; n < 100 && !r.slave.last_cmd.qd.isZero(); ++n) {
    const JointVec& qd = r.slave.last_cmd.qd;
    const double ratio = qd[ref] / qd_moving[ref];
    for (int i = 0; i < 6; ++i) {
      EXPECT_GE(qd[i] * prev[i], 0.0) << "joint " << i << " reversed";
      EXPECT_LE(std::abs(qd[i]), std::abs(prev[i])) << "joint " << i;
      if (std::abs(qd_moving[i]) > ramp_ticks * r.model.qdd_max[i] * 1e-3)
        EXPECT_NEAR(qd[i] / qd_moving[i], ratio, 1e-9) << "joint " << i;
      if (std::abs(qd[i] - prev[i]) > r.model.qdd_max[i] * 1e-3 * 1.001) exceeded_qdd = true;
    }
    prev = qd;
    r.tick(false);
  }
  EXPECT_TRUE(r.slave.last_cmd.qd.isZero());
  EXPECT_LE(r.now, deadline) << "at rest " << (r.now - last_stamp) / kMs << " ms after the last fresh sample";
  EXPECT_TRUE(exceeded_qdd) << "the test should move fast enough that the stop ramp exceeds q̈_max";
  for (int i = 0; i < 100; ++i) r.tick(false);
  EXPECT_TRUE(r.slave.last_cmd.qd.isZero());
  const auto c = r.loop->counters();
  EXPECT_EQ(c.watchdog_trips, 1u);
  EXPECT_EQ(c.check_rejections, 0u) << "the final check must accept the guard's stop ramp";
  EXPECT_EQ(c.slave_stalls, 0u);
}

TEST(ControlLoop, PVResumesOnlyAfterHandleReturnsNearZero) {
  Rig r("T+PV");
  r.set_handle(Vec6::Zero());
  r.tick();
  r.set_handle(axis(1, 0.04));
  for (int i = 0; i < 600; ++i) r.tick();
  for (int i = 0; i < 20; ++i) r.tick(false);  // stale
  ASSERT_EQ(r.loop->mode(), LoopMode::kWatchdogStop);
  for (int i = 0; i < 500; ++i) r.tick(false);  // come to rest
  ASSERT_TRUE(r.slave.last_cmd.qd.isZero());
  // Fresh input again, handle still deflected: no jump, the slave stays at rest.
  for (int i = 0; i < 100; ++i) EXPECT_EQ(r.tick(), LoopMode::kWaitingForNeutral);
  EXPECT_TRUE(r.slave.last_cmd.qd.isZero());
  r.set_handle(Vec6::Zero());
  EXPECT_EQ(r.tick(), LoopMode::kResuming);
  // Deflect again during the ramp: the command grows with the ramp, not at once.
  r.set_handle(axis(1, 0.04));
  r.tick();
  const double early = r.slave.last_cmd.qd.norm();
  for (int i = 0; i < 600; ++i) r.tick();
  EXPECT_EQ(r.loop->mode(), LoopMode::kRunning);
  EXPECT_GT(r.slave.last_cmd.qd.norm(), 20 * early);
}

TEST(ControlLoop, VVReplaysNoMotionAccumulatedDuringTheStop) {
  Rig r("T+VV");
  r.set_handle(Vec6::Zero());
  r.tick();
  for (int i = 0; i < 600; ++i) r.tick();
  ASSERT_EQ(r.loop->mode(), LoopMode::kRunning);
  for (int i = 0; i < 300; ++i) r.tick(false);
  ASSERT_EQ(r.loop->mode(), LoopMode::kWatchdogStop);
  ASSERT_TRUE(r.slave.last_cmd.qd.isZero());
  const JointVec q_stop = r.slave.state().q;
  // Meanwhile the handle was moved 20 cm; it is now still. VV needs no neutral position,
  // and nothing of the 20 cm is replayed.
  r.set_handle(axis(0, 0.20), Vec6::Zero());
  EXPECT_EQ(r.tick(), LoopMode::kResuming);
  for (int i = 0; i < 700; ++i) r.tick();
  EXPECT_EQ(r.loop->mode(), LoopMode::kRunning);
  EXPECT_LT(r.slave.last_cmd.qd.norm(), 1e-12);
  EXPECT_LT((r.slave.state().q - q_stop).norm(), 1e-12);
  // Handle velocity moves the slave again.
  r.set_handle(axis(0, 0.20), axis(0, 0.1));
  for (int i = 0; i < 50; ++i) r.tick();
  EXPECT_GT(r.slave.last_cmd.qd.norm(), 1e-3);
}

TEST(ControlLoop, MissedReadsAndInvalidSamplesStopTheSlave) {
  Rig r("T+VV");
  r.set_handle(Vec6::Zero());
  for (int i = 0; i < 600; ++i) r.tick();
  ASSERT_EQ(r.loop->mode(), LoopMode::kRunning);
  r.device.read_ok = false;
  int n = 0;
  while (r.tick() == LoopMode::kRunning) ++n;
  EXPECT_EQ(n, 10);  // 10 ms of missed reads are tolerated
  EXPECT_EQ(r.loop->counters().missed_reads, 11u);
  r.device.read_ok = true;
  for (int i = 0; i < 600; ++i) r.tick();
  ASSERT_EQ(r.loop->mode(), LoopMode::kRunning);
  r.device.sample.valid = false;  // the device says its reading is unusable
  EXPECT_EQ(r.tick(), LoopMode::kWatchdogStop);
  r.device.sample.valid = true;
  r.device.sample.x[0] = NAN;  // non-finite reading: same
  EXPECT_EQ(r.tick(), LoopMode::kWatchdogStop);
  EXPECT_EQ(r.loop->counters().watchdog_trips, 2u);
}

TEST(ControlLoop, FutureTimestampsBeyondTheTimeoutAreStale) {
  Rig r("T+VV");
  r.set_handle(Vec6::Zero());
  for (int i = 0; i < 600; ++i) r.tick();
  ASSERT_EQ(r.loop->mode(), LoopMode::kRunning);
  r.now += kMs;
  r.device.sample.t_ns = r.now + 50 * kMs;  // a device clock that is wrong
  EXPECT_EQ(r.loop->step(r.now), LoopMode::kWatchdogStop);
}

TEST(ControlLoop, PauseFromTheUiStopsLikeTheWatchdog) {
  Rig r("T+VV");
  r.set_handle(Vec6::Zero(), axis(2, 0.1));
  for (int i = 0; i < 700; ++i) r.tick();
  ASSERT_GT(r.slave.last_cmd.qd.norm(), 1e-3);
  r.loop->submit({.pause = true});
  EXPECT_EQ(r.tick(), LoopMode::kPaused);
  for (int i = 0; i < 2000; ++i) r.tick();
  EXPECT_TRUE(r.slave.last_cmd.qd.isZero());
  EXPECT_EQ(r.loop->counters().watchdog_trips, 0u);
  r.loop->submit({.pause = false});
  EXPECT_EQ(r.tick(), LoopMode::kResuming);
}

TEST(ControlLoop, SlaveFaultLatchesUntilReset) {
  Rig r("T+VV");
  r.set_handle(Vec6::Zero());
  for (int i = 0; i < 600; ++i) r.tick();
  r.slave.fault_next = true;
  EXPECT_EQ(r.tick(), LoopMode::kFault);
  r.slave.fault_next = false;
  for (int i = 0; i < 100; ++i) EXPECT_EQ(r.tick(), LoopMode::kFault);
  EXPECT_EQ(r.loop->counters().slave_faults, 1u);
  r.loop->reset();
  EXPECT_EQ(r.loop->counters().ticks, 0u);
  EXPECT_EQ(r.tick(), LoopMode::kResuming);
}

TEST(ControlLoop, SharedControlRunsTheAutonomyAndPublishesSnapshotsAndLogs) {
  Rig r("S+PV");
  r.set_handle(Vec6::Zero());
  for (int i = 0; i < 1000; ++i) r.tick();
  LoopSnapshot s;
  ASSERT_TRUE(r.loop->snapshot(s));
  EXPECT_EQ(s.tick, 999u);
  EXPECT_EQ(s.mode, LoopMode::kRunning);
  EXPECT_EQ(s.operator_dof, 4);
  // Distance of the bearing task: from the aim point approach.aim_offset_m behind the TCP.
  EXPECT_NEAR(s.distance_m, 0.35 + control::default_control_settings().approach.aim_offset_m, 0.05);
  EXPECT_EQ(s.counters.ticks, 1000u);
  std::size_t n = 0;
  std::uint64_t expect_tick = 0;
  r.loop->drain_log([&](const LogRecord& rec) {
    EXPECT_EQ(rec.tick, expect_tick++);
    if (rec.tick > 0) EXPECT_EQ(rec.period_ns, kMs);
    ++n;
  });
  EXPECT_EQ(n, 1000u);
  EXPECT_EQ(r.loop->period_histogram().count(), 999u);
  EXPECT_DOUBLE_EQ(r.loop->period_histogram().summary().median_us, 1000.0);  // bin edge capped by the exact max
  EXPECT_EQ(r.loop->counters().check_rejections, 0u);
}

TEST(ControlLoop, GraspSetsTheTaskHold) {
  Rig r("S+PV");
  r.set_handle(Vec6::Zero());
  for (int i = 0; i < 10; ++i) r.tick();
  EXPECT_FALSE(r.controller.task().hold());
  const_cast<hw::SlaveState&>(r.slave.state()).object_grasped = true;  // as a slave would report
  r.tick();
  EXPECT_TRUE(r.controller.task().hold());
}

TEST(CommandCheck, PassesLimitedCommandsAndBrakesOnViolations) {
  const JointVec vmax = JointVec::Constant(1.0), amax = JointVec::Constant(10.0);
  CommandCheck chk(vmax, amax, 1e-3, 1e-6);
  JointVec c = JointVec::Constant(0.01);  // exactly the acceleration step
  EXPECT_TRUE(chk.check(c));
  c = JointVec::Constant(0.0205);  // 0.0105 step: too fast a change
  EXPECT_FALSE(chk.check(c));
  EXPECT_TRUE(c.isApprox(JointVec::Constant(0.0)));  // 0.01 braked by one step to 0
  for (int i = 0; i < 100; ++i) {
    JointVec u = chk.last() + JointVec::Constant(0.01);
    u = u.cwiseMin(vmax);
    ASSERT_TRUE(chk.check(u));
  }
  EXPECT_TRUE(chk.last().isApprox(vmax));
  JointVec over = vmax * 1.01;  // above the velocity limit
  EXPECT_FALSE(chk.check(over));
  EXPECT_TRUE(over.isApprox(JointVec::Constant(0.99)));
  JointVec bad = JointVec::Constant(NAN);
  EXPECT_FALSE(chk.check(bad));
  EXPECT_TRUE(bad.allFinite());
  EXPECT_TRUE(bad.isApprox(JointVec::Constant(0.98)));
  EXPECT_EQ(chk.rejections(), 3u);
}

TEST(LoopConfig, ReadsTheRuntimeSectionStrictly) {
  auto r = config::Reader::from_string("watchdog_timeout_s: 0.02\nsched_fifo: true\nfifo_priority: 60\n");
  const LoopConfig c = read_loop_config(r);
  EXPECT_DOUBLE_EQ(c.watchdog_timeout_s, 0.02);
  EXPECT_TRUE(c.sched_fifo);
  EXPECT_EQ(c.fifo_priority, 60);
  EXPECT_DOUBLE_EQ(c.period_s, 1e-3);  // default kept
  auto bad = config::Reader::from_string("watchdog_timout_s: 0.02\n");  // typo
  EXPECT_THROW(read_loop_config(bad), config::ConfigError);
  auto range = config::Reader::from_string("fifo_priority: 120\n");
  EXPECT_THROW(read_loop_config(range), config::ConfigError);
  auto stall = config::Reader::from_string("stall_timeout_s: 0.05\nstall_detection: false\nstall_follow_fraction: 0.2\n");
  const LoopConfig cs = read_loop_config(stall);
  EXPECT_DOUBLE_EQ(cs.stall_timeout_s, 0.05);
  EXPECT_FALSE(cs.stall_detection);
  EXPECT_DOUBLE_EQ(cs.stall_follow_fraction, 0.2);
  auto err = config::Reader::from_string("stall_error_rad: 0.02\n");
  EXPECT_DOUBLE_EQ(read_loop_config(err).stall_error_rad, 0.02);
  auto bad_frac = config::Reader::from_string("stall_follow_fraction: 1.5\n");
  EXPECT_THROW(read_loop_config(bad_frac), config::ConfigError);
}

TEST(CommandCheck, AcceptsTheStopRampOnlyTowardZeroAndOnlyWhileStopping) {
  const JointVec vmax = JointVec::Constant(1.0), amax = JointVec::Constant(10.0);  // 0.01 per tick
  CommandCheck chk(vmax, amax, 1e-3, 1e-6);
  for (int i = 0; i < 50; ++i) {
    JointVec u = chk.last() + JointVec::Constant(0.01);
    ASSERT_TRUE(chk.check(u));
  }
  ASSERT_TRUE(chk.last().isApprox(JointVec::Constant(0.5)));
  JointVec c = JointVec::Constant(0.25);  // halves in one tick: 25x the acceleration limit
  EXPECT_FALSE(CommandCheck(chk).check(c)) << "not allowed unless the guard reports its stop ramp";
  c = JointVec::Constant(0.25);
  EXPECT_TRUE(chk.check(c, true));
  EXPECT_TRUE(c.isApprox(JointVec::Constant(0.25)));
  JointVec reverse = JointVec::Constant(-0.1);  // past zero: not a stop
  EXPECT_FALSE(chk.check(reverse, true));
  EXPECT_TRUE(reverse.isApprox(JointVec::Constant(0.24)));  // braked at q̈_max instead
  JointVec grow = JointVec::Constant(0.24);
  grow[3] = 0.3;  // one joint speeds up by more than q̈_max·dt while "stopping"
  EXPECT_FALSE(chk.check(grow, true));
  JointVec zero = JointVec::Zero();
  EXPECT_TRUE(chk.check(zero, true));
  JointVec over = JointVec::Constant(2.0);  // the velocity limit holds while stopping too
  EXPECT_FALSE(chk.check(over, true));
  EXPECT_EQ(chk.rejections(), 3u);
}

// ---------------------------------------------------------------------------- slave monitor

namespace {

// Running with the handle deflected (the slave moves), then `inject` makes the slave stall.
void run_moving(Rig& r, int ticks = 700) {
  r.set_handle(Vec6::Zero());
  r.tick();
  r.set_handle(axis(0, 0.03));
  for (int i = 0; i < ticks; ++i) r.tick();
  ASSERT_EQ(r.loop->mode(), LoopMode::kRunning);
  ASSERT_GT(r.slave.last_cmd.qd.norm(), 1e-3);
}

}  // namespace

TEST(SlaveMonitor, FrozenJointsWhileCommandedTripTrackingStallStopAndLatch) {
  Rig r("T+PV");
  run_moving(r);
  LoopConfig cfg;
  r.slave.freeze_q = true;  // the clock runs: only the tracking check can see it
  // Independent bookkeeping of what the monitor should see: per joint, the displacement
  // commanded since the freeze (the joints are commanded well above stall_qd_min_rad_s).
  JointVec commanded = JointVec::Zero();
  int n = 0, expect_n = -1;
  LoopMode m = LoopMode::kRunning;
  while (m == LoopMode::kRunning && n < 2000) {
    m = r.tick();
    ++n;
    commanded += r.slave.last_cmd.qd.cwiseAbs() * 1e-3;
    if (expect_n < 0 && n * 1e-3 >= cfg.stall_timeout_s - 1e-9 && commanded.maxCoeff() > cfg.stall_error_rad) expect_n = n;
  }
  // Tripped on the first frozen step with both >= stall_timeout_s (20 ms) and a following
  // error > stall_error_rad (0.01 rad) on some joint.
  EXPECT_EQ(n, expect_n);
  EXPECT_GE(n, 20);
  ASSERT_EQ(r.loop->mode(), LoopMode::kSlaveStall);
  LoopSnapshot snap;
  ASSERT_TRUE(r.loop->snapshot(snap));
  EXPECT_EQ(snap.stall_reason, StallReason::kTracking);
  EXPECT_GE(snap.stall_joint, 0);
  EXPECT_TRUE(r.device.last_wrench.isZero()) << "no cue once the slave is known to be stalled";
  // Stop ramp: zero within stop_time_s (3 ticks), no rejection by the final check.
  for (int i = 0; i < 3; ++i) r.tick();
  EXPECT_TRUE(r.slave.last_cmd.qd.isZero());
  // Latched: the slave moves again, the master is fresh, nothing resumes by itself.
  r.slave.freeze_q = false;
  for (int i = 0; i < 500; ++i) {
    ASSERT_EQ(r.tick(), LoopMode::kSlaveStall);
    ASSERT_TRUE(r.slave.last_cmd.qd.isZero());
    ASSERT_TRUE(r.device.last_wrench.isZero());
  }
  auto c = r.loop->counters();
  EXPECT_EQ(c.slave_stalls, 1u);
  EXPECT_EQ(c.check_rejections, 0u);
  EXPECT_EQ(c.latched_ticks, 504u);
  EXPECT_EQ(r.loop->counters().slave_stalls, 1u);
  EXPECT_EQ(c.watchdog_trips, 0u);

  // Acknowledged with the handle still deflected: PV waits for neutral, no motion.
  r.loop->acknowledge();
  EXPECT_EQ(r.tick(), LoopMode::kWaitingForNeutral);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(r.tick(), LoopMode::kWaitingForNeutral);
  EXPECT_TRUE(r.slave.last_cmd.qd.isZero());
  // Back to neutral, deflect again: ramps in under the acceleration limits (no jump).
  r.set_handle(Vec6::Zero());
  EXPECT_EQ(r.tick(), LoopMode::kResuming);
  r.set_handle(axis(0, 0.03));
  JointVec prev = r.slave.last_cmd.qd;
  for (int i = 0; i < 700; ++i) {
    r.tick();
    const JointVec d = (r.slave.last_cmd.qd - prev).cwiseAbs();
    for (int j = 0; j < 6; ++j) ASSERT_LE(d[j], r.model.qdd_max[j] * 1e-3 * (1 + 1e-9)) << "joint " << j;
    prev = r.slave.last_cmd.qd;
  }
  EXPECT_EQ(r.loop->mode(), LoopMode::kRunning);
  EXPECT_GT(r.slave.last_cmd.qd.norm(), 1e-3);
  c = r.loop->counters();
  EXPECT_EQ(c.acks_accepted, 1u);
  EXPECT_EQ(c.slave_stalls, 1u);
  EXPECT_EQ(c.check_rejections, 0u);
}

TEST(SlaveMonitor, HeartbeatLossTripsEvenAtRestAndAckIsRefusedUntilAlive) {
  Rig r("T+VV");
  r.set_handle(Vec6::Zero());
  for (int i = 0; i < 600; ++i) r.tick();
  ASSERT_EQ(r.loop->mode(), LoopMode::kRunning);
  const TimeNs frozen_at = r.now;
  r.slave.freeze_clock = true;  // state (t_s included) repeats
  while (r.tick() == LoopMode::kRunning && r.now - frozen_at < 100 * kMs) {
  }
  ASSERT_EQ(r.loop->mode(), LoopMode::kSlaveStall);
  // Last advance at frozen_at; the first tick more than 10 ms later trips.
  EXPECT_EQ(r.now - frozen_at, 11 * kMs);
  LoopSnapshot snap;
  ASSERT_TRUE(r.loop->snapshot(snap));
  EXPECT_EQ(snap.stall_reason, StallReason::kHeartbeat);
  EXPECT_NEAR(snap.slave_heartbeat_age_s, 0.011, 1e-12);
  r.loop->acknowledge();
  EXPECT_EQ(r.tick(), LoopMode::kSlaveStall);
  EXPECT_EQ(r.loop->counters().acks_refused, 1u);
  r.slave.freeze_clock = false;
  for (int i = 0; i < 5; ++i) EXPECT_EQ(r.tick(), LoopMode::kSlaveStall);  // alive again, still latched
  r.loop->submit({.pause = false});  // a UI command is not an acknowledgement
  EXPECT_EQ(r.tick(), LoopMode::kSlaveStall);
  r.loop->acknowledge();
  EXPECT_EQ(r.tick(), LoopMode::kResuming);  // VV: no neutral position needed
  EXPECT_EQ(r.loop->counters().acks_accepted, 1u);
  for (int i = 0; i < 600; ++i) r.tick();
  EXPECT_EQ(r.loop->mode(), LoopMode::kRunning);
  EXPECT_EQ(r.loop->counters().slave_stalls, 1u);
}

TEST(SlaveMonitor, NoStallAtRestNorForASlowButFollowingSlave) {
  {  // Joints frozen, nothing commanded: not a stall.
    Rig r("T+PV");
    r.slave.freeze_q = true;
    r.set_handle(Vec6::Zero());
    for (int i = 0; i < 2000; ++i) EXPECT_NE(r.tick(), LoopMode::kSlaveStall);
  }
  {  // 30 % of the commanded speed: sluggish but following.
    Rig r("T+PV");
    r.slave.follow = 0.3;
    run_moving(r, 3000);
    EXPECT_EQ(r.loop->counters().slave_stalls, 0u);
  }
  {  // 5 %: below stall_follow_fraction (10 %): a stall.
    Rig r("T+PV");
    r.set_handle(Vec6::Zero());
    r.tick();
    r.slave.follow = 0.05;
    r.set_handle(axis(0, 0.03));
    for (int i = 0; i < 3000 && r.loop->mode() != LoopMode::kSlaveStall; ++i) r.tick();
    EXPECT_EQ(r.loop->mode(), LoopMode::kSlaveStall);
  }
  {  // Detection off: the same frozen slave runs on (and the test above is not vacuous).
    LoopConfig cfg;
    cfg.stall_detection = false;
    Rig r("T+PV", cfg);
    run_moving(r);
    r.slave.freeze_q = true;
    for (int i = 0; i < 500; ++i) EXPECT_EQ(r.tick(), LoopMode::kRunning);
  }
}

TEST(SlaveMonitor, LagAndEncoderQuantisationAreNotStalls) {
  SlaveMonitorConfig mc;
  SlaveMonitor mon(mc);
  const double dt = 1e-3;
  TimeNs t = 0;
  mon.reset(t);
  // Joint 0 follows 0.02 rad/s through an 18-bit encoder (2.4e-5 rad: a count about every
  // tick), after a first-order lag of 30 ms from rest.
  const double count = 2.0 * M_PI / (1 << 18);
  hw::SlaveState s;
  double q_true = 0.0, qd_true = 0.0;
  JointVec cmd = JointVec::Zero();
  cmd[0] = 0.02;
  for (int k = 0; k < 3000; ++k) {
    const JointVec q_before = s.q;
    qd_true += (cmd[0] - qd_true) * dt / 0.03;
    q_true += qd_true * dt;
    s.q[0] = std::floor(q_true / count) * count;
    s.t_s += dt;
    t += 1'000'000;
    ASSERT_EQ(mon.update(t, cmd, dt, q_before, s), StallReason::kNone) << "tick " << k;
  }
  // The same joint blocked: tripped after stall_timeout_s, naming the joint.
  int k = 0;
  StallReason why = StallReason::kNone;
  while (why == StallReason::kNone && k < 1000) {
    const JointVec q_before = s.q;
    s.t_s += dt;
    t += 1'000'000;
    why = mon.update(t, cmd, dt, q_before, s);
    ++k;
  }
  // Blocked: tripped once the following error passes error_rad (0.01 rad at 0.02 rad/s:
  // 500 ms, well past the 20 ms debounce), naming the joint.
  EXPECT_EQ(why, StallReason::kTracking);
  EXPECT_EQ(mon.stalled_joint(), 0);
  EXPECT_LE(k, 501);
  EXPECT_GE(k, 497);  // the last window may have opened a few ticks before the block
  // Moving the wrong way is not following either.
  mon.reset(t);
  k = 0;
  why = StallReason::kNone;
  while (why == StallReason::kNone && k < 1000) {
    const JointVec q_before = s.q;
    s.q[0] -= 0.02 * dt;
    s.t_s += dt;
    t += 1'000'000;
    why = mon.update(t, cmd, dt, q_before, s);
    ++k;
  }
  EXPECT_EQ(why, StallReason::kTracking);
  EXPECT_NEAR(k, 250, 1);  // error = commanded + the distance moved backwards
  // Without the error bound, the 20 ms debounce alone.
  SlaveMonitor fast(SlaveMonitorConfig{.error_rad = 0.0});
  fast.reset(t);
  k = 0;
  why = StallReason::kNone;
  while (why == StallReason::kNone && k < 1000) {
    const JointVec q_before = s.q;
    s.t_s += dt;
    t += 1'000'000;
    why = fast.update(t, cmd, dt, q_before, s);
    ++k;
  }
  EXPECT_EQ(k, 20);
  EXPECT_THROW(SlaveMonitor(SlaveMonitorConfig{.heartbeat_timeout_s = 0.0}), std::invalid_argument);
}

TEST(SlaveMonitor, SlaveFaultUsesTheStopRamp) {
  Rig r("T+PV");
  run_moving(r);
  r.slave.fault_next = true;
  EXPECT_EQ(r.tick(), LoopMode::kFault);
  r.slave.fault_next = false;
  for (int i = 0; i < 3; ++i) r.tick();
  EXPECT_TRUE(r.slave.last_cmd.qd.isZero()) << "stop ramp within stop_time_s";
  LoopSnapshot snap;
  ASSERT_TRUE(r.loop->snapshot(snap));
  EXPECT_EQ(snap.stall_reason, StallReason::kSlaveFault);
  EXPECT_EQ(r.loop->counters().check_rejections, 0u);
  r.loop->acknowledge();
  EXPECT_EQ(r.tick(), LoopMode::kWaitingForNeutral);
}

TEST(SlaveMonitor, HeartbeatIsAnyChangeOfTheSlaveClock) {
  SlaveMonitor mon(SlaveMonitorConfig{});
  hw::SlaveState s;
  const JointVec zero = JointVec::Zero();
  TimeNs t = 0;
  mon.reset(t);
  for (int k = 0; k < 50; ++k) {
    s.t_s += 1e-3;
    ASSERT_EQ(mon.update(t += 1'000'000, zero, 1e-3, s.q, s), StallReason::kNone);
  }
  s.t_s = 0.0;  // the (remote) slave restarted its clock: alive, not stalled
  for (int k = 0; k < 50; ++k) {
    s.t_s += 1e-3;
    ASSERT_EQ(mon.update(t += 1'000'000, zero, 1e-3, s.q, s), StallReason::kNone);
  }
  int k = 0;  // the same state repeated: stale after 10 ms
  while (mon.update(t += 1'000'000, zero, 1e-3, s.q, s) == StallReason::kNone && k < 100) ++k;
  EXPECT_EQ(k, 10);
  EXPECT_FALSE(mon.heartbeat_fresh(t));
  s.q[2] = NAN;  // a slave reporting non-finite joints is faulty
  s.t_s += 1e-3;
  EXPECT_EQ(mon.update(t += 1'000'000, zero, 1e-3, zero, s), StallReason::kSlaveFault);
}
