// `nudge loop`: runs the real-time control loop headless for a while with a master device
// and prints the loop's jitter and counters (docs/runtime.md).
//
//   nudge loop --duration 30 --device sim [--condition S+PV] [--json out.json]
//   nudge loop --operator [--subject-seed N] [--trial-seed N] [--config trial.yaml]
//              [--slave kinematic|mujoco] [--true-pose]
//   nudge loop ... --record run.mcap [--record-compression zstd|lz4|none]
//
// With --operator the simulated operator (sim::VirtualOperator) holds the simulated master
// through devices::OperatorHand, the controller sees the block through the offline trials'
// camera model (sim::SimulatedCamera; --true-pose: the true pose), and a whole trial runs
// through the real-time loop at 1 kHz wall clock; the run ends once the block is lifted and
// held for scene.lift_hold_s (the reported lift time is lift-off).
//
// --object-source ros2: the controller sees the object pose a ROS 2 tracker publishes
// (geometry_msgs/PoseStamped, ros2::Ros2ObjectSource, docs/ros2.md) instead: --ros2-object-topic,
// --ros2-object-frame, --object-option KEY=VALUE for the rest (domain, interface, base_T_tracker,
// stale_after_s, ...). It waits connect_timeout_s (10 s) for a first pose.
//
// With --record every tick goes to an MCAP file as ROS 2 messages (docs/recording.md): this
// thread drains the loop's log ring into the recorder, whose own thread writes the file.
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "command.hpp"
#include "object_args.hpp"
#include "ros2_topics_args.hpp"
#include "nudge/control/condition.hpp"
#include "nudge/devices/backends.hpp"
#include "nudge/devices/sim_operator.hpp"
#include "nudge/runtime/loop.hpp"
#include "nudge/sim/camera.hpp"
#include "nudge/sim/scene.hpp"
#include "nudge/sim/trial.hpp"
#include "nudge/slaves/slaves.hpp"
#include "record_args.hpp"
#include "robot_args.hpp"
#include "seed.hpp"
#include "slave_args.hpp"

namespace {

struct LoopOptions {
  double seconds = 10.0;
  std::string device = "sim";
  std::vector<std::string> device_options;  // KEY=VALUE, the backend's (docs/devices.md)
  std::string condition = "S+PV";
  std::string json;
  double hand_force_N = 0.0;  // sim device: sinusoidal hand push along x (0: handle at rest)
  bool fifo = false, mlock = false;
  int priority = 80, cpu = -1;
  double watchdog_ms = 10.0;
  bool quiet = false;
  // Simulated operator trial (--operator).
  bool op = false;
  std::uint64_t subject_seed = 0;  // 0: the mean subject
  std::uint64_t trial_seed = 1;
  std::string config;              // trial YAML (control, scene, operator, master, trial)
  nudge::app::SlaveArgs slave;
  bool true_pose = false;
  // Object pose source: sim (the simulated camera with --operator, else the true pose) or ros2.
  nudge::app::ObjectArgs object;
  nudge::app::RobotArgs robot;
  nudge::app::RecordArgs record;
  nudge::app::Ros2TopicsArgs ros2_topics;
};

nlohmann::json to_json(const nudge::runtime::TimingSummary& s) {
  return {{"count", s.count},   {"min_us", s.min_us}, {"median_us", s.median_us}, {"p99_us", s.p99_us},
          {"p999_us", s.p999_us}, {"max_us", s.max_us}, {"mean_us", s.mean_us}};
}

int run_loop(const LoopOptions& o) {
  namespace rt = nudge::runtime;
  if (!(o.seconds > 0.0) || o.seconds > 24 * 3600) throw std::invalid_argument("--duration must be in (0, 86400]");
  const auto condition = nudge::control::parse_condition(o.condition);
  if (o.op && o.device != "sim") throw std::invalid_argument("--operator drives the simulated master: use --device sim");
  nudge::app::check_object_args(o.object);
  if (o.object.ros2() && o.true_pose)
    throw std::invalid_argument("--true-pose and --object-source ros2 exclude each other");

  nudge::sim::TrialConfig tcfg =
      o.config.empty() ? nudge::sim::default_trial_config() : nudge::sim::load_trial_config(o.config);
  nudge::app::apply_robot(o.robot, tcfg.scene);
  const auto& settings = tcfg.control;
  const auto& scene = tcfg.scene;
  const auto robot = nudge::sim::scene_robot(scene);
  // Opened before anything runs: a bad path fails here, not after the trial.
  std::optional<nudge::app::LoopRecording> recording;
  if (!o.record.path.empty()) recording.emplace(o.record, robot);
#if NUDGE_HAVE_NET
  // --ros2-topics: made before the loop (a bad option or a refused network fails here). The
  // arm's driver publishes /joint_states with --slave ros2, so nudge does not.
  std::optional<nudge::app::LoopRos2Topics> ros2_topics;
  if (o.ros2_topics.on) ros2_topics.emplace(o.ros2_topics, robot, scene.robot.urdf, o.slave.backend != "ros2");
#else
  if (o.ros2_topics.on) throw std::invalid_argument("--ros2-topics: this build has no DDS (module net)");
#endif
  if (!o.ros2_topics.on && !o.ros2_topics.options.empty())
    throw std::invalid_argument("--ros2-topics-option needs --ros2-topics");
  auto log_sink = [&](const rt::LogRecord& r) {
    if (recording) recording->push(r);
#if NUDGE_HAVE_NET
    if (ros2_topics) ros2_topics->push(r);
#endif
  };
  // The backend's constraint costs (MuJoCo: the table proximity) are cues too.
  nudge::slaves::SlaveSetup setup = nudge::slaves::make_slave(o.slave.backend, robot, scene, nudge::app::backend_options(o.slave));
  nudge::hw::Slave& slave = setup.reset_home(scene);
  nudge::sim::LiftDetector lift(scene);  // lifted and held for scene.lift_hold_s
  auto controller = nudge::control::make_controller(robot, settings, condition);

  auto device = o.device == "sim" ? std::make_unique<nudge::devices::SimMasterDevice>(tcfg.master)
                                  : nudge::devices::make_master_device(o.device);
  nudge::hw::DeviceConfig dcfg = device->default_config();
  dcfg.period_s = settings.common.dt_s;
  dcfg.options = nudge::app::parse_device_options(o.device_options);
  device->configure(dcfg);
  auto* sim_dev = dynamic_cast<nudge::devices::SimMasterDevice*>(device.get());

  // The simulated operator and the camera (only with --operator).
  nudge::sim::Subject subject = o.subject_seed == 0 ? nudge::sim::default_subject()
                                                     : nudge::sim::draw_subject(tcfg.population, o.subject_seed);
  subject.seed = o.subject_seed;
  std::unique_ptr<nudge::sim::VirtualOperator> op;
  std::unique_ptr<nudge::devices::OperatorHand> hand;
  std::unique_ptr<nudge::sim::SimulatedCamera> camera;
  if (o.op) {
    op = std::make_unique<nudge::sim::VirtualOperator>(subject, scene, settings, condition, tcfg.master, o.trial_seed);
    hand = std::make_unique<nudge::devices::OperatorHand>(*op, slave);
    sim_dev->set_hand_model(hand.get());
    if (!o.true_pose && !o.object.ros2())
      camera = std::make_unique<nudge::sim::SimulatedCamera>(scene.sensor, o.trial_seed, subject.seed);
  }
  // Waits connect_timeout_s for a first pose: a silent tracker fails here, naming the topic.
  nudge::app::ObjectTracker tracker(o.object);
  nudge::hw::ObjectPoseSource* object_source = tracker.source() ? tracker.source() : camera.get();
  const char* object_pose = o.object.ros2()            ? "ros2 tracker"
                            : o.op                     ? (o.true_pose ? "true" : "simulated camera")
                                                       : "true";
  device->activate();

  rt::LoopConfig lcfg;
  lcfg.period_s = settings.common.dt_s;
  lcfg.watchdog_timeout_s = o.watchdog_ms * 1e-3;
  lcfg.sched_fifo = o.fifo;
  lcfg.fifo_priority = o.priority;
  lcfg.cpu_affinity = o.cpu;
  lcfg.lock_memory = o.mlock;
  rt::ControlLoop loop(controller, slave, *device, lcfg);
  loop.set_extra_cost(setup.extra_cost.get());
  if (hand) hand->attach(&loop.output());
  loop.set_object_source(object_source);

  if (!o.quiet)
    std::cout << "nudge loop: " << o.seconds << " s, device " << o.device << (o.op ? " + simulated operator" : "")
              << ", condition " << o.condition << ", slave " << slave.name() << ", period " << lcfg.period_s * 1e3
              << " ms" << (o.op || o.object.ros2() ? std::string(", object pose: ") + object_pose : "") << "\n";
  loop.start();
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t logged = 0;
  rt::LoopSnapshot snap;
  double next_print = 1.0;
  bool lifted = false, grasped = false;
  double t_lift_s = -1.0, t_grasp_s = -1.0;
  std::uint64_t lift_tick = 0;
  bool latched_seen = false;
  while (true) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (sim_dev && !o.op && o.hand_force_N != 0.0) {
      nudge::devices::HandInput h;
      h.tau_h[0] = o.hand_force_N * std::sin(2.0 * M_PI * 0.25 * t);
      sim_dev->push_hand_input(h);
    }
    logged += loop.drain_log(log_sink);
    const bool fresh_snap = loop.snapshot(snap);
    if (fresh_snap && rt::is_latched(snap.mode) && !latched_seen) {
      latched_seen = true;
      std::cout << "  t=" << t << " s  " << rt::to_string(snap.mode) << ": " << rt::to_string(snap.stall_reason)
                << (snap.stall_joint >= 0 ? " joint " + std::to_string(snap.stall_joint + 1) : std::string())
                << (snap.table_contact ? " (table contact)" : "") << (snap.object_grasped ? " (grasped)" : "")
                << "; latched (no acknowledgement from this command)\n";
    }
    if (o.op && fresh_snap) {
      if (snap.object_grasped && !grasped) {
        grasped = true;
        t_grasp_s = t;
      }
      const bool was_down = lift.state() == nudge::sim::LiftDetector::State::kDown;
      const auto st = lift.update(t, snap.object_grasped, snap.base_T_object.translation().z());
      if (was_down && st != nudge::sim::LiftDetector::State::kDown) lift_tick = snap.tick;  // lift-off
      if (st == nudge::sim::LiftDetector::State::kHeld) {
        lifted = true;
        t_lift_s = lift.t_lift_s();
      }
    }
    if (!o.quiet && t >= next_print) {
      const auto p = loop.period_histogram().summary();
      std::cout << "  t=" << static_cast<int>(t) << " s  mode " << rt::to_string(snap.mode) << "  ticks "
                << snap.counters.ticks << "  period median " << p.median_us << " us  p99 " << p.p99_us
                << " us  max " << p.max_us << " us";
      if (o.op) std::cout << "  distance " << snap.distance_m << " m" << (snap.object_grasped ? "  grasped" : "");
      std::cout << "\n";
      next_print += 1.0;
    }
    if (t >= o.seconds || lifted) break;
  }
  loop.stop();
  const auto device_counters = device->diagnostics();  // before deactivate(): see hw::MasterDevice
  device->deactivate();
  logged += loop.drain_log(log_sink);
  if (recording) recording->finish();

  const auto rep = rt::timing_report(loop);
  const auto& c = rep.counters;
  const auto& rr = loop.rt_report();
  std::cout << "period:        " << rt::to_string(rep.period) << "\n"
            << "period error:  " << rt::to_string(rep.period_error) << "\n"
            << "wake lateness: " << rt::to_string(rep.lateness) << "\n"
            << "tick compute:  " << rt::to_string(rep.compute) << "\n"
            << "ticks " << c.ticks << "  overruns " << c.overruns << "  skipped periods " << c.skipped_periods
            << "  watchdog trips " << c.watchdog_trips << "  slave stalls " << c.slave_stalls
            << "  check rejections " << c.check_rejections << "  log drops " << c.log_drops << "\n"
            << "periods > 2 ms: " << loop.period_histogram().count_above(2'000'000)
            << "  > 5 ms: " << loop.period_histogram().count_above(5'000'000) << "\n";
  if (!rr.messages.empty()) std::cout << "real-time setup: " << rr.messages << "\n";
  nlohmann::json device_json = nlohmann::json::object();
  if (!device_counters.empty()) {
    std::cout << "device " << o.device << ":";
    for (const auto& [k, v] : device_counters) {
      std::cout << " " << k << " " << v;
      device_json[k] = v;
    }
    std::cout << "\n";
  }
  nlohmann::json object_json = {{"source", object_pose}};
  tracker.report(std::cout, object_json);
  if (recording) recording->print(std::cout);
  nlohmann::json trial;
  if (o.op) {
    // Read after stop(): the operator lives on the loop thread.
    trial = {{"lifted", lifted},
             {"grasped", grasped},
             {"t_grasp_wall_s", t_grasp_s},
             {"t_lift_wall_s", t_lift_s},
             {"lift_tick", lift_tick},
             {"operator_time_s", hand->time_s()},
             {"grasp_attempts", op->grasp_attempts()},
             {"submovements", op->submovements()},
             {"clutches", op->clutches()},
             {"subject_seed", o.subject_seed},
             {"trial_seed", o.trial_seed},
             {"object_pose", object_pose},
             {"camera_samples", camera ? camera->samples() : 0}};
    std::cout << "trial: " << (lifted ? "lifted" : "not lifted") << " (grasp at " << t_grasp_s << " s, lift at "
              << t_lift_s << " s wall clock; operator time " << hand->time_s() << " s), " << op->grasp_attempts()
              << " grasp attempts, " << op->submovements() << " submovements\n";
  }
  if (!o.json.empty()) {
    nlohmann::json j = {{"seconds", o.seconds},
                        {"device", o.device},
                        {"device_counters", device_json},
                        {"condition", o.condition},
                        {"slave", std::string(slave.name())},
                        {"robot", {{"name", robot.name}, {"nq", robot.nq}, {"spec", scene.robot.describe()}}},
                        {"period_s", lcfg.period_s},
                        {"sched_fifo", rr.sched_fifo},
                        {"memory_locked", rr.memory_locked},
                        {"affinity", rr.affinity},
                        {"period", to_json(rep.period)},
                        {"period_error", to_json(rep.period_error)},
                        {"lateness", to_json(rep.lateness)},
                        {"compute", to_json(rep.compute)},
                        {"ticks", c.ticks},
                        {"overruns", c.overruns},
                        {"skipped_periods", c.skipped_periods},
                        {"watchdog_trips", c.watchdog_trips},
                        {"slave_stalls", c.slave_stalls},
                        {"check_rejections", c.check_rejections},
                        {"log_records", logged},
                        {"log_drops", c.log_drops}};
    if (o.op) j["trial"] = trial;
    j["object"] = object_json;
    if (recording) j["record"] = recording->to_json();
#if NUDGE_HAVE_NET
    if (ros2_topics)
      j["ros2_topics"] = {{"offered", ros2_topics->counters().offered}, {"published", ros2_topics->counters().published}};
#endif
    std::ofstream(o.json) << j.dump(2) << "\n";
  }
  if (recording && !recording->error().empty()) throw std::runtime_error(recording->error());
  if (c.check_rejections != 0) return 2;
  return o.op && !lifted ? 3 : 0;
}

nudge::app::Registrar reg{"loop", "Run the 1 kHz control loop headless and print its jitter", [](CLI::App& sub) {
                            auto o = std::make_shared<LoopOptions>();
                            nudge::app::deprecated_alias(sub, "--seconds", sub.add_option("--duration", o->seconds, "How long to run (s)"));
                            sub.add_option("--device", o->device, nudge::app::device_help());
                            sub.add_option("--device-option", o->device_options,
                                           "KEY=VALUE for the device backend, repeated (docs/devices.md)");
                            sub.add_option("--condition", o->condition, "S+PV, S+VV, T+PV or T+VV");
                            sub.add_option("--json", o->json, "Write the timing report to this file");
                            sub.add_option("--hand-force", o->hand_force_N,
                                           "sim device: 0.25 Hz sinusoidal hand push along x (N)");
                            sub.add_flag("--fifo", o->fifo, "SCHED_FIFO for the loop thread (off: measured worse here)");
                            sub.add_option("--priority", o->priority, "SCHED_FIFO priority");
                            sub.add_option("--cpu", o->cpu, "Pin the loop thread to this CPU");
                            sub.add_flag("--mlock", o->mlock, "Lock the process's memory (mlockall)");
                            sub.add_option("--watchdog-ms", o->watchdog_ms, "Master input timeout (ms)");
                            sub.add_flag("--operator", o->op,
                                         "sim device: the simulated operator performs a trial (ends at lift-off)");
                            sub.add_option("--subject-seed", o->subject_seed, "--operator: subject (0: the mean subject)")->check(nudge::app::seed_validator());
                            sub.add_option("--trial-seed", o->trial_seed, "--operator: trial seed (operator and camera noise)")->check(nudge::app::seed_validator());
                            sub.add_option("--config", o->config, "Trial YAML (control, scene, operator, master, trial)");
                            nudge::app::add_slave_options(sub, o->slave);
                            nudge::app::add_robot_options(sub, o->robot);
                            nudge::app::add_record_options(sub, o->record);
                            nudge::app::add_ros2_topics_options(sub, o->ros2_topics);
                            sub.add_flag("--true-pose", o->true_pose, "--operator: the controller sees the true object pose");
                            nudge::app::add_object_options(sub, o->object, "sim",
                                                           "the simulated camera with --operator, else the true pose");
                            return [o]() -> int { o->quiet = nudge::app::quiet(); return run_loop(*o); };
                          }};

}  // namespace
