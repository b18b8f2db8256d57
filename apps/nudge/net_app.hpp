#pragma once
// Shared pieces of `nudge master` and `nudge slave` (CLI options, the 1 kHz runner, the
// configuration they both read). Part of the program, not of the installed library (it uses
// CLI11 and signal handlers); included by apps/nudge/cmd_{master,slave}.cpp.
#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdio>
#include <chrono>
#include <csignal>
#include <functional>
#include <random>
#include <string>
#include <thread>

#include "nudge/config/reader.hpp"
#include "nudge/control/condition.hpp"
#include "nudge/net/nodes.hpp"
#include "nudge/net/transport.hpp"
#include "nudge/runtime/rt_setup.hpp"
#include "nudge/sim/scene.hpp"

namespace nudge::net::app {

struct CommonOptions {
  DdsOptions dds;
  LinkParams link;
  PassivityParams passivity;
  std::string config_file;       // YAML with control: and scene: sections
  std::string condition = "S+PV";
  double duration_s = 0.0;       // 0: until SIGINT/SIGTERM
  double wait_peer_s = 30.0;
  std::string summary_file;      // JSON summary at exit
  double stale_ms = 5.0;
  bool no_passivity = false;
  runtime::RtOptions rt;         // for the thread that runs the 1 kHz loop
};

inline void add_common_options(CLI::App& sub, CommonOptions& o) {
  sub.add_option("--domain", o.dds.domain_id, "DDS domain id (selects the pair, with --partition)")->check(CLI::Range(0, 232));
  sub.add_option("--partition", o.dds.partition, "DDS partition of the nudge topics");
  sub.add_option("--iface", o.dds.network_interface, "network interface name or address for DDS (default: Cyclone's choice)");
  sub.add_option("--peer", o.dds.peers, "unicast discovery peer (repeatable); disables multicast");
  sub.add_option("--config", o.config_file, "YAML configuration (control: and scene: sections)")->check(CLI::ExistingFile);
  sub.add_option("--condition", o.condition, "S+PV, S+VV, T+PV or T+VV");
  sub.add_option("--duration", o.duration_s, "run time in s (0: until interrupted)")->check(CLI::NonNegativeNumber);
  sub.add_option("--wait-peer", o.wait_peer_s, "give up if no peer is discovered within this time (s)")->check(CLI::NonNegativeNumber);
  sub.add_option("--stale-ms", o.stale_ms, "stream stale after this long without a fresh sample (ms)")->check(CLI::Range(1.0, 1000.0));
  sub.add_option("--resume-samples", o.link.resume_samples, "consecutive in-sequence samples needed to (re)start")->check(CLI::Range(1, 100000));
  sub.add_option("--summary", o.summary_file, "write a JSON summary here at exit");
  sub.add_flag("--no-passivity", o.no_passivity, "observe channel energy only, no passivity controller (for comparison)");
  sub.add_flag("--fifo", o.rt.sched_fifo, "SCHED_FIFO for the 1 kHz loop (needs CAP_SYS_NICE; refused: a warning)");
  sub.add_option("--priority", o.rt.fifo_priority, "SCHED_FIFO priority")->check(CLI::Range(1, 99));
  sub.add_option("--cpu", o.rt.cpu_affinity, "pin the 1 kHz loop to this CPU")->check(CLI::Range(0, 1023));
  sub.add_flag("--mlock", o.rt.lock_memory, "lock the process's memory (mlockall)");
}

// Applies the real-time options to the calling thread (the one that then calls
// run_periodic). A refused option is a warning on stderr; the report goes in the summary.
inline runtime::RtSetupReport apply_loop_rt(const CommonOptions& o, const char* role) {
  runtime::RtSetupReport r = runtime::apply_rt_options(o.rt);
  if (!r.messages.empty()) std::fprintf(stderr, "nudge %s: warning: real-time options not applied: %s\n", role, r.messages.c_str());
  return r;
}

inline nlohmann::json rt_json(const runtime::RtSetupReport& r) {
  return {{"sched_fifo", r.sched_fifo}, {"affinity", r.affinity}, {"memory_locked", r.memory_locked},
          {"messages", r.messages}};
}

inline void finish_common(CommonOptions& o) {
  o.link.stale_after_s = o.stale_ms * 1e-3;
  o.passivity.enabled = !o.no_passivity;
  o.link.validate();
  o.dds.validate();
}

struct Config {
  control::ControlSettings control = control::default_control_settings();
  sim::Scene scene = sim::default_scene();
  control::Condition condition;
};

inline Config read_config(const CommonOptions& o) {
  Config c;
  c.condition = control::parse_condition(o.condition);
  if (!o.config_file.empty()) {
    config::Reader root = config::Reader::from_file(o.config_file);
    if (root.has("control")) {
      config::Reader s = root.section("control");
      c.control = control::read_control_settings(s);
      s.finish();
    }
    if (root.has("scene")) {
      config::Reader s = root.section("scene");
      c.scene = sim::read_scene(s);
      s.finish();
    }
  }
  return c;
}

inline std::uint64_t random_session() {
  std::random_device rd;
  std::uint64_t s = 0;
  while (s == 0) s = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  return s;
}

inline std::atomic<bool>& stop_flag() {
  static std::atomic<bool> f{false};
  return f;
}

// Runs tick(now_ns) every period on absolute deadlines until it returns false, the
// duration ends or SIGINT/SIGTERM. Returns the number of ticks. A tick that wakes late does
// not start a catch-up burst: the deadlines it missed are skipped (phase kept), so the
// CommandGuard's rate limits and the stop ramp keep their meaning in wall time (a burst of
// back-to-back ticks would turn the 3 ms stop ramp into a step).
inline std::uint64_t run_periodic(double period_s, double duration_s, const std::function<bool(std::int64_t)>& tick) {
  std::signal(SIGINT, [](int) { stop_flag().store(true); });
  std::signal(SIGTERM, [](int) { stop_flag().store(true); });
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(period_s * 1e9));
  auto next = std::chrono::steady_clock::now();
  const auto end = next + std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(duration_s));
  std::uint64_t n = 0;
  while (!stop_flag().load(std::memory_order_relaxed)) {
    const auto now = std::chrono::steady_clock::now();
    if (duration_s > 0.0 && now >= end) break;
    ++n;
    if (!tick(steady_now_ns())) break;
    next += period;
    const auto after = std::chrono::steady_clock::now();
    if (after > next) next += ((after - next) / period + 1) * period;  // skip the missed deadlines
    std::this_thread::sleep_until(next);
  }
  return n;
}

}  // namespace nudge::net::app
