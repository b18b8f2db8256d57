// SlaveNode / MasterNode with a fake clock over the in-process ChannelModel: the stop budget
// after the last command, no spurious stops under random loss, and the time-domain
// passivity controller end to end with non-zero cues (arm near a joint limit) in
// position-velocity coupling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string_view>
#include <type_traits>

#include "nudge/control/condition.hpp"
#include "nudge/net/channel_model.hpp"
#include "nudge/net/link.hpp"
#include "nudge/net/nodes.hpp"
#include "nudge/sim/kinematic_slave.hpp"
#include "nudge/sim/scene.hpp"
#include "support/fakes.hpp"

using namespace nudge;
using namespace nudge::net;

namespace {

constexpr std::int64_t kMs = 1'000'000;

// A slave whose drives follow the joint-velocity command exactly (the CommandGuard already
// limits it), stopping at the joint limits; KinematicSlave instead models drives limited to
// the model's qdd_max.
using StiffDriveSlave = test::IntegratorSlave;

control::ControlSettings fast_tool_settings() {
  // Tool-speed caps raised so the joint-velocity limits of the guard are what binds.
  control::ControlSettings s = control::default_control_settings();
  s.common.max_tool_speed_m_s = 10.0;
  s.common.max_tool_rate_rad_s = 50.0;
  for (double& k : s.teleop_pv.k_lambda) k *= 20.0;
  return s;
}

template <class SlaveT = sim::KinematicSlave>
struct SlaveRig {
  sim::Scene scene = sim::default_scene();
  model::Model robot = sim::scene_robot(scene);
  control::ControlSettings settings;
  control::Controller ctrl;
  SlaveT slave;
  SlaveNode node;
  SlaveRig(const control::Condition& c, const SlaveNodeConfig& nc, const JointVec& q0,
           const control::ControlSettings& s = control::default_control_settings())
      : settings(s), ctrl(control::make_controller(robot, settings, c)), slave(make_slave()),
        node((reset(q0), ctrl), slave, nc, 99) {}
  SlaveT make_slave() {
    if constexpr (std::is_same_v<SlaveT, sim::KinematicSlave>)
      return SlaveT(scene);
    else
      return SlaveT(robot);
  }
  int reset(const JointVec& q0) {
    slave.reset(q0, sim::object_rest_pose(scene));
    ctrl.reset(q0);
    return 0;
  }
  // The guard's velocity limits.
  JointVec qd_limit() const { return robot.qd_max * ctrl.config().velocity_scale; }
};

CommandMsg command(std::uint64_t seq, const Vec6& x) {
  CommandMsg m;
  m.session = 5;
  m.sequence = seq;
  m.stamp_ns = static_cast<std::int64_t>(seq) * kMs;
  m.master.x = x;
  return m;
}

}  // namespace

// Commands at 1 kHz drive the arm at the guard's velocity limit, then stop. Returns, per
// arrival phase within the slave's tick, the time from the arrival of the last command to
// the first tick from which the commanded and the slave's measured joint velocity are zero
// (all joints) for good.
struct StopTimes {
  double command_ms = -1, measured_ms = -1, peak_ratio = 0;
  int moving_joints = 0;
  std::uint64_t stops = 0;
};

template <class SlaveT>
StopTimes stop_after_cut(double phase_ms) {
  SlaveNodeConfig nc;
  nc.resume_ramp_s = 0.0;  // reach the velocity limit sooner (the guard's acceleration limit still applies)
  SlaveRig<SlaveT> rig(control::parse_condition("T+PV"), nc, sim::default_scene().q_home, fast_tool_settings());
  StreamReceiver rx(LinkParams{});
  Received<CommandMsg> latest;
  StateMsg st;
  bool have = false;
  const Vec6 x = (Vec6() << -0.1, 0.1, 0.1, -0.3, 0.3, 0.3).finished();  // beyond the limits, with room before q3's upper limit
  const std::int64_t phase = static_cast<std::int64_t>(phase_ms * kMs);
  const int n_cmd = 500;  // the guard's ramp from rest keeps the joints in proportion: ~450 ticks to the limit
  std::int64_t last_arrival = 0;
  StopTimes r;
  int zero_cmd = -1, zero_meas = -1;
  for (int k = 0; k < n_cmd + 200; ++k) {
    const std::int64_t tick = static_cast<std::int64_t>(k) * kMs;
    if (k > 0 && k <= n_cmd) {  // command k arrived `phase` after tick k-1
      const std::int64_t arrival = tick - kMs + phase;
      if (accepted(rx.on_sample(5, k, arrival, latest.arrival))) {
        latest.msg = command(k, x);
        have = true;
        last_arrival = arrival;
      }
    }
    rig.node.step(tick, have, latest, st);
    const JointVec& qd = rig.slave.state().qd;  // over the tick starting now
    if (k == n_cmd) {
      EXPECT_TRUE(rig.node.following());
      r.peak_ratio = (qd.cwiseAbs().array() / rig.qd_limit().array()).maxCoeff();
      r.moving_joints = static_cast<int>((qd.cwiseAbs().array() > 0.1 * rig.qd_limit().array()).count());
    }
    if (k > n_cmd) {
      if (!st.qd_command.isZero(0.0)) zero_cmd = -1;
      else if (zero_cmd < 0) zero_cmd = k;
      if (!qd.isZero(0.0)) zero_meas = -1;
      else if (zero_meas < 0) zero_meas = k;
    }
  }
  if (zero_cmd >= 0) r.command_ms = static_cast<double>(zero_cmd * kMs - last_arrival) / kMs;
  if (zero_meas >= 0) r.measured_ms = static_cast<double>(zero_meas * kMs - last_arrival) / kMs;
  r.stops = rig.node.counters().stops;
  return r;
}

TEST(SlaveNodeStop, ZeroVelocityWithin10msOfTheLastCommand) {
  for (double phase_ms : {0.0, 0.25, 0.5, 0.999}) {
    SCOPED_TRACE(testing::Message() << "arrival " << phase_ms << " ms after a slave tick");
    const StopTimes r = stop_after_cut<StiffDriveSlave>(phase_ms);
    std::printf("[ stop    ] phase %.3f ms: command 0 after %.3f ms, slave q̇ 0 after %.3f ms (peak %.3f of the limit)\n",
                phase_ms, r.command_ms, r.measured_ms, r.peak_ratio);
    EXPECT_GT(r.peak_ratio, 0.999) << "the arm should move at the guard's velocity limit before the cut";
    EXPECT_GE(r.moving_joints, 3) << "several joints moving";
    ASSERT_GE(r.measured_ms, 0.0) << "never stopped";
    EXPECT_LE(r.command_ms, 10.0);
    EXPECT_LE(r.measured_ms, 10.0);
    EXPECT_GT(r.measured_ms, 5.0) << "not before the staleness limit";
    EXPECT_EQ(r.stops, 1u);
  }
}

// KinematicSlave models drives that brake at scene.brake_decel_scale × qdd_max (10 × 600-1200
// °/s² on the Viper): the guard's command is zero within 10 ms; from the guard's velocity
// limit the simulated joints need their braking time on top (at the trial's speeds, < 1 ms).
TEST(SlaveNodeStop, KinematicSlaveCommandZeroWithin10msDrivesBrakeAtTheirLimit) {
  const StopTimes r = stop_after_cut<sim::KinematicSlave>(0.5);
  std::printf("[ stop    ] kinematic slave: command 0 after %.3f ms, slave q̇ 0 after %.3f ms\n", r.command_ms,
              r.measured_ms);
  EXPECT_LE(r.command_ms, 10.0);
  ASSERT_GE(r.measured_ms, 0.0);
  const sim::Scene scene = sim::default_scene();
  const model::Model robot = sim::scene_robot(scene);
  const double v_limit = control::default_control_settings().common.velocity_scale;
  const double brake_ms =
      1e3 * (v_limit * robot.qd_max.array() / (scene.brake_decel_scale * robot.qdd_max.array())).maxCoeff();
  EXPECT_LE(r.measured_ms, r.command_ms + brake_ms + 1.0);
}

// Bursts of losses: 4 missing samples (< 5 ms) are tolerated; 7 stop the slave, and after
// the short gap it resumes without re-ramping the operator input.
TEST(SlaveNodeStop, ShortBurstsAreToleratedLongerOnesStopAndResumeWithoutRamp) {
  SlaveRig<> rig(control::parse_condition("T+PV"), SlaveNodeConfig{}, sim::default_scene().q_home);
  StreamReceiver rx(LinkParams{});
  Received<CommandMsg> latest;
  StateMsg st;
  bool have = false;
  const Vec6 x = (Vec6() << 0.01, 0, 0, 0, 0, 0).finished();
  auto lost = [](int k) { return (k > 400 && k <= 404) || (k > 800 && k <= 807); };
  double speed_before = 0.0, speed_after = 0.0;
  for (int k = 1; k <= 1100; ++k) {
    const std::int64_t t = static_cast<std::int64_t>(k) * kMs;
    if (!lost(k) && accepted(rx.on_sample(5, k, t, latest.arrival))) {
      latest.msg = command(k, x);
      have = true;
    }
    rig.node.step(t, have, latest, st);
    if (k == 800) speed_before = rig.slave.state().qd.norm();
    if (k == 860) speed_after = rig.slave.state().qd.norm();
  }
  EXPECT_EQ(rig.node.counters().stops, 1u);
  EXPECT_EQ(rig.node.counters().resumes, 2u);
  EXPECT_EQ(rig.node.counters().short_gap_resumes, 1u);
  ASSERT_GT(speed_before, 0.0);
  // A fresh 0.2 s input ramp would still be at ~20 % here (the arm is far from any limit).
  EXPECT_NEAR(speed_after, speed_before, 0.05 * speed_before);
}

// 5 % random loss and 20 ms delay for 45 s (the netns trial's link, modelled): no stop.
TEST(SlaveNodeStop, NoSpuriousStopsUnderFivePercentLoss) {
  SlaveRig<> rig(control::parse_condition("T+PV"), SlaveNodeConfig{}, sim::default_scene().q_home);
  StreamReceiver rx(LinkParams{});
  ChannelModel<CommandMsg> link({0.020, 0.0005, 0.05, 2024});
  Received<CommandMsg> latest;
  StateMsg st;
  bool have = false;
  for (int k = 1; k <= 45000; ++k) {
    const std::int64_t t = static_cast<std::int64_t>(k) * kMs;
    CommandMsg m = command(k, Vec6::Zero());
    m.master.x[0] = 0.01 * std::sin(k * 1e-3);
    link.send(m, t);
    link.deliver(t, [&](const CommandMsg& c) {
      Arrival a;
      if (accepted(rx.on_sample(c.session, c.sequence, t, a))) {
        latest.msg = c;
        latest.arrival = a;
        have = true;
      }
    });
    rig.node.step(t, have, latest, st);
  }
  std::printf("[ loss    ] 45 s, 5 %% loss: %llu lost, %llu stops\n", static_cast<unsigned long long>(link.lost()),
              static_cast<unsigned long long>(rig.node.counters().stops));
  EXPECT_GT(link.lost(), 2000u);
  EXPECT_EQ(rig.node.counters().stops, 0u);
  EXPECT_GT(rig.node.counters().following_ticks, 44900u);
}

// ------------------------------------------------------------------------------------------
// Passivity end to end: MasterNode (simulated handle held by a hand) <-> ChannelModel <->
// SlaveNode (controller + kinematic Viper), S+PV, the arm started inside the joint-limit
// band so H(q) and the cues are large, the hand pushing the handle to and fro.

namespace {

// A 1 kg handle per axis held by a hand (spring-damper towards a moving target).
class HandHeldHandle final : public hw::MasterDevice {
 public:
  explicit HandHeldHandle(double amplitude) : amp_(amplitude) {}
  std::string_view name() const noexcept override { return "test-handle"; }
  hw::DeviceCapabilities capabilities() const override {
    hw::DeviceCapabilities c;
    c.has_force_output = true;
    c.max_force_N = 20;
    c.max_torque_Nm = 2;
    return c;
  }
  void configure(const hw::DeviceConfig&) override {}
  void activate() override {}
  void deactivate() noexcept override {}
  bool active() const noexcept override { return true; }
  bool read(hw::MasterSample& s, hw::TimeNs now_ns) noexcept override {
    const double dt = 1e-3, t = static_cast<double>(now_ns) * 1e-9;
    for (int i = 0; i < 6; ++i) {
      const double goal = amp_ * std::sin(2.0 * M_PI * 0.7 * t + i);
      const double f_hand = 200.0 * (goal - x_[i]) - 3.0 * v_[i];
      v_[i] += dt * (f_hand + tau_[i]);
      x_[i] += dt * v_[i];
    }
    s.t_ns = now_ns;
    s.x = x_;
    s.xd = v_;
    s.valid = true;
    return true;
  }
  bool write(const Wrench& tau) noexcept override {
    tau_ = tau;
    return true;
  }

 private:
  double amp_;
  Vec6 x_ = Vec6::Zero(), v_ = Vec6::Zero();
  Wrench tau_ = Wrench::Zero();
};

struct E2E {
  double min_channel_energy_J = 0.0;  // observers
  double min_port_work_J = 0.0;       // independent: the test integrates the port powers
  double max_cue_N = 0.0;
  double dissipated_J = 0.0;
  std::uint64_t credit_capped = 0;  // axis-ticks an energy claim was cut (both nodes)
  double max_pv_offset = 0.0;
  std::uint64_t stops = 0;
};

E2E run_e2e(bool pc, double delay_s, double loss, double seconds) {
  const control::Condition cond = control::parse_condition("S+PV");
  SlaveNodeConfig sc;
  sc.passivity.enabled = pc;
  sim::Scene scene = sim::default_scene();
  // Joint 5 (q5 = 1.02 at home) moved deep into its upper joint-limit band.
  const model::Model robot = sim::scene_robot(scene);
  JointVec q0 = scene.q_home;
  q0[4] = robot.q_max[4] - 0.12;
  q0[0] = robot.q_min[0] + 0.15;
  SlaveRig<> rig(cond, sc, q0);
  MasterNodeConfig mc;
  mc.passivity.enabled = pc;
  mc.coupling = rig.settings.coupling(cond);
  mc.map = control::axis_map_for(rig.settings, cond);
  HandHeldHandle handle(0.04);
  MasterNode master(handle, mc, 77);

  ChannelModel<CommandMsg> down({delay_s, 0.0, loss, 31});
  ChannelModel<StateMsg> up({delay_s, 0.0, loss, 32});
  StreamReceiver rx_s(sc.link), rx_m(mc.link);
  Received<CommandMsg> at_slave;
  Received<StateMsg> at_master;
  bool have_s = false, have_m = false;
  CommandMsg cmd;
  StateMsg st;
  E2E r;
  double work = 0.0;
  const int n = static_cast<int>(seconds * 1000);
  for (int k = 1; k <= n; ++k) {
    const std::int64_t t = static_cast<std::int64_t>(k) * kMs;
    up.deliver(t, [&](const StateMsg& s) {
      if (accepted(rx_m.on_sample(s.session, s.sequence, t, at_master.arrival))) {
        at_master.msg = s;
        have_m = true;
      }
    });
    if (master.step(t, have_m, at_master, cmd)) down.send(cmd, t);
    work += -master.channel_force().dot(master.sample().xd) * 1e-3;  // master port

    down.deliver(t, [&](const CommandMsg& c) {
      if (accepted(rx_s.on_sample(c.session, c.sequence, t, at_slave.arrival))) {
        at_slave.msg = c;
        have_s = true;
      }
    });
    const Wrench f_s = rig.node.cue_force();  // the cue the slave port answers with this tick
    rig.node.step(t, have_s, at_slave, st);
    work += f_s.dot(rig.node.port_velocity()) * 1e-3;  // slave port
    up.send(st, t);

    r.min_channel_energy_J =
        std::min(r.min_channel_energy_J, channel_energy(master.passivity().energy(), rig.node.passivity().energy()));
    r.min_port_work_J = std::min(r.min_port_work_J, work);
    r.max_cue_N = std::max(r.max_cue_N, st.cue_wrench.head<3>().norm());
    r.max_pv_offset = std::max(r.max_pv_offset, rig.node.pv_offset().cwiseAbs().maxCoeff());
    EXPECT_TRUE(model::within_limits(rig.robot, rig.slave.state().q)) << "tick " << k;
  }
  r.dissipated_J = master.passivity().dissipated_J() + rig.node.passivity().dissipated_J();
  r.credit_capped = master.passivity().remote_credit().capped_ticks() + rig.node.passivity().remote_credit().capped_ticks();
  r.stops = rig.node.counters().stops;
  return r;
}

}  // namespace

TEST(PassivityEndToEnd, WithoutTheControllerTheDelayedPvChannelGeneratesEnergy) {
  // The benchmark must need the controller: with only the observers, the channel's energy
  // goes negative at 100 ms with these cues.
  const E2E r = run_e2e(false, 0.100, 0.05, 8.0);
  std::printf("[ energy  ] PC off, 100 ms: min channel energy %.4f J, min port work %.4f J, max cue %.2f N\n",
              r.min_channel_energy_J, r.min_port_work_J, r.max_cue_N);
  EXPECT_GT(r.max_cue_N, 1.0);
  EXPECT_LT(r.min_channel_energy_J, -1e-3);
}

TEST(PassivityEndToEnd, PvChannelStaysPassiveWithLargeCuesUnderDelayAndLoss) {
  for (double delay : {0.010, 0.050, 0.100}) {
    SCOPED_TRACE(testing::Message() << "one-way delay " << delay << " s, 5 % loss");
    const E2E r = run_e2e(true, delay, 0.05, 8.0);
    std::printf("[ energy  ] PC on, %3.0f ms: min channel energy %.2e J, min port work %.2e J, dissipated %.4f J, "
                "max cue %.2f N, max PV offset %.4f\n",
                delay * 1e3, r.min_channel_energy_J, r.min_port_work_J, r.dissipated_J, r.max_cue_N, r.max_pv_offset);
    EXPECT_GT(r.max_cue_N, 1.0) << "the cues must be non-zero for this test to mean anything";
    EXPECT_GE(r.min_channel_energy_J, -1e-9);
    EXPECT_GE(r.min_port_work_J, -1e-9) << "independent port-work bookkeeping";
    EXPECT_GT(r.dissipated_J, 0.0) << "the controller acted";
    EXPECT_EQ(r.credit_capped, 0u) << "the nodes' honest energy claims are credited in full";
    EXPECT_EQ(r.stops, 0u);
  }
}

// ------------------------------------------------------------------------------------------
// One commander at the nodes: the slave names the master it follows in its states (the
// master's acknowledgement), a release stops it at once, and a master's take-over request
// stands until the slave names it.

TEST(SlaveNodeLink, StatesNameTheCommanderAndAReleaseStopsAtOnce) {
  SlaveRig<> rig(control::parse_condition("T+PV"), SlaveNodeConfig{}, sim::default_scene().q_home);
  StreamReceiver rx(LinkParams{});
  Received<CommandMsg> latest;
  StateMsg st;
  bool have = false;
  for (int k = 1; k <= 200; ++k) {
    const std::int64_t t = static_cast<std::int64_t>(k) * kMs;
    if (accepted(rx.on_sample(5, k, t, latest.arrival))) {
      latest.msg = command(k, Vec6::Zero());
      have = true;
    }
    rig.node.step(t, have, latest, st);
  }
  ASSERT_TRUE(rig.node.following());
  EXPECT_EQ(st.commander_session, 5u);
  const std::int64_t t = 201 * kMs;
  SampleMeta rel{5, 201, 0, Handover::kRelease};
  ASSERT_EQ(rx.on_sample(rel, t, latest.arrival), SampleVerdict::kReleased);
  rig.node.step(t, true, latest, st);
  EXPECT_FALSE(rig.node.following()) << "stopped in the tick of the release, not 5 ms later";
  EXPECT_EQ(st.commander_session, 0u) << "released: no commander";
  EXPECT_EQ(st.link_state, LinkState::kWaiting);
}

// An object pose source (a tracker) on the slave: the controller works on its pose, the
// states carry it, and without a pose (none yet, stale) the autonomy holds still, as in
// runtime::ControlLoop.
namespace {
struct ScriptedTracker : hw::ObjectPoseSource {
  bool fresh = false;
  Pose pose = Pose::Identity();
  int calls = 0;
  bool sense(const hw::SlaveState&, hw::TimeNs, Pose& base_T_object) noexcept override {
    ++calls;
    if (fresh) base_T_object = pose;
    return fresh;
  }
};
}  // namespace

TEST(SlaveNodeObject, TheControllerAndTheStatesUseTheTrackersPoseAndHoldWithoutOne) {
  SlaveRig<> rig(control::parse_condition("S+PV"), SlaveNodeConfig{}, sim::default_scene().q_home);
  ScriptedTracker tracker;
  tracker.pose = sim::object_rest_pose(rig.scene);
  tracker.pose.translation() += Vec3(0.05, -0.04, 0.0);  // not where the slave has it
  rig.node.set_object_source(&tracker);
  StreamReceiver rx(LinkParams{});
  Received<CommandMsg> latest;
  StateMsg st;
  bool have = false;
  auto tick = [&](int k) {
    const std::int64_t t = static_cast<std::int64_t>(k) * kMs;
    if (accepted(rx.on_sample(5, k, t, latest.arrival))) {
      latest.msg = command(k, Vec6::Zero());
      have = true;
    }
    rig.node.step(t, have, latest, st);
  };
  for (int k = 1; k <= 100; ++k) tick(k);
  ASSERT_TRUE(rig.node.following());
  EXPECT_EQ(tracker.calls, 100) << "asked every tick";
  EXPECT_TRUE(rig.node.output().task.primary.isZero(0.0)) << "no pose yet: the autonomy holds still";
  EXPECT_TRUE(st.base_T_object.isApprox(rig.slave.state().base_T_object, 0.0)) << "before the first pose: the slave's";

  tracker.fresh = true;
  tick(101);
  EXPECT_FALSE(rig.node.output().task.primary.isZero(1e-9)) << "a pose: the autonomy moves";
  EXPECT_TRUE(st.base_T_object.isApprox(tracker.pose, 0.0)) << "the state carries the tracker's pose";
  const Vec3 tool_p_object = rig.node.output().base_T_tool.inverse() * tracker.pose.translation();
  EXPECT_NEAR(rig.node.output().task.distance_m, tool_p_object.norm(), 0.05)
      << "the distance is to the tracker's object (aim offset aside), not the slave's";

  tracker.fresh = false;  // stale
  tick(102);
  EXPECT_TRUE(rig.node.output().task.primary.isZero(0.0)) << "stale: holds still again";
  EXPECT_TRUE(st.base_T_object.isApprox(tracker.pose, 0.0)) << "the last pose it had";
}

TEST(MasterNodeLink, ATakeOverRequestStandsUntilTheSlaveNamesThisMaster) {
  HandHeldHandle handle(0.0);
  handle.configure({});
  handle.activate();
  MasterNodeConfig mc;
  mc.coupling = control::default_control_settings().coupling(control::parse_condition("S+PV"));
  mc.map = control::axis_map_for(control::default_control_settings(), control::parse_condition("S+PV"));
  MasterNode node(handle, mc, 0xB);
  node.set_handover(Handover::kTakeOver);
  Received<StateMsg> st;
  CommandMsg cmd;
  st.msg.commander_session = 0xA;  // the slave still names the old master
  st.msg.sequence = 1;
  ASSERT_TRUE(node.step(kMs, true, st, cmd));
  EXPECT_EQ(cmd.handover, Handover::kTakeOver);
  st.msg.commander_session = 0xB;  // acknowledged
  st.msg.sequence = 2;
  node.step(2 * kMs, true, st, cmd);
  EXPECT_EQ(cmd.handover, Handover::kNone);
  node.release_command(3 * kMs, cmd);
  EXPECT_EQ(cmd.handover, Handover::kRelease);
  EXPECT_EQ(cmd.session, 0xBu);
  EXPECT_EQ(cmd.sequence, 3u) << "the release continues the sequence";
  EXPECT_TRUE(cmd.master.x.isZero());
}
