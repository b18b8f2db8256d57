// `nudge master`: the operator side of a distributed setup. Reads the master device at
// 1 kHz, sends operator commands over DDS and renders the slave's cues with local spring
// and damping, a stale-state fader and a time-domain passivity controller. With
// `--device sim` the simulated operator (sim::VirtualOperator) holds the simulated master
// and performs a trial, seeing the slave through its published state.
#include <iostream>

#include "command.hpp"
#include "seed.hpp"

#if NUDGE_HAVE_NET
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <memory>

#include "net_app.hpp"
#include "nudge/devices/backends.hpp"
#include "nudge/mcap/node_fill.hpp"
#include "nudge/sim/operator.hpp"
#include "record_args.hpp"

namespace {

struct MasterOptions {
  nudge::net::app::CommonOptions common;
  std::string device = "sim";
  std::vector<std::string> device_options;  // KEY=VALUE, the backend's (docs/devices.md)
  std::uint64_t subject_seed = 0;  // 0: the mean subject
  std::uint64_t trial_seed = 1;
  bool exit_on_success = true;
  bool take_over = false;
  nudge::app::RecordArgs record;
};

// The simulated operator's hand on the simulated master, looking at the remote slave.
class RemoteOperatorHand final : public nudge::devices::HandModel {
 public:
  RemoteOperatorHand(nudge::sim::VirtualOperator& op, const nudge::net::StateMsg& state, const bool& have)
      : op_(op), state_(state), have_(have) {}
  nudge::Wrench hand_wrench(const nudge::control::MasterState& handle, const nudge::Wrench&,
                            nudge::hw::TimeNs now_ns) noexcept override {
    if (!have_) return nudge::Wrench::Zero();
    if (t0_ == 0) t0_ = now_ns;
    nudge::sim::OperatorObservation obs;
    obs.t_s = (now_ns - t0_) * 1e-9;
    obs.base_T_tool = state_.base_T_tool;
    obs.base_T_object = state_.base_T_object;
    obs.object_grasped = state_.object_grasped;
    obs.master = handle;
    op_.step(obs, act_);
    return act_.hand_wrench;
  }
  bool clutch(nudge::hw::TimeNs) const noexcept override { return act_.clutch; }
  bool gripper(nudge::hw::TimeNs) const noexcept override { return act_.close_gripper; }

 private:
  nudge::sim::VirtualOperator& op_;
  const nudge::net::StateMsg& state_;
  const bool& have_;
  nudge::sim::OperatorAction act_;
  nudge::hw::TimeNs t0_ = 0;
};

int run_master(MasterOptions& o) {
  using namespace nudge;
  net::app::finish_common(o.common);
  const net::app::Config cfg = net::app::read_config(o.common);
  const double dt = cfg.control.common.dt_s;
  const model::Model arm = sim::scene_robot(cfg.scene);
  // --record: the file is opened before the device and the network (a bad path fails here,
  // naming the option); the tick pushes one record per tick (mcap/node_fill.hpp).
  std::unique_ptr<app::LoopRecording> recording;
  if (!o.record.path.empty())
    recording = std::make_unique<app::LoopRecording>(o.record, arm, mcap::master_channel_options(), app::epoch_offset_ns());

  auto device = devices::make_master_device(o.device);
  hw::DeviceConfig dc = device->default_config();
  dc.period_s = dt;
  dc.options = app::parse_device_options(o.device_options);
  device->configure(dc);

  net::Received<net::StateMsg> rs;
  bool have = false;
  std::unique_ptr<sim::VirtualOperator> op;
  std::unique_ptr<RemoteOperatorHand> hand;
  if (o.device == "sim") {
    const sim::Subject subject =
        o.subject_seed == 0 ? sim::default_subject() : sim::draw_subject(sim::PopulationParams{}, o.subject_seed);
    op = std::make_unique<sim::VirtualOperator>(subject, cfg.scene, cfg.control, cfg.condition,
                                                control::MasterDynamicsParams{}, o.trial_seed);
    hand = std::make_unique<RemoteOperatorHand>(*op, rs.msg, have);
    static_cast<devices::SimMasterDevice&>(*device).set_hand_model(hand.get());
  }
  device->activate();

  net::MasterNodeConfig mc;
  mc.link = o.common.link;
  mc.passivity = o.common.passivity;
  mc.dt_s = dt;
  mc.coupling = cfg.control.coupling(cfg.condition);
  mc.map = control::axis_map_for(cfg.control, cfg.condition);
  net::MasterNode node(*device, mc, net::app::random_session());
  if (o.take_over) node.set_handover(net::Handover::kTakeOver);
  const net::LinkArm link_arm = net::app::link_arm(cfg.scene, arm.nq);
  net::MasterEndpoint ep(o.common.dds, o.common.link, node.session(), link_arm);
  std::fprintf(stderr, "nudge master: device %s, %s, %s, session %s; waiting for a slave\n", o.device.c_str(),
               control::to_string(cfg.condition).c_str(), o.common.dds.describe().c_str(),
               net::app::hex_session(node.session()).c_str());
  if (o.common.wait_peer_s > 0 && !ep.wait_for_peer(o.common.wait_peer_s)) {
    std::fprintf(stderr, "nudge master: error: no slave discovered within %.1f s\n", o.common.wait_peer_s);
    device->deactivate();
    return 2;
  }
  // A slave of another arm (or protocol) is refused before any command is sent.
  if (const std::string why = net::app::wait_for_peer_checks(ep, "slave", link_arm, std::max(o.common.wait_peer_s, 5.0));
      !why.empty()) {
    std::fprintf(stderr, "nudge master: error: %s\n", why.c_str());
    device->deactivate();
    return 2;
  }

  sim::LiftDetector lift(cfg.scene);  // success: lifted and held for scene.lift_hold_s
  bool success = false;
  std::int64_t t_start = 0, t_success = 0;
  double max_wrench = 0.0, max_cue = 0.0;
  net::CommandMsg cmd;
  mcap::TickRecord record;  // --record: filled by the tick, copied into the recorder's ring
  std::uint64_t record_tick = 0;
  std::int64_t prev_tick_ns = 0;
  // This thread runs the loop; the DDS threads, made before, keep their scheduling.
  const runtime::RtSetupReport rt = net::app::apply_loop_rt(o.common, "master");
  net::app::AlarmMonitor alarms(ep, "master", link_arm);
  const std::uint64_t ticks = net::app::run_periodic(dt, o.common.duration_s, [&](std::int64_t now) {
    if (t_start == 0) t_start = now;
    if (ep.latest(rs)) have = true;
    if (node.step(now, have, rs, cmd)) ep.publish(cmd);
    if (recording) {
      mcap::fill_from_master({record_tick++, now, prev_tick_ns > 0 ? now - prev_tick_ns : 0}, arm.nq, node.sample(),
                             node.wrench(), node.channel_force(), cmd, node.passivity().energy(), have, rs.msg, record);
      recording->push_tick(record);
    }
    prev_tick_ns = now;
    max_wrench = std::max(max_wrench, node.wrench().head<3>().norm());
    max_cue = std::max(max_cue, node.channel_force().head<3>().norm());  // the slave's cues as rendered
    if (!success && have &&
        lift.update(now * 1e-9, rs.msg.object_grasped, rs.msg.base_T_object.translation().z()) ==
            sim::LiftDetector::State::kHeld) {
      success = true;
      t_success = static_cast<std::int64_t>(lift.t_lift_s() * 1e9);  // lift-off
    }
    return !(success && o.exit_on_success);
  });
  net::app::release_link(node, ep);  // the slave stops at once and is free for another master
  const auto device_counters = device->diagnostics();  // before deactivate(): see hw::MasterDevice
  device->deactivate();

  const auto status = ep.status();
  const auto rtt = node.rtt_transport().summary(), e2e = node.rtt_end_to_end().summary();
  const auto& e = node.passivity().energy();
  nlohmann::json j;
  j["role"] = "master";
  j["robot"] = {{"name", arm.name}, {"nq", arm.nq}, {"spec", cfg.scene.robot.describe()},
                {"arm", net::app::hex_session(link_arm.fingerprint)}};
  j["rt"] = net::app::rt_json(rt);
  j["ticks"] = ticks;
  j["success"] = success;
  j["time_to_lift_s"] = success ? (t_success - t_start) * 1e-9 : -1.0;
  j["states"] = net::app::link_json(status);
  j["states"]["fresh_ticks"] = node.counters().fresh_ticks;
  j["session"] = net::app::hex_session(node.session());
  j["security"] = status.secured;
  j["cpu_s"] = net::app::process_cpu_s();
  j["alarms"] = {{"lines", alarms.alarm_lines()}, {"from_slave", alarms.peer_alarms_seen()}};
  j["rtt_transport_us"] = {{"n", rtt.count}, {"median", rtt.median_us}, {"p99", rtt.p99_us}, {"max", rtt.max_us}};
  j["rtt_end_to_end_us"] = {{"n", e2e.count}, {"median", e2e.median_us}, {"p99", e2e.p99_us}, {"max", e2e.max_us}};
  j["passivity"] = {{"energy_in_J", e.in.sum()}, {"energy_out_J", e.out.sum()},
                    {"dissipated_J", node.passivity().dissipated_J()},
                    {"remote_energy_in_J", have ? rs.msg.energy_in_J.sum() : 0.0},
                    {"remote_energy_credited_J", node.passivity().remote_credit().credited_J().sum()},
                    {"remote_claim_capped_ticks", node.passivity().remote_credit().capped_ticks()},
                    {"channel_energy_J", have ? (e.in + rs.msg.energy_in_J - e.out).sum() : 0.0}};
  j["device"] = o.device;
  j["device_counters"] = nlohmann::json::object();
  for (const auto& [k, v] : device_counters) j["device_counters"][k] = v;
  j["max_force_N"] = max_wrench;
  j["max_cue_force_N"] = max_cue;
  j["last_state"] = nlohmann::json::object();
  if (have) j["last_state"] = {{"sequence", rs.msg.sequence},
                               {"q_rad", std::vector<double>(rs.msg.q.data(), rs.msg.q.data() + arm.nq)}};
  if (recording) {
    recording->finish();
    recording->print(std::cerr);
    j["recording"] = recording->to_json();
  }
  if (op) j["operator"] = {{"phase", sim::to_string(op->phase())}, {"submovements", op->submovements()},
                           {"grasp_attempts", op->grasp_attempts()}};
  const std::string text = j.dump(2);
  if (!o.common.summary_file.empty()) std::ofstream(o.common.summary_file) << text << "\n";
  std::cout << text << std::endl;
  if (recording && !recording->error().empty()) {
    std::fprintf(stderr, "nudge master: error: %s\n", recording->error().c_str());
    return 1;
  }
  return success || !o.exit_on_success ? 0 : 1;
}

}  // namespace

static nudge::app::Registrar reg{"master", "operator side over DDS: master device, coupling, cue rendering",
                                 [](CLI::App& sub) -> nudge::app::Runner {
                                   auto o = std::make_shared<MasterOptions>();
                                   nudge::net::app::add_common_options(sub, o->common);
                                   sub.add_option("--device", o->device,
                                                  nudge::app::device_help() +
                                                      "; ros2: a ROS 2 haptic driver's topics (docs/ros2.md)")
                                       ->check(nudge::app::device_validator());
                                   sub.add_option("--device-option", o->device_options,
                                                  "KEY=VALUE for the device backend, repeated (e.g. --device ros2 "
                                                  "--device-option pose_topic=/fd/ee_pose; docs/devices.md)");
                                   sub.add_option("--subject-seed", o->subject_seed,
                                                  "simulated operator drawn from the population (0: mean subject)")->check(nudge::app::seed_validator());
                                   sub.add_option("--trial-seed", o->trial_seed, "simulated operator's trial seed")->check(nudge::app::seed_validator());
                                   sub.add_flag("!--keep-running", o->exit_on_success,
                                                "do not exit when the block is lifted");
                                   sub.add_flag("--take-over", o->take_over,
                                                "take over a slave whose master went silent (>= 0.5 s; check the robot first)");
                                   nudge::app::add_record_options(sub, o->record);
                                   return [o]() { return run_master(*o); };
                                 }};

#else
static nudge::app::Registrar reg{"master", "operator side over DDS (not built: needs Cyclone DDS, sim and devices)",
                                 [](CLI::App&) -> nudge::app::Runner {
                                   return []() {
                                     std::cerr << "nudge master: error: built without DDS (NUDGE_WITH_DDS / cyclonedds-dev)\n";
                                     return 1;
                                   };
                                 }};
#endif
