#pragma once
// Shared pieces of `nudge master` and `nudge slave` (CLI options, the 1 kHz runner, the
// configuration they both read). Part of the program, not of the installed library (it uses
// CLI11 and signal handlers); included by apps/nudge/cmd_{master,slave}.cpp.
#include <CLI/CLI.hpp>
#include <sys/resource.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <chrono>
#include <csignal>
#include <functional>
#include <mutex>
#include <random>
#include <string>
#include <string_view>
#include <thread>
#include <utility>

#include "nudge/config/reader.hpp"
#include "nudge/control/condition.hpp"
#include "nudge/net/nodes.hpp"
#include "nudge/net/transport.hpp"
#include "nudge/runtime/rt_setup.hpp"
#include "nudge/sim/robot.hpp"
#include "nudge/sim/scene.hpp"
#include "nudge/sim/trial.hpp"
#include "robot_args.hpp"

namespace nudge::net::app {

struct CommonOptions {
  DdsOptions dds;
  LinkParams link;
  PassivityParams passivity;
  std::string config_file;       // trial YAML: its control:, robot: and scene: sections are used
  nudge::app::RobotArgs robot;   // --robot/--base/--tip, over the configuration's robot:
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
  sub.add_option("--partition", o.dds.partition, "DDS partition of the link (default: none, the one ROS 2 uses; a name isolates the pair)");
  sub.add_option("--iface", o.dds.network_interface, "network interface name or address for DDS (default: Cyclone's choice)");
  sub.add_option("--peer", o.dds.peers, "unicast discovery peer (repeatable); disables multicast");
  sub.add_option("--security", o.dds.security_dir,
                 "DDS Security: this node's folder made by `nudge keys` (identity, permissions, CA); docs/security.md");
  sub.add_flag("--insecure", o.dds.insecure,
               "run without DDS Security on a network other than loopback (anyone on it can command the robot)");
  sub.add_option("--config", o.config_file, "trial YAML (its control:, robot: and scene: sections)")->check(CLI::ExistingFile);
  nudge::app::add_robot_options(sub, o.robot);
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
  (void)nudge::app::robot_spec(o.robot, sim::RobotSpec{});  // a usage error before any network setup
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

// Also sets the link's sender period to the control period (both sides tick at it).
inline Config read_config(CommonOptions& o) {
  Config c;
  c.condition = control::parse_condition(o.condition);
  if (!o.config_file.empty()) {
    // The same reader as trial and study: the robot: section counts, unknown sections are errors.
    const sim::TrialConfig t = sim::load_trial_config(o.config_file);
    c.control = t.control;
    c.scene = t.scene;
  }
  nudge::app::apply_robot(o.robot, c.scene);
  o.link.sender_period_s = c.control.common.dt_s;
  o.link.validate();
  return c;
}

// CPU time of this process so far (all threads), for --summary: the cost of DDS Security.
inline double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

inline std::string hex_session(std::uint64_t s) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(s));
  return b;
}

inline std::string alarm_text(std::uint32_t a) {
  std::string t;
  auto add = [&](std::uint32_t bit, const char* what) {
    if (a & bit) t += (t.empty() ? "" : ", ") + std::string(what);
  };
  add(kAlarmForeignSender, "samples from another sender refused");
  add(kAlarmSequenceJump, "impossible sequence jumps refused");
  add(kAlarmNotCommander, "the slave follows another master");
  add(kAlarmTakenOver, "commander taken over");
  return t;
}

// The link's counters for --summary (both sides).
inline nlohmann::json link_json(const EndpointStatus& s) {
  const StreamStats& in = s.incoming;
  return {{"accepted", in.accepted}, {"lost", in.lost}, {"duplicates", in.duplicates}, {"reordered", in.reordered},
          {"foreign", in.foreign}, {"jumps", in.jumps}, {"sessions", in.sessions}, {"takeovers", in.takeovers},
          {"releases", in.releases}, {"invalid", s.invalid}, {"not_commander", s.not_commander},
          {"unacknowledged", s.unacknowledged}, {"matched_writers", s.matched_writers},
          {"matched_readers", s.matched_readers}, {"arm_mismatch", s.arm_mismatch},
          {"version_mismatch", s.version_mismatch}};
}

// The arm this side drives, as its endpoint announces it (sim::arm_identity).
inline LinkArm link_arm(const sim::Scene& scene, int nq) {
  const sim::ArmIdentity id = sim::arm_identity(scene.robot, nq);
  return {id.fingerprint, id.description};
}

// Why the peer's samples are refused as a whole (another arm, another protocol), or "".
inline std::string peer_refusal(const EndpointStatus& s, const char* peer, const LinkArm& own) {
  if (s.arm_mismatch > 0)
    return std::string("the ") + peer + " drives another arm: " + peer + " " + s.peer_arm_name + "; this side " +
           own.name + ". Give both the same --robot/--base/--tip (or the same robot: section)";
  if (s.version_mismatch > 0)
    return std::string("the ") + peer + " speaks nudge link protocol " + std::to_string(s.peer_version) +
           ", this side " + std::to_string(kProtocolVersion) + ": run the same nudge version on both";
  return "";
}

// Master, before its loop: waits (bounded) until the slave's states pass the endpoint's arm
// and protocol checks (a state reached the link gate) or fail them. Returns the refusal, or
// "" (passed, or no verdict within timeout_s: then the loop runs and the alarm monitor
// reports whatever comes).
template <class Endpoint>
std::string wait_for_peer_checks(const Endpoint& ep, const char* peer, const LinkArm& own, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    const EndpointStatus s = ep.status();
    std::string why = peer_refusal(s, peer, own);
    if (!why.empty()) return why;
    if (s.incoming.accepted + s.incoming.foreign + s.unacknowledged + s.not_commander > 0) return "";
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return "";
}

// Releases the link at the end of a master's run: a few release commands, 1 ms apart (best
// effort: a lost one leaves the slave stopped by staleness and bound, so that another
// master then needs --take-over).
template <class Node, class Endpoint>
void release_link(Node& node, Endpoint& ep, int count = 20) {
  CommandMsg cmd;
  for (int i = 0; i < count; ++i) {
    node.release_command(steady_now_ns(), cmd);
    ep.publish(cmd);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // let the writer thread send them
}

// Prints the link's alarms on stderr while the loop runs (its own thread, never the 1 kHz
// tick): refused senders and sequence jumps on this side, a slave that follows another
// master, take-overs, and the alarms the other side reports. At most one line per kind and
// second; the counts go to --summary.
template <class Endpoint>
class AlarmMonitor {
 public:
  // own: this side's arm, named in the report of a peer driving another.
  AlarmMonitor(const Endpoint& ep, const char* role, LinkArm own = {})
      : ep_(ep), role_(role), own_(std::move(own)), thread_([this] { run(); }) {}
  ~AlarmMonitor() {
    {
      std::lock_guard l(m_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  AlarmMonitor(const AlarmMonitor&) = delete;
  AlarmMonitor& operator=(const AlarmMonitor&) = delete;
  std::uint64_t alarm_lines() const { return lines_.load(); }
  std::uint32_t peer_alarms_seen() const { return peer_seen_.load(); }

 private:
  void run() {
    using clock = std::chrono::steady_clock;
    std::uint64_t foreign = 0, jumps = 0, not_cmd = 0, takeovers = 0, refused = 0, invalid = 0;
    clock::time_point last[7] = {};
    std::unique_lock l(m_);
    while (!cv_.wait_for(l, std::chrono::milliseconds(100), [this] { return stop_; })) {
      const EndpointStatus s = ep_.status();
      const auto now = clock::now();
      auto report = [&](int kind, std::uint64_t& seen, std::uint64_t count, const std::string& text) {
        if (count <= seen) return;
        if (last[kind] != clock::time_point{} && now - last[kind] < std::chrono::seconds(1)) return;
        seen = count;
        last[kind] = now;
        ++lines_;
        std::fprintf(stderr, "nudge %s: ALARM: %s\n", role_, text.c_str());
      };
      const StreamStats& in = s.incoming;
      report(0, foreign, in.foreign,
             std::to_string(in.foreign) + " samples from another sender refused (" +
                 (in.foreign_session == in.bound_session
                      ? "this link's session " + hex_session(in.bound_session) + " through another DDS writer: a copied session"
                      : "session " + hex_session(in.foreign_session) + "; bound to " + hex_session(in.bound_session)) +
                 ")");
      report(1, jumps, in.jumps, std::to_string(in.jumps) + " samples with an impossible sequence jump refused");
      report(2, not_cmd, s.not_commander,
             "the slave follows another master (session " + hex_session(s.other_commander) + "), not this one (" +
                 std::to_string(s.not_commander) + " states refused); a stopped slave is taken over with --take-over");
      report(3, takeovers, in.takeovers, "link taken over by session " + hex_session(in.bound_session));
      const char* peer = std::string_view(role_) == "master" ? "slave" : "master";
      report(5, refused, s.arm_mismatch + s.version_mismatch,
             std::to_string(s.arm_mismatch + s.version_mismatch) + " samples refused: " + peer_refusal(s, peer, own_));
      report(6, invalid, s.invalid,
             std::to_string(s.invalid) + " invalid samples dropped (corrupt, or a peer of a nudge older than link protocol " +
                 std::to_string(kProtocolVersion) + ")");
      if (s.peer_alarms != 0) {
        peer_seen_.fetch_or(s.peer_alarms);
        if (last[4] == clock::time_point{} || now - last[4] >= std::chrono::seconds(1)) {
          last[4] = now;
          ++lines_;
          std::fprintf(stderr, "nudge %s: ALARM: the other side reports: %s\n", role_, alarm_text(s.peer_alarms).c_str());
        }
      }
    }
  }
  const Endpoint& ep_;
  const char* role_;
  LinkArm own_;
  std::mutex m_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::atomic<std::uint64_t> lines_{0};
  std::atomic<std::uint32_t> peer_seen_{0};
  std::thread thread_;
};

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
