// A whole trial through the real-time loop on a fake clock: the simulated operator holds the
// simulated master (devices::OperatorHand on SimMasterDevice), the controller sees the block
// through the offline trials' camera model (runtime::SimulatedCamera), the kinematic slave
// grasps and lifts. The same trial offline (sim::run_trial) is the reference it is compared to.
#include <gtest/gtest.h>

#include <cstdio>

#include "nudge/devices/sim_operator.hpp"
#include "nudge/runtime/loop.hpp"
#include "nudge/runtime/object_sensor.hpp"
#include "nudge/sim/kinematic_slave.hpp"
#include "nudge/sim/trial.hpp"

using namespace nudge;

namespace {

struct LoopTrial {
  bool lifted = false, grasped = false;
  double t_lift_s = -1.0, t_grasp_s = -1.0;
  double closest_m = 1e9;  // TCP to block centre
  runtime::LoopCounters counters;
  std::uint64_t camera_samples = 0;
  int grasp_attempts = 0;
};

LoopTrial run_through_loop(const sim::TrialConfig& cfg, const char* condition, const sim::Subject& subject,
                           std::uint64_t trial_seed, double limit_s) {
  const control::Condition cond = control::parse_condition(condition);
  const model::Model robot = sim::scene_robot(cfg.scene);
  control::Controller ctl = control::make_controller(robot, cfg.control, cond);
  sim::KinematicSlave slave(cfg.scene);
  const Pose rest = sim::object_rest_pose(cfg.scene);
  slave.reset(cfg.scene.q_home, rest);
  devices::SimMasterDevice dev(cfg.master);
  runtime::DeviceConfig dc;
  dc.period_s = cfg.control.common.dt_s;
  dev.configure(dc);
  sim::VirtualOperator op(subject, cfg.scene, cfg.control, cond, cfg.master, trial_seed);
  devices::OperatorHand hand(op, slave);
  dev.set_hand_model(&hand);
  dev.activate();
  runtime::SimulatedCamera camera(cfg.scene.sensor, trial_seed, subject.seed);
  runtime::LoopConfig lc;
  lc.period_s = cfg.control.common.dt_s;
  runtime::ControlLoop loop(ctl, slave, dev, lc);
  loop.set_object_source(&camera);
  hand.attach(&loop.output());

  LoopTrial r;
  const double lift_z = rest.translation().z() + cfg.scene.lift_height_m;
  runtime::TimeNs t = 5'000'000'000;
  const auto dt = static_cast<runtime::TimeNs>(std::llround(lc.period_s * 1e9));
  const long n = static_cast<long>(limit_s / lc.period_s);
  for (long k = 0; k < n; ++k) {
    loop.step(t += dt);
    const sim::SlaveState& s = slave.state();
    r.closest_m = std::min(r.closest_m, (loop.output().base_T_tool.translation() - s.base_T_object.translation()).norm());
    if (s.object_grasped && !r.grasped) {
      r.grasped = true;
      r.t_grasp_s = k * lc.period_s;
    }
    if (s.object_grasped && s.base_T_object.translation().z() >= lift_z) {
      r.lifted = true;
      r.t_lift_s = k * lc.period_s;
      break;
    }
  }
  r.counters = loop.counters();
  r.camera_samples = camera.samples();
  r.grasp_attempts = op.grasp_attempts();
  return r;
}

}  // namespace

TEST(SimOperatorThroughLoop, TrialGraspsAndLiftsLikeTheOfflineTrial) {
  sim::TrialConfig cfg = sim::default_trial_config();
  cfg.scene.sensor.noise_position_m = 0.001;  // the camera model is exercised, not bypassed
  cfg.scene.sensor.bias_position_m = 0.001;
  cfg.trial.log_enabled = false;
  const sim::Subject subject = sim::default_subject();
  for (const char* cond : {"S+PV", "T+PV"}) {
    SCOPED_TRACE(cond);
    sim::KinematicSlave offline_slave(cfg.scene);
    const sim::TrialResult offline =
        sim::run_trial(cfg, control::parse_condition(cond), subject, offline_slave, nullptr, 3);
    const LoopTrial online = run_through_loop(cfg, cond, subject, 3, 60.0);
    std::printf("%s: offline success %d in %.4f s (sim time %.4f s); through the loop lifted %d at %.4f s "
                "(grasp at %.2f s, %d attempts), camera samples %llu\n",
                cond, offline.success, offline.completion_time_s, offline.sim_time_s, online.lifted,
                online.t_lift_s, online.t_grasp_s, online.grasp_attempts,
                static_cast<unsigned long long>(online.camera_samples));
    ASSERT_TRUE(offline.success) << "reference trial failed: the comparison is meaningless";
    EXPECT_TRUE(online.grasped);
    EXPECT_TRUE(online.lifted);
    // Same operator, controller and slave; the loop adds a 0.5 s input ramp and one tick of
    // gripper latency: the trial takes about as long (generous band; the operator is stochastic).
    if (online.lifted) {
      EXPECT_LT(online.t_lift_s, 2.0 * offline.sim_time_s + 2.0);
      EXPECT_GT(online.t_lift_s, 0.5 * offline.sim_time_s);
    }
    // The controller saw the camera: 30 Hz while engaged.
    const double engaged_s = online.lifted ? online.t_lift_s : 60.0;
    EXPECT_NEAR(static_cast<double>(online.camera_samples), engaged_s * cfg.scene.sensor.rate_hz,
                0.05 * engaged_s * cfg.scene.sensor.rate_hz + 2);
    EXPECT_EQ(online.counters.watchdog_trips, 0u);
    EXPECT_EQ(online.counters.slave_stalls, 0u);
    EXPECT_EQ(online.counters.check_rejections, 0u);
  }
}
