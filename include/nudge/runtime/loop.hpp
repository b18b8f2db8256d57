#pragma once
// The 1 kHz control loop. One tick:
//
//   read master device (RT read)
//     -> watchdog (input older than the timeout, or missed reads -> stop the slave)
//     -> control::Controller::step       (its CommandGuard checks every command)
//     -> CommandCheck                    (defence in depth, right before the slave)
//     -> sim::Slave::step                (kinematic, physics, or a remote slave)
//     -> write master wrench (RT write)
//     -> publish a snapshot (triple buffer) and a log record (SPSC ring)
//
// ControlLoop::step(now_ns) runs exactly one tick and needs no thread, so tests drive it
// with a fake clock. start() runs it on its own thread with absolute-deadline sleeps on
// std::chrono::steady_clock. Nothing inside a tick allocates, locks, does I/O or throws.
//
// Watchdog: when the newest master sample is older than watchdog_timeout_s (device
// timestamp), invalid, or no read succeeded for that long, the loop enters kWatchdogStop:
// the controller gets a stop request (ControlInput::stop), so its CommandGuard ramps the
// command to rest within ControllerConfig::stop_time_s (default 3 ms), all joints together,
// and no cue is rendered. It leaves the stop only on fresh input, and without a jump: in
// position-velocity coupling the handle must first be back within resume_threshold of zero
// on the driven axes (kWaitingForNeutral); then the operator's input ramps in linearly over
// resume_ramp_s (kResuming), the guard accelerating from rest at the acceleration limits.
// Velocity-velocity coupling uses the current handle velocity only, so nothing accumulated
// during the stop is replayed. The loop also starts in kWaitingForInput/kWaitingForNeutral,
// so a handle held off-centre at start-up does not move the robot. A pause from the UI
// (kPaused) brakes gently instead (neutral master, no object: deceleration at the
// acceleration limits), since nothing is wrong.
//
// Slave monitor: after every Slave::step the loop checks that the slave is alive and
// follows its command (as a drive's following-error monitor does):
//   - heartbeat: SlaveState::t_s must change (advance, or restart); unchanged for
//     slave_heartbeat_timeout_s (wall time of the loop) -> stall;
//   - tracking (following error): a joint commanded faster than stall_qd_min_rad_s that
//     moves, in the commanded direction, less than stall_follow_fraction of its commanded
//     displacement for at least stall_timeout_s AND lags the commanded displacement by more
//     than stall_error_rad (per joint, restarted whenever it follows) -> stall. The time
//     bound debounces; the error bound keeps a joint held back briefly by a contact (a
//     grasped block on the table) from tripping at low speed;
//   - Slave::step returning kFault -> kFault (the slave said so).
// A stall (kSlaveStall) or fault (kFault) stops like the watchdog (stop ramp, zero master
// wrench, gripper kept) and LATCHES: a slave that stopped following is broken (link,
// drive, blocked joint) and with a zero command the loop cannot see whether the cause is
// gone, so resuming by itself would drive into it again and again. The operator
// acknowledges (acknowledge(), from any thread, or reset()); the acknowledgement is
// refused while the heartbeat is still stale or the measured joints are not finite.
// After an accepted one the normal resume rules apply (PV: neutral handle; ramp-in).
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "nudge/runtime/rt_setup.hpp"
#include "nudge/config/reader.hpp"
#include "nudge/control/controller.hpp"
#include "nudge/runtime/lockfree.hpp"
#include "nudge/runtime/master_device.hpp"
#include "nudge/runtime/object_sensor.hpp"
#include "nudge/runtime/timing.hpp"
#include "nudge/sim/slave.hpp"

namespace nudge::runtime {

TimeNs steady_now_ns() noexcept;

struct LoopConfig {
  double period_s = 1e-3;
  double watchdog_timeout_s = 0.010;  // master input older than this stops the slave
  double resume_ramp_s = 0.5;         // operator input ramps from 0 to 1 after a stop
  double resume_threshold_m = 0.01;   // PV: handle translation must be this close to 0 ...
  double resume_threshold_rad = 0.05; // ... and its rotation this close, on the driven axes
  bool hold_on_grasp = true;          // Controller::set_hold(true) once the slave grasps
  // Defence-in-depth check before Slave::step: relative tolerance on the limits the
  // controller's guard applies (model limits × velocity_scale, model acceleration limits).
  double check_tolerance = 1e-6;
  // Real-time thread options (threaded mode only). Off by default: measured worse on the
  // shared 2-core machines (docs/runtime.md). Failures are reported, not fatal.
  bool sched_fifo = false;
  int fifo_priority = 80;
  int cpu_affinity = -1;   // CPU index, -1: any
  bool lock_memory = false;  // mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t log_capacity = 1 << 14;  // log records (ticks) buffered between drains
  // Slave monitor (see the header comment).
  bool stall_detection = true;
  double slave_heartbeat_timeout_s = 0.010;  // SlaveState::t_s must advance within this
  double stall_timeout_s = 0.020;            // a commanded joint not following for this long
  double stall_qd_min_rad_s = 0.01;          // |q̇_cmd,i| above this counts as commanded
  double stall_follow_fraction = 0.1;        // following: moved >= this fraction of the command
  double stall_error_rad = 0.01;             // following error needed to trip (with the time)
};

// Reads a `runtime:` section (absent keys keep the defaults): period_s, watchdog_timeout_s,
// resume_ramp_s, resume_threshold_m, resume_threshold_rad, hold_on_grasp, sched_fifo,
// fifo_priority, cpu_affinity, lock_memory, log_capacity, stall_detection,
// slave_heartbeat_timeout_s, stall_timeout_s, stall_qd_min_rad_s, stall_follow_fraction,
// stall_error_rad. Throws config::ConfigError
// naming the key on unknown keys or invalid values.
LoopConfig read_loop_config(config::Reader& section, const LoopConfig& base = {});

enum class LoopMode : std::uint8_t {
  kWaitingForInput,    // no valid, fresh master sample yet
  kWaitingForNeutral,  // PV: fresh input, handle not yet back near zero
  kResuming,           // operator input ramping in
  kRunning,
  kWatchdogStop,       // stale or missing input: slave commanded to rest
  kPaused,             // paused from the UI: slave commanded to rest (same path)
  kFault,              // slave reported a fault: stop ramp, latched until acknowledged
  kSlaveStall,         // slave monitor tripped: stop ramp, latched until acknowledged
};
const char* to_string(LoopMode m) noexcept;
inline bool is_latched(LoopMode m) noexcept { return m == LoopMode::kFault || m == LoopMode::kSlaveStall; }

enum class StallReason : std::uint8_t {
  kNone,
  kHeartbeat,   // SlaveState::t_s stopped advancing
  kTracking,    // a commanded joint did not follow
  kSlaveFault,  // Slave::step returned kFault, or the slave's joints are not finite
};
const char* to_string(StallReason r) noexcept;

// The slave monitor on its own (the loop owns one; real-time safe, fixed size).
struct SlaveMonitorConfig {
  double heartbeat_timeout_s = 0.010;
  double stall_timeout_s = 0.020;
  double qd_min_rad_s = 0.01;
  double follow_fraction = 0.1;
  double error_rad = 0.01;
};
class SlaveMonitor {
 public:
  SlaveMonitor() = default;
  explicit SlaveMonitor(const SlaveMonitorConfig& config);  // throws std::invalid_argument
  // Forget all evidence; the heartbeat counts from now_ns.
  void reset(TimeNs now_ns) noexcept;
  // After Slave::step(qd_cmd, dt_s): q_before = measured joints before the step, `after`
  // = the state it left. Returns the first reason found (kNone: healthy).
  StallReason update(TimeNs now_ns, const JointVec& qd_cmd, double dt_s, const JointVec& q_before,
                     const sim::SlaveState& after) noexcept;
  // Heartbeat advanced within the timeout as of the last update (for acknowledgements).
  bool heartbeat_fresh(TimeNs now_ns) const noexcept;
  int stalled_joint() const noexcept { return joint_; }  // last tracking stall, -1: none
  double heartbeat_age_s(TimeNs now_ns) const noexcept;
  const SlaveMonitorConfig& config() const noexcept { return cfg_; }

 private:
  SlaveMonitorConfig cfg_{};
  std::int64_t hb_timeout_ns_ = 10'000'000;
  bool have_t_ = false;
  double last_t_s_ = 0.0;
  TimeNs last_advance_ns_ = 0;
  std::array<bool, kArmDof> active_{};
  std::array<double, kArmDof> cmd_disp_{}, window_s_{}, q0_{};
  int joint_ = -1;
};

struct LoopCounters {
  std::uint64_t ticks = 0;
  std::uint64_t missed_reads = 0;      // read() returned false
  std::uint64_t stale_ticks = 0;       // ticks spent with stale/invalid input
  std::uint64_t watchdog_trips = 0;    // transitions into kWatchdogStop
  std::uint64_t check_rejections = 0;  // commands the final check refused
  std::uint64_t controller_stops = 0;  // StepResult::kStopped from the controller
  std::uint64_t limited_ticks = 0;     // StepResult::kLimited
  std::uint64_t slave_faults = 0;
  std::uint64_t overruns = 0;          // ticks that started one period or more late
  std::uint64_t skipped_periods = 0;   // deadlines dropped to get back on the grid
  std::uint64_t log_drops = 0;         // log records lost because the ring was full
  std::uint64_t slave_stalls = 0;      // transitions into kSlaveStall
  std::uint64_t latched_ticks = 0;     // ticks spent in kSlaveStall or kFault
  std::uint64_t acks_accepted = 0;     // acknowledgements that released a latched stop
  std::uint64_t acks_refused = 0;      // ... refused (slave still not alive)
};

// What the UI and the console see, published every tick (read the latest with snapshot()).
struct LoopSnapshot {
  std::uint64_t tick = 0;
  TimeNs t_ns = 0;
  LoopMode mode = LoopMode::kWaitingForInput;
  double input_gain = 0.0;      // 0..1 ramp applied to the operator's input
  double input_age_s = 0.0;     // age of the newest master sample
  MasterSample master;
  JointVec q = JointVec::Zero();
  JointVec qd_command = JointVec::Zero();  // what the slave was sent
  Wrench master_wrench = Wrench::Zero();   // what the device was sent
  std::array<double, 6> lambda{}, cues{};
  int operator_dof = 0;
  double cost = 0.0;
  control::TaskStatus task_status = control::TaskStatus::kOk;
  double distance_m = 0.0;
  double task_error = 0.0;
  Pose base_T_tool = Pose::Identity();
  Pose base_T_object = Pose::Identity();
  double gripper_opening_m = 0.0;
  bool close_gripper = false, gripper_closed = false, object_grasped = false, table_contact = false;
  std::uint32_t guard_flags = 0;
  control::StepResult step_result = control::StepResult::kOk;
  sim::SlaveStatus slave_status = sim::SlaveStatus::kOk;
  StallReason stall_reason = StallReason::kNone;  // why the loop is latched (or was last)
  int stall_joint = -1;                           // joint of a tracking stall
  double slave_heartbeat_age_s = 0.0;             // wall time since SlaveState::t_s advanced
  LoopCounters counters;
};

// One per tick into the log ring (drain it from a non-RT thread with drain_log()).
struct LogRecord {
  std::uint64_t tick = 0;
  TimeNs t_ns = 0;
  std::int64_t period_ns = 0;   // since the previous tick
  std::int64_t compute_ns = 0;  // the previous tick's work (this one is still running)
  LoopMode mode = LoopMode::kWaitingForInput;
  Vec6 master_x = Vec6::Zero();
  JointVec q = JointVec::Zero();
  JointVec qd_command = JointVec::Zero();
  Wrench master_wrench = Wrench::Zero();
  double cost = 0.0;
  std::uint32_t guard_flags = 0;
  bool close_gripper = false;
};

// Commands from the UI thread (one writer), taken by the tick.
struct LoopCommand {
  bool pause = false;  // true: slave to rest (gently), resume rules apply on release
};

// The final check right before Slave::step: finite, |q̇_i| ≤ q̇_max,i and
// |q̇_i − q̇_prev,i| ≤ q̈_max,i·dt (with a relative tolerance). A rejected command is
// replaced by a braking one: the previous command moved towards zero at q̈_max.
// While the guard reports its stop ramp (`stopping`: control::kGuardStopping), the change
// may exceed q̈_max·dt, but only toward zero: same sign as the previous command (or zero)
// and no larger in magnitude, per joint.
class CommandCheck {
 public:
  CommandCheck() = default;
  CommandCheck(const JointVec& qd_max, const JointVec& qdd_max, double dt_s, double tolerance);
  // Returns true when `cmd` passed; otherwise overwrites it with the braking command.
  bool check(JointVec& cmd, bool stopping = false) noexcept;
  void reset(const JointVec& qd = JointVec::Zero()) noexcept { last_ = qd; }
  std::uint64_t rejections() const noexcept { return rejections_; }
  const JointVec& last() const noexcept { return last_; }

 private:
  JointVec qd_max_ = JointVec::Zero(), dqd_max_ = JointVec::Zero();
  double tol_ = 1e-6;
  JointVec last_ = JointVec::Zero();
  std::uint64_t rejections_ = 0;
};

class ControlLoop {
 public:
  // The controller, slave and device must outlive the loop. The device must be configured
  // and activated by the caller (non-RT); the slave reset. Throws std::invalid_argument on
  // a bad configuration (period, timeouts, a controller dt different from the period).
  ControlLoop(control::Controller& controller, sim::Slave& slave, MasterDevice& device, LoopConfig config = {});
  ~ControlLoop();
  ControlLoop(const ControlLoop&) = delete;
  ControlLoop& operator=(const ControlLoop&) = delete;

  // Non-RT, loop not running: back to kWaitingForInput, counters and histograms cleared,
  // controller reset (not the slave: reset it yourself when needed).
  void reset();

  // Exactly one tick at time now_ns (monotonic). Real-time safe. Used by the thread and by
  // tests with a fake clock.
  LoopMode step(TimeNs now_ns) noexcept;

  // Threaded mode: runs step() every period until stop(). Throws if already running.
  void start();
  void stop() noexcept;  // joins the thread; safe to call when not running
  bool running() const noexcept { return running_.load(std::memory_order_acquire); }
  const RtSetupReport& rt_report() const noexcept { return rt_report_; }

  // From one UI thread.
  void submit(const LoopCommand& cmd) noexcept { commands_.publish(cmd); }
  // Any thread: acknowledge a latched kSlaveStall / kFault. Taken by the next tick; counts
  // only while latched, refused (acks_refused) while the slave is still not alive. A counter
  // (lock-free), so an acknowledgement is never lost and never replayed.
  void acknowledge() noexcept { ack_requests_.fetch_add(1, std::memory_order_release); }
  // From one reader thread: the newest snapshot; true if it is newer than the last call's.
  bool snapshot(LoopSnapshot& out) noexcept { return snapshots_.read(out); }
  // From one logger thread: pops up to max records into fn(const LogRecord&). Returns count.
  template <typename Fn>
  std::size_t drain_log(Fn&& fn, std::size_t max = SIZE_MAX) {
    LogRecord r;
    std::size_t n = 0;
    while (n < max && log_.pop(r)) {
      fn(r);
      ++n;
    }
    return n;
  }

  // Timing, readable from any thread while running.
  const TimingHistogram& period_histogram() const noexcept { return period_hist_; }    // actual period
  const TimingHistogram& period_error_histogram() const noexcept { return period_err_hist_; }  // |period − nominal|
  const TimingHistogram& lateness_histogram() const noexcept { return lateness_hist_; }  // wake-up − deadline
  const TimingHistogram& compute_histogram() const noexcept { return compute_hist_; }  // tick work
  LoopCounters counters() const noexcept;  // relaxed copy, any thread

  // Where the controller gets the object pose (a simulated camera, a tracker); null: the
  // slave's true pose. Non-RT, loop not running; not owned.
  void set_object_source(ObjectPoseSource* source) noexcept { object_source_ = source; }
  // An extra constraint cost for the controller (ControlInput::extra_cost, e.g. the physics
  // slave's table proximity); null: none. Non-RT, loop not running; not owned.
  void set_extra_cost(const control::CostTerm* cost) noexcept { extra_cost_ = cost; }
  // This tick's controller output. Loop thread only: from a device's read()/write() inside
  // the tick (e.g. a simulated operator that sees the gripper), or while not running.
  const control::ControlOutput& output() const noexcept { return out_; }

  const LoopConfig& config() const noexcept { return cfg_; }
  LoopMode mode() const noexcept { return static_cast<LoopMode>(mode_atomic_.load(std::memory_order_relaxed)); }

 private:
  void thread_main();
  void publish_counters() noexcept;
  void begin_resume(TimeNs now_ns) noexcept;
  bool handle_near_zero() const noexcept;
  std::int64_t last_compute_ns_ = 0;

  control::Controller& controller_;
  sim::Slave& slave_;
  MasterDevice& device_;
  LoopConfig cfg_;
  std::int64_t period_ns_ = 1'000'000;
  std::int64_t timeout_ns_ = 10'000'000;
  control::CouplingMode coupling_ = control::CouplingMode::kPositionVelocity;

  // Tick state (loop thread only).
  LoopMode mode_ = LoopMode::kWaitingForInput;
  MasterSample sample_;
  bool have_sample_ = false;
  TimeNs last_tick_ns_ = 0;
  TimeNs last_good_read_ns_ = 0;
  TimeNs ramp_start_ns_ = 0;
  double gain_ = 0.0;
  control::ControlInput in_;
  control::ControlOutput out_;
  sim::SlaveCommand slave_cmd_;
  CommandCheck check_;
  LoopCounters c_;
  LoopCommand command_;
  std::uint64_t tick_ = 0;
  SlaveMonitor monitor_;
  StallReason stall_reason_ = StallReason::kNone;
  int stall_joint_ = -1;
  std::uint32_t ack_seen_ = 0;
  ObjectPoseSource* object_source_ = nullptr;
  const control::CostTerm* extra_cost_ = nullptr;

  SpscRing<LogRecord> log_;
  TripleBuffer<LoopSnapshot> snapshots_;
  TripleBuffer<LoopCommand> commands_;
  TimingHistogram period_hist_, period_err_hist_, lateness_hist_, compute_hist_;
  bool hold_set_ = false;
  bool close_gripper_ = false;
  std::array<std::atomic<std::uint64_t>, 15> counters_pub_{};
  std::atomic<std::uint8_t> mode_atomic_{0};
  std::atomic<std::uint32_t> ack_requests_{0};

  std::thread thread_;
  std::atomic<bool> running_{false}, stop_requested_{false};
  RtSetupReport rt_report_;
};

// Percentile summary of a running or finished loop, for the CLI and docs/performance.md.
struct LoopTimingReport {
  TimingSummary period, period_error, lateness, compute;
  LoopCounters counters;
};
LoopTimingReport timing_report(const ControlLoop& loop);

}  // namespace nudge::runtime
