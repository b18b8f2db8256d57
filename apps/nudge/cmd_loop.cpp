// `nudge loop`: runs the real-time control loop headless for a while with a master device
// and prints the loop's jitter and counters (docs/runtime.md).
//
//   nudge loop --seconds 30 --device sim [--condition S+PV] [--json out.json]
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "command.hpp"
#include "nudge/control/condition.hpp"
#include "nudge/devices/master_device.hpp"
#include "nudge/runtime/loop.hpp"
#if NUDGE_HAVE_SIM
#include "nudge/sim/kinematic_slave.hpp"
#include "nudge/sim/scene.hpp"
#endif

namespace {

struct LoopOptions {
  double seconds = 10.0;
  std::string device = "sim";
  std::string condition = "S+PV";
  std::string json;
  double hand_force_N = 0.0;  // sim device: sinusoidal hand push along x (0: handle at rest)
  bool fifo = false, mlock = false;
  int priority = 80, cpu = -1;
  double watchdog_ms = 10.0;
  bool quiet = false;
};

// Without the sim module: q += q̇ dt, so the loop can still be timed.
class IntegratorSlave final : public nudge::sim::Slave {
 public:
  std::string_view name() const override { return "integrator"; }
  void reset(const nudge::JointVec& q0, const nudge::Pose& o) override {
    s_ = {};
    s_.q = q0;
    s_.base_T_object = o;
  }
  nudge::sim::SlaveStatus step(const nudge::sim::SlaveCommand& c, double dt) noexcept override {
    s_.qd = c.qd;
    s_.q += c.qd * dt;
    s_.t_s += dt;
    return nudge::sim::SlaveStatus::kOk;
  }
  const nudge::sim::SlaveState& state() const noexcept override { return s_; }

 private:
  nudge::sim::SlaveState s_;
};

nlohmann::json to_json(const nudge::runtime::TimingSummary& s) {
  return {{"count", s.count},   {"min_us", s.min_us}, {"median_us", s.median_us}, {"p99_us", s.p99_us},
          {"p999_us", s.p999_us}, {"max_us", s.max_us}, {"mean_us", s.mean_us}};
}

int run_loop(const LoopOptions& o) {
  namespace rt = nudge::runtime;
  if (!(o.seconds > 0.0) || o.seconds > 24 * 3600) throw std::invalid_argument("--seconds must be in (0, 86400]");
  const auto condition = nudge::control::parse_condition(o.condition);
  const auto settings = nudge::control::default_control_settings();

#if NUDGE_HAVE_SIM
  const auto scene = nudge::sim::default_scene();
  const auto robot = nudge::sim::scene_robot(scene);
  auto slave = std::make_unique<nudge::sim::KinematicSlave>(scene);
  slave->reset(scene.q_home, nudge::sim::object_rest_pose(scene));
#else
  const auto robot = nudge::model::viper850();
  auto slave = std::make_unique<IntegratorSlave>();
  const nudge::JointVec q_home = (nudge::JointVec() << -0.20, -1.58, 3.50, 0.0, 1.02, 0.0).finished();
  nudge::model::Data d;
  nudge::model::forward_kinematics(robot, q_home, d);
  nudge::Pose object = d.base_T_tool;
  object.translation() += d.base_T_tool.linear().col(2) * 0.35;
  slave->reset(q_home, object);
#endif
  auto controller = nudge::control::make_controller(robot, settings, condition);

  auto device = nudge::devices::make_master_device(o.device);
  rt::DeviceConfig dcfg = device->default_config();
  dcfg.period_s = settings.common.dt_s;
  device->configure(dcfg);
  device->activate();
  auto* sim_dev = dynamic_cast<nudge::devices::SimMasterDevice*>(device.get());

  rt::LoopConfig lcfg;
  lcfg.period_s = settings.common.dt_s;
  lcfg.watchdog_timeout_s = o.watchdog_ms * 1e-3;
  lcfg.sched_fifo = o.fifo;
  lcfg.fifo_priority = o.priority;
  lcfg.cpu_affinity = o.cpu;
  lcfg.lock_memory = o.mlock;
  rt::ControlLoop loop(controller, *slave, *device, lcfg);

  if (!o.quiet)
    std::cout << "nudge loop: " << o.seconds << " s, device " << o.device << ", condition " << o.condition
              << ", slave " << slave->name() << ", period " << lcfg.period_s * 1e3 << " ms\n";
  loop.start();
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t logged = 0;
  rt::LoopSnapshot snap;
  double next_print = 1.0;
  while (true) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (sim_dev && o.hand_force_N != 0.0) {
      nudge::devices::HandInput h;
      h.tau_h[0] = o.hand_force_N * std::sin(2.0 * M_PI * 0.25 * t);
      sim_dev->push_hand_input(h);
    }
    logged += loop.drain_log([](const rt::LogRecord&) {});  // a recorder would write these
    if (!o.quiet && t >= next_print) {
      loop.snapshot(snap);
      const auto p = loop.period_histogram().summary();
      std::cout << "  t=" << static_cast<int>(t) << " s  mode " << rt::to_string(snap.mode) << "  ticks "
                << snap.counters.ticks << "  period median " << p.median_us << " us  p99 " << p.p99_us
                << " us  max " << p.max_us << " us\n";
      next_print += 1.0;
    }
    if (t >= o.seconds) break;
  }
  loop.stop();
  device->deactivate();
  logged += loop.drain_log([](const rt::LogRecord&) {});

  const auto rep = rt::timing_report(loop);
  const auto& c = rep.counters;
  const auto& rr = loop.rt_report();
  std::cout << "period:        " << rt::to_string(rep.period) << "\n"
            << "period error:  " << rt::to_string(rep.period_error) << "\n"
            << "wake lateness: " << rt::to_string(rep.lateness) << "\n"
            << "tick compute:  " << rt::to_string(rep.compute) << "\n"
            << "ticks " << c.ticks << "  overruns " << c.overruns << "  skipped periods " << c.skipped_periods
            << "  watchdog trips " << c.watchdog_trips << "  check rejections " << c.check_rejections
            << "  log drops " << c.log_drops << "\n"
            << "periods > 2 ms: " << loop.period_histogram().count_above(2'000'000)
            << "  > 5 ms: " << loop.period_histogram().count_above(5'000'000) << "\n";
  if (!rr.messages.empty()) std::cout << "real-time setup: " << rr.messages << "\n";
  if (!o.json.empty()) {
    nlohmann::json j = {{"seconds", o.seconds},
                        {"device", o.device},
                        {"condition", o.condition},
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
                        {"check_rejections", c.check_rejections},
                        {"log_records", logged},
                        {"log_drops", c.log_drops}};
    std::ofstream(o.json) << j.dump(2) << "\n";
  }
  return c.check_rejections == 0 ? 0 : 2;
}

nudge::app::Registrar reg{"loop", "Run the 1 kHz control loop headless and print its jitter", [](CLI::App& sub) {
                            auto o = std::make_shared<LoopOptions>();
                            sub.add_option("--seconds", o->seconds, "How long to run (s)");
                            sub.add_option("--device", o->device, "Master device: sim, remote, spacemouse, gamepad");
                            sub.add_option("--condition", o->condition, "S+PV, S+VV, T+PV or T+VV");
                            sub.add_option("--json", o->json, "Write the timing report to this file");
                            sub.add_option("--hand-force", o->hand_force_N,
                                           "sim device: 0.25 Hz sinusoidal hand push along x (N)");
                            sub.add_flag("--fifo", o->fifo, "SCHED_FIFO for the loop thread (off: measured worse here)");
                            sub.add_option("--priority", o->priority, "SCHED_FIFO priority");
                            sub.add_option("--cpu", o->cpu, "Pin the loop thread to this CPU");
                            sub.add_flag("--mlock", o->mlock, "mlockall the process");
                            sub.add_option("--watchdog-ms", o->watchdog_ms, "Master input timeout (ms)");
                            sub.add_flag("--quiet", o->quiet, "Only the final report");
                            return [o]() -> int { return run_loop(*o); };
                          }};

}  // namespace
