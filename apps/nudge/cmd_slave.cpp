// `nudge slave`: the robot side of a distributed setup. Runs the shared-control law on the
// slave (kinematic, MuJoCo, or a ROS 2 arm) at 1 kHz with the newest operator command from DDS and
// publishes the slave state, the cues and rt/joint_states. --object-source ros2: the controller
// takes the object pose from a ROS 2 tracker (as `nudge loop`'s). See docs/distributed.md.
#include <iostream>

#include "command.hpp"

#if NUDGE_HAVE_NET
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "net_app.hpp"
#include "object_args.hpp"
#include "nudge/mcap/node_fill.hpp"
#include "nudge/model/urdf.hpp"
#include "record_args.hpp"
#include "nudge/slaves/slaves.hpp"
#include "slave_args.hpp"

namespace {

struct SlaveOptions {
  nudge::net::app::CommonOptions common;
  nudge::app::SlaveArgs slave;
  nudge::app::ObjectArgs object;  // sim: the slave backend's own object pose; ros2: a tracker's
  nudge::app::RecordArgs record;
  double exit_idle_s = 0.0;
};

int run_slave(SlaveOptions& o) {
  using namespace nudge;
  net::app::finish_common(o.common);
  nudge::app::check_object_args(o.object);
  const net::app::Config cfg = net::app::read_config(o.common);
  const model::Model robot = sim::scene_robot(cfg.scene);
  const slaves::BackendOptions backend = app::backend_options(o.slave);
#ifdef NUDGE_SLAVES_HAVE_ROS2
  // The arm's ROS 2 graph (ROS_DOMAIN_ID, ROS_LOCALHOST_ONLY: docs/ros2.md); its driver
  // publishes /joint_states, so nudge does not (the ros2 slave would read nudge's echo).
  if (o.slave.backend == "ros2") o.common.dds.joint_states_decimation = 0;
#endif
  // ROS 2 tools: /tf (base -> flange, base -> object), /tf_static (flange -> tool),
  // /robot_description (the URDF file's text, or the built-in arm's chain as URDF).
  o.common.dds.flange_T_tool = robot.flange_T_tool;
  o.common.dds.tf_model = &robot;
  if (o.slave.backend == "ros2") {
    // The arm's own robot_state_publisher publishes its /robot_description.
  } else if (!cfg.scene.robot.urdf.empty()) {
    std::ifstream f(cfg.scene.robot.urdf, std::ios::binary);
    std::ostringstream text;
    if (f) text << f.rdbuf();
    if (!f || text.str().empty()) throw std::runtime_error("nudge slave: cannot read " + cfg.scene.robot.urdf + " for /robot_description");
    o.common.dds.robot_description = text.str();
  } else {
    o.common.dds.robot_description = model::to_urdf(robot);
  }
  // --record: the file is opened before the slave backend and the network (a bad path fails
  // here, naming the option); the tick pushes one record per tick (mcap/node_fill.hpp).
  std::unique_ptr<app::LoopRecording> recording;
  if (!o.record.path.empty()) {
    mcap::Ros2ChannelOptions ro = mcap::slave_channel_options(robot.flange_T_tool);
    recording = std::make_unique<app::LoopRecording>(o.record, robot, ro, app::epoch_offset_ns());
  }
  slaves::SlaveSetup setup = slaves::make_slave(o.slave.backend, robot, cfg.scene, backend);
  hw::Slave& slave = setup.reset_home(cfg.scene);
  control::Controller controller = control::make_controller(robot, cfg.control, cfg.condition);
  controller.reset(cfg.scene.q_home);

  net::SlaveNodeConfig nc;
  nc.link = o.common.link;
  nc.passivity = o.common.passivity;
  net::SlaveNode node(controller, slave, nc, net::app::random_session());
  node.set_extra_cost(setup.extra_cost.get());
  // Waits connect_timeout_s for a first pose: a silent tracker fails here, naming the topic.
  nudge::app::ObjectTracker tracker(o.object);
  node.set_object_source(tracker.source());
  std::vector<std::string> names;
  for (int i = 0; i < robot.nq; ++i) names.push_back(robot.joints[i].name);
  const net::LinkArm link_arm = net::app::link_arm(cfg.scene, robot.nq);
  // Commands of a master driving another arm are refused (never followed) and reported.
  net::SlaveEndpoint ep(o.common.dds, names, o.common.link, link_arm);
  std::fprintf(stderr, "nudge slave: %s slave, %s, %s; waiting for a master\n", std::string(slave.name()).c_str(),
               control::to_string(cfg.condition).c_str(), o.common.dds.describe().c_str());
  if (o.common.wait_peer_s > 0 && !ep.wait_for_peer(o.common.wait_peer_s)) {
    std::fprintf(stderr, "nudge slave: error: no master discovered within %.1f s\n", o.common.wait_peer_s);
    return 2;
  }

  // Stop events, on the slave's clock from the arrival of the last accepted command: when
  // the slave stopped following, when its commanded joint velocity reached zero (the
  // CommandGuard's stop ramp) and when the slave's measured joint velocity did (all joints).
  // max_tick_gap_ms: the longest interval between two of the slave's own ticks from the last
  // command to the zero command. Above ~2 ms the loop thread itself was descheduled (the OS,
  // not the stop logic, set the time); scripts use it to tell the two apart.
  struct StopEvent {
    double detect_ms = 0, zero_command_ms = -1, zero_ms = -1, qd_at_stop = 0, resume_ms = -1, max_tick_gap_ms = 0;
  };
  std::vector<StopEvent> stops;
  stops.reserve(1024);
  net::Received<net::CommandMsg> rc;
  net::StateMsg st;
  bool have = false, was_following = false, ever = false;
  std::int64_t last_arrival = 0, last_cmd_ns = 0, prev_tick_ns = 0;
  double gap_since_command_ms = 0;  // longest tick interval since the last accepted command
  mcap::TickRecord record;  // --record: filled by the tick, copied into the recorder's ring
  std::uint64_t record_tick = 0;
  // This thread runs the loop; the DDS threads, made before, keep their scheduling.
  const runtime::RtSetupReport rt = net::app::apply_loop_rt(o.common, "slave");
  net::app::AlarmMonitor alarms(ep, "slave", link_arm);
  const std::uint64_t ticks = net::app::run_periodic(controller.config().dt_s, o.common.duration_s, [&](std::int64_t now) {
    const std::int64_t period_ns = prev_tick_ns > 0 ? now - prev_tick_ns : 0;
    const double gap_ms = period_ns * 1e-6;
    prev_tick_ns = now;
    if (ep.latest(rc)) {
      have = true;
      last_cmd_ns = now;
      gap_since_command_ms = 0;
    } else if (gap_ms > gap_since_command_ms) {
      gap_since_command_ms = gap_ms;
    }
    node.step(now, have, rc, st);
    ep.publish(st);
    if (recording) {
      mcap::fill_from_slave({record_tick++, now, period_ns}, robot.nq, st, have, rc.msg, node.passivity().energy(), record);
      recording->push_tick(record);
    }
    const bool f = node.following();
    ever = ever || f;
    if (was_following && !f && stops.size() < stops.capacity()) {
      last_arrival = rc.arrival.arrival_ns;
      stops.push_back({(now - last_arrival) * 1e-6, -1, -1, st.qd_command.cwiseAbs().maxCoeff()});
    }
    if (!stops.empty() && stops.back().zero_command_ms < 0 && !f)
      stops.back().max_tick_gap_ms = std::max(stops.back().max_tick_gap_ms, gap_since_command_ms);
    if (f && !was_following && !stops.empty() && stops.back().resume_ms < 0)
      stops.back().resume_ms = (now - last_arrival) * 1e-6;  // following again (gap length)
    if (!f && !stops.empty()) {
      StopEvent& e = stops.back();
      if (e.zero_command_ms < 0 && st.qd_command.isZero(0.0)) e.zero_command_ms = (now - last_arrival) * 1e-6;
      // st.qd: the slave's velocity over the tick starting at `now` (published after its step).
      if (e.zero_ms < 0 && st.qd.isZero(0.0)) e.zero_ms = (now - last_arrival) * 1e-6;
    }
    was_following = f;
    // Scripts: leave once the master has gone quiet for a while.
    return !(o.exit_idle_s > 0 && ever && (now - last_cmd_ns) * 1e-9 > o.exit_idle_s);
  });

  const auto& c = node.counters();
  const auto status = ep.status();
  nlohmann::json j;
  j["role"] = "slave";
  j["robot"] = {{"name", robot.name}, {"nq", robot.nq}, {"spec", cfg.scene.robot.describe()},
                {"arm", net::app::hex_session(link_arm.fingerprint)}};
  j["rt"] = net::app::rt_json(rt);
  j["ticks"] = ticks;
  j["following_ticks"] = c.following_ticks;
  j["stops"] = c.stops;
  j["resumes"] = c.resumes;
  j["short_gap_resumes"] = c.short_gap_resumes;
  j["controller_stops"] = c.controller_stops;
  j["commands"] = net::app::link_json(status);
  j["security"] = status.secured;
  j["cpu_s"] = net::app::process_cpu_s();
  j["alarms"] = {{"lines", alarms.alarm_lines()}, {"from_master", alarms.peer_alarms_seen()}};
  j["stop_events"] = nlohmann::json::array();
  for (const auto& s : stops) j["stop_events"].push_back({{"detect_ms", s.detect_ms}, {"zero_command_ms", s.zero_command_ms},
                                                    {"zero_ms", s.zero_ms}, {"qd_max_rad_s", s.qd_at_stop},
                                                    {"resume_ms", s.resume_ms}, {"max_tick_gap_ms", s.max_tick_gap_ms}});
  const auto& e = node.passivity().energy();
  j["passivity"] = {{"energy_in_J", e.in.sum()}, {"energy_out_J", e.out.sum()}, {"dissipated_J", node.passivity().dissipated_J()},
                    {"remote_energy_credited_J", node.passivity().remote_credit().credited_J().sum()},
                    {"remote_claim_capped_ticks", node.passivity().remote_credit().capped_ticks()}};
  nlohmann::json object_json = {{"source", o.object.ros2() ? "ros2 tracker" : "slave backend"}};
  tracker.report(std::cerr, object_json);
  j["object"] = object_json;
  const auto& ss = slave.state();
  j["final"] = {{"object_grasped", ss.object_grasped}, {"object_z_m", ss.base_T_object.translation().z()},
                {"q_rad", std::vector<double>(ss.q.data(), ss.q.data() + robot.nq)}};
  if (recording) {
    recording->finish();
    recording->print(std::cerr);
    j["recording"] = recording->to_json();
  }
  const std::string text = j.dump(2);
  if (!o.common.summary_file.empty()) std::ofstream(o.common.summary_file) << text << "\n";
  std::cout << text << std::endl;
  if (recording && !recording->error().empty()) {
    std::fprintf(stderr, "nudge slave: error: %s\n", recording->error().c_str());
    return 1;
  }
  return 0;
}

}  // namespace

static nudge::app::Registrar reg{"slave", "robot side over DDS: shared-control law + slave, cues back to the master",
                                 [](CLI::App& sub) -> nudge::app::Runner {
                                   auto o = std::make_shared<SlaveOptions>();
                                   nudge::net::app::add_common_options(sub, o->common);
                                   nudge::app::add_slave_options(sub, o->slave);
                                   nudge::app::add_object_options(sub, o->object, "sim",
                                                                  "the slave backend's own object pose: the simulation's for kinematic and mujoco");
                                   nudge::app::add_record_options(sub, o->record);
                                   sub.add_option("--exit-idle", o->exit_idle_s,
                                                  "exit once commands have stopped for this long (s; 0: never)");
                                   sub.add_option("--ros-namespace", o->common.dds.ros_namespace,
                                                  "publish joints on rt/<ns>/joint_states");
                                   sub.add_option("--joint-states-every", o->common.dds.joint_states_decimation,
                                                  "publish rt/joint_states every N ticks (0: off)");
                                   sub.add_option("--tf-every", o->common.dds.tf_decimation,
                                                  "publish /tf and /nudge/guidance every N ticks (0: off)");
                                   return [o]() { return run_slave(*o); };
                                 }};

#else
static nudge::app::Registrar reg{"slave", "robot side over DDS (not built: needs Cyclone DDS)",
                                 [](CLI::App&) -> nudge::app::Runner {
                                   return []() {
                                     std::cerr << "nudge slave: error: built without DDS (NUDGE_WITH_DDS / cyclonedds-dev)\n";
                                     return 1;
                                   };
                                 }};
#endif
