// The control loop driven tick by tick with a fake clock (no thread): watchdog, resume
// rules, final command check, counters, snapshot and log.
#include <gtest/gtest.h>

#include <cmath>

#include "fakes.hpp"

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

TEST(ControlLoop, WatchdogStopsSlaveWithinAccelerationLimitsAndCountsOnce) {
  Rig r("T+PV");
  r.set_handle(Vec6::Zero());
  r.tick();
  r.set_handle(axis(0, 0.03));  // 3 cm forward: the gripper moves
  for (int i = 0; i < 700; ++i) r.tick();
  ASSERT_EQ(r.loop->mode(), LoopMode::kRunning);
  const JointVec qd_moving = r.slave.last_cmd.qd;
  ASSERT_GT(qd_moving.norm(), 1e-3);

  // The device keeps answering but its timestamp stops advancing.
  const TimeNs last_stamp = r.device.sample.t_ns;
  int t = 0;
  while (r.tick(false) == LoopMode::kRunning) ++t;
  // Stops at the first tick whose input is older than 10 ms.
  EXPECT_EQ(r.now - last_stamp, 11 * kMs);
  EXPECT_EQ(r.loop->mode(), LoopMode::kWatchdogStop);
  EXPECT_TRUE(r.device.last_wrench.isZero());

  // Deceleration: each joint changes by at most q̈_max·dt per tick and reaches zero within
  // max_i |q̇_i| / q̈_max,i (+1 tick).
  const JointVec dqd = r.model.qdd_max * 1e-3;
  double t_stop = 0.0;
  for (int i = 0; i < 6; ++i) t_stop = std::max(t_stop, std::abs(qd_moving[i]) / r.model.qdd_max[i]);
  JointVec prev = r.slave.last_cmd.qd;
  int n = 0;
  while (!r.slave.last_cmd.qd.isZero() && n < 10000) {
    r.tick(false);
    const JointVec d = (r.slave.last_cmd.qd - prev).cwiseAbs();
    for (int i = 0; i < 6; ++i) EXPECT_LE(d[i], dqd[i] * (1 + 1e-9)) << "joint " << i;
    for (int i = 0; i < 6; ++i) EXPECT_LE(std::abs(r.slave.last_cmd.qd[i]), std::abs(prev[i]) + 1e-15);
    prev = r.slave.last_cmd.qd;
    ++n;
  }
  EXPECT_LE(n, static_cast<int>(std::ceil(t_stop / 1e-3)) + 2);
  const auto c = r.loop->counters();
  EXPECT_EQ(c.watchdog_trips, 1u);
  EXPECT_EQ(c.check_rejections, 0u);
  EXPECT_GE(c.stale_ticks, static_cast<std::uint64_t>(n));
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
  const_cast<sim::SlaveState&>(r.slave.state()).object_grasped = true;  // as a slave would report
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
}
