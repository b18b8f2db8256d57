#include "nudge/runtime/loop.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace nudge::runtime {

TimeNs steady_now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

const char* to_string(LoopMode m) noexcept {
  switch (m) {
    case LoopMode::kWaitingForInput: return "waiting_for_input";
    case LoopMode::kWaitingForNeutral: return "waiting_for_neutral";
    case LoopMode::kResuming: return "resuming";
    case LoopMode::kRunning: return "running";
    case LoopMode::kWatchdogStop: return "watchdog_stop";
    case LoopMode::kPaused: return "paused";
    case LoopMode::kFault: return "fault";
    case LoopMode::kSlaveStall: return "slave_stall";
  }
  return "unknown";
}

const char* to_string(StallReason r) noexcept {
  switch (r) {
    case StallReason::kNone: return "none";
    case StallReason::kHeartbeat: return "heartbeat";
    case StallReason::kTracking: return "tracking";
    case StallReason::kSlaveFault: return "slave_fault";
  }
  return "unknown";
}

LoopConfig read_loop_config(config::Reader& r, const LoopConfig& base) {
  LoopConfig c = base;
  c.period_s = r.get_double("period_s", c.period_s, 1e-5, 0.1);
  c.watchdog_timeout_s = r.get_double("watchdog_timeout_s", c.watchdog_timeout_s, 1e-5, 1.0);
  c.resume_ramp_s = r.get_double("resume_ramp_s", c.resume_ramp_s, 0.0, 10.0);
  c.resume_threshold_m = r.get_positive("resume_threshold_m", c.resume_threshold_m, 0.5);
  c.resume_threshold_rad = r.get_positive("resume_threshold_rad", c.resume_threshold_rad, 3.2);
  c.hold_on_grasp = r.get_bool("hold_on_grasp", c.hold_on_grasp);
  c.sched_fifo = r.get_bool("sched_fifo", c.sched_fifo);
  c.fifo_priority = r.get_int("fifo_priority", c.fifo_priority, 1, 99);
  c.cpu_affinity = r.get_int("cpu_affinity", c.cpu_affinity, -1, 1023);
  c.lock_memory = r.get_bool("lock_memory", c.lock_memory);
  c.log_capacity = static_cast<std::size_t>(r.get_int("log_capacity", static_cast<int>(c.log_capacity), 2, 1 << 24));
  c.stall_detection = r.get_bool("stall_detection", c.stall_detection);
  c.slave_heartbeat_timeout_s = r.get_double("slave_heartbeat_timeout_s", c.slave_heartbeat_timeout_s, 1e-5, 1.0);
  c.stall_timeout_s = r.get_double("stall_timeout_s", c.stall_timeout_s, 1e-5, 1.0);
  c.stall_qd_min_rad_s = r.get_positive("stall_qd_min_rad_s", c.stall_qd_min_rad_s, 10.0);
  c.stall_follow_fraction = r.get_double("stall_follow_fraction", c.stall_follow_fraction, 1e-6, 0.99);
  c.stall_error_rad = r.get_double("stall_error_rad", c.stall_error_rad, 0.0, 1.0);
  r.finish();
  return c;
}

// ---------------------------------------------------------------------------- CommandCheck

CommandCheck::CommandCheck(const JointVec& qd_max, const JointVec& qdd_max, double dt_s, double tolerance)
    : qd_max_(qd_max), dqd_max_(qdd_max * dt_s), tol_(tolerance) {
  if (!(qd_max.array() > 0.0).all() || !(qdd_max.array() > 0.0).all() || !(dt_s > 0.0) || !(tolerance >= 0.0))
    throw std::invalid_argument("CommandCheck: limits, dt and tolerance must be positive");
}

bool CommandCheck::check(JointVec& cmd, bool stopping) noexcept {
  bool ok = cmd.allFinite();
  for (int i = 0; ok && i < kArmDof; ++i) {
    const double v_lim = qd_max_[i] * (1.0 + tol_) + 1e-12;
    const double a_lim = dqd_max_[i] * (1.0 + tol_) + 1e-12;
    ok = std::abs(cmd[i]) <= v_lim;
    if (!ok) break;
    if (std::abs(cmd[i] - last_[i]) <= a_lim) continue;
    // The guard's stop ramp may decelerate faster than q̈_max, never accelerate or reverse.
    ok = stopping && cmd[i] * last_[i] >= 0.0 && std::abs(cmd[i]) <= std::abs(last_[i]);
  }
  if (!ok) {
    // Brake: previous command towards zero at the acceleration limit.
    for (int i = 0; i < kArmDof; ++i) {
      const double v = last_[i];
      const double step = std::min(std::abs(v), dqd_max_[i]);
      cmd[i] = std::clamp(v - std::copysign(step, v), -qd_max_[i], qd_max_[i]);
    }
    ++rejections_;
  }
  last_ = cmd;
  return ok;
}

// ---------------------------------------------------------------------------- SlaveMonitor

SlaveMonitor::SlaveMonitor(const SlaveMonitorConfig& c) : cfg_(c) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("SlaveMonitor: ") + what);
  };
  require(std::isfinite(c.heartbeat_timeout_s) && c.heartbeat_timeout_s > 0.0 && c.heartbeat_timeout_s <= 1.0,
          "heartbeat_timeout_s must be in (0, 1]");
  require(std::isfinite(c.stall_timeout_s) && c.stall_timeout_s > 0.0 && c.stall_timeout_s <= 1.0,
          "stall_timeout_s must be in (0, 1]");
  require(std::isfinite(c.qd_min_rad_s) && c.qd_min_rad_s > 0.0, "qd_min_rad_s must be > 0");
  require(c.follow_fraction > 0.0 && c.follow_fraction < 1.0, "follow_fraction must be in (0, 1)");
  require(std::isfinite(c.error_rad) && c.error_rad >= 0.0 && c.error_rad <= 1.0, "error_rad must be in [0, 1]");
  hb_timeout_ns_ = static_cast<std::int64_t>(std::llround(c.heartbeat_timeout_s * 1e9));
}

void SlaveMonitor::reset(TimeNs now_ns) noexcept {
  have_t_ = false;
  last_t_s_ = 0.0;
  last_advance_ns_ = now_ns;
  active_.fill(false);
  cmd_disp_.fill(0.0);
  window_s_.fill(0.0);
  q0_.fill(0.0);
  joint_ = -1;
}

bool SlaveMonitor::heartbeat_fresh(TimeNs now_ns) const noexcept { return now_ns - last_advance_ns_ <= hb_timeout_ns_; }

double SlaveMonitor::heartbeat_age_s(TimeNs now_ns) const noexcept {
  return static_cast<double>(now_ns - last_advance_ns_) * 1e-9;
}

StallReason SlaveMonitor::update(TimeNs now_ns, const JointVec& qd_cmd, double dt_s, const JointVec& q_before,
                                 const sim::SlaveState& after) noexcept {
  // Heartbeat: the slave's own clock must move on (a stuck remote slave repeats its state).
  // Any change counts, so a slave that restarted its clock is not taken for a dead one.
  if (std::isfinite(after.t_s) && (!have_t_ || after.t_s != last_t_s_)) {
    if (have_t_) last_advance_ns_ = now_ns;
    have_t_ = true;
    last_t_s_ = after.t_s;
  }
  if (!after.q.allFinite()) return StallReason::kSlaveFault;
  if (!heartbeat_fresh(now_ns)) return StallReason::kHeartbeat;
  // Tracking, per joint: a window opens when the joint is commanded; it restarts whenever the
  // joint has moved at least follow_fraction of the commanded displacement (in its direction),
  // so lag and encoder quantisation do not add up; a window older than stall_timeout_s whose
  // following error (commanded minus achieved displacement) exceeds error_rad trips.
  StallReason r = StallReason::kNone;
  for (int i = 0; i < kArmDof; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    if (!(std::abs(qd_cmd[i]) > cfg_.qd_min_rad_s) || !std::isfinite(qd_cmd[i])) {
      active_[k] = false;  // commanded to (near) rest: nothing to follow
      continue;
    }
    if (!active_[k]) {
      active_[k] = true;
      q0_[k] = q_before[i];
      cmd_disp_[k] = 0.0;
      window_s_[k] = 0.0;
    }
    cmd_disp_[k] += qd_cmd[i] * dt_s;
    window_s_[k] += dt_s;
    const double progress = (after.q[i] - q0_[k]) * (cmd_disp_[k] >= 0.0 ? 1.0 : -1.0);
    if (progress >= cfg_.follow_fraction * std::abs(cmd_disp_[k])) {
      q0_[k] = after.q[i];
      cmd_disp_[k] = 0.0;
      window_s_[k] = 0.0;
    } else if (window_s_[k] >= cfg_.stall_timeout_s - 1e-9 && std::abs(cmd_disp_[k]) - progress > cfg_.error_rad &&
               r == StallReason::kNone) {
      r = StallReason::kTracking;
      joint_ = i;
    }
  }
  return r;
}

// ---------------------------------------------------------------------------- ControlLoop

namespace {
constexpr std::int64_t kHistBins = 50000;  // 1 µs bins up to 50 ms
}

ControlLoop::ControlLoop(control::Controller& controller, sim::Slave& slave, MasterDevice& device, LoopConfig config)
    : controller_(controller),
      slave_(slave),
      device_(device),
      cfg_(config),
      log_(std::max<std::size_t>(config.log_capacity, 2)),
      period_hist_(kHistBins, 1000),
      period_err_hist_(kHistBins, 1000),
      lateness_hist_(kHistBins, 1000),
      compute_hist_(kHistBins, 1000) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("LoopConfig: ") + what);
  };
  require(cfg_.period_s > 0.0 && cfg_.period_s <= 0.1, "period_s must be in (0, 0.1]");
  require(cfg_.watchdog_timeout_s >= cfg_.period_s && cfg_.watchdog_timeout_s <= 1.0,
          "watchdog_timeout_s must be in [period_s, 1]");
  require(cfg_.resume_ramp_s >= 0.0 && std::isfinite(cfg_.resume_ramp_s), "resume_ramp_s must be >= 0");
  require(cfg_.resume_threshold_m > 0.0 && cfg_.resume_threshold_rad > 0.0, "resume thresholds must be positive");
  require(cfg_.check_tolerance >= 0.0 && cfg_.check_tolerance < 0.1, "check_tolerance must be in [0, 0.1)");
  require(cfg_.fifo_priority >= 1 && cfg_.fifo_priority <= 99, "fifo_priority must be in [1, 99]");
  const double dt = controller_.config().dt_s;
  if (std::abs(dt - cfg_.period_s) > 1e-9 * cfg_.period_s)
    throw std::invalid_argument("ControlLoop: controller dt_s (" + std::to_string(dt) +
                                " s) differs from the loop period (" + std::to_string(cfg_.period_s) + " s)");
  period_ns_ = static_cast<std::int64_t>(std::llround(cfg_.period_s * 1e9));
  timeout_ns_ = static_cast<std::int64_t>(std::llround(cfg_.watchdog_timeout_s * 1e9));
  coupling_ = controller_.config().coupling.mode;
  const auto& m = controller_.model();
  check_ = CommandCheck(m.qd_max * controller_.config().velocity_scale, m.qdd_max, cfg_.period_s, cfg_.check_tolerance);
  SlaveMonitorConfig mc;
  mc.heartbeat_timeout_s = cfg_.slave_heartbeat_timeout_s;
  mc.stall_timeout_s = cfg_.stall_timeout_s;
  mc.qd_min_rad_s = cfg_.stall_qd_min_rad_s;
  mc.follow_fraction = cfg_.stall_follow_fraction;
  mc.error_rad = cfg_.stall_error_rad;
  require(mc.heartbeat_timeout_s >= cfg_.period_s, "slave_heartbeat_timeout_s must be >= period_s");
  require(mc.stall_timeout_s >= cfg_.period_s, "stall_timeout_s must be >= period_s");
  monitor_ = SlaveMonitor(mc);
  out_.lambda.setZero(controller_.axis_map().dof);
  out_.cues.setZero(controller_.axis_map().dof);
}

ControlLoop::~ControlLoop() { stop(); }

void ControlLoop::reset() {
  if (running()) throw std::logic_error("ControlLoop::reset: stop the loop first");
  mode_ = LoopMode::kWaitingForInput;
  mode_atomic_.store(static_cast<std::uint8_t>(mode_));
  sample_ = MasterSample{};
  have_sample_ = false;
  last_tick_ns_ = last_good_read_ns_ = ramp_start_ns_ = 0;
  gain_ = 0.0;
  c_ = LoopCounters{};
  command_ = LoopCommand{};
  tick_ = 0;
  hold_set_ = false;
  close_gripper_ = false;
  last_compute_ns_ = 0;
  check_.reset();
  controller_.reset();
  stall_reason_ = StallReason::kNone;
  stall_joint_ = -1;
  monitor_.reset(0);
  ack_seen_ = ack_requests_.load(std::memory_order_acquire);  // earlier requests are void
  period_hist_.clear();
  period_err_hist_.clear();
  lateness_hist_.clear();
  compute_hist_.clear();
  publish_counters();
}

bool ControlLoop::handle_near_zero() const noexcept {
  const auto& map = controller_.axis_map();
  for (int i = 0; i < map.dof; ++i) {
    const int a = map.axis[static_cast<std::size_t>(i)];
    const double lim = a < 3 ? cfg_.resume_threshold_m : cfg_.resume_threshold_rad;
    if (std::abs(sample_.x[a]) > lim) return false;
  }
  return true;
}

void ControlLoop::begin_resume(TimeNs now_ns) noexcept {
  ramp_start_ns_ = now_ns;
  gain_ = 0.0;
  mode_ = cfg_.resume_ramp_s > 0.0 ? LoopMode::kResuming : LoopMode::kRunning;
  if (mode_ == LoopMode::kRunning) gain_ = 1.0;
}

LoopMode ControlLoop::step(TimeNs now_ns) noexcept {
  const TimeNs t_work0 = steady_now_ns();
  const std::int64_t period = tick_ > 0 ? now_ns - last_tick_ns_ : period_ns_;
  if (tick_ > 0) {
    period_hist_.add(period);
    period_err_hist_.add(std::abs(period - period_ns_));
  }
  last_tick_ns_ = now_ns;
  if (tick_ == 0) {  // the read timeout and the slave heartbeat count from the first tick
    last_good_read_ns_ = now_ns;
    monitor_.reset(now_ns);
  }
  commands_.read(command_);

  // 0. Acknowledgement of a latched slave stall / fault (only if the slave is alive again).
  const std::uint32_t ack = ack_requests_.load(std::memory_order_acquire);
  if (ack != ack_seen_) {
    ack_seen_ = ack;
    if (is_latched(mode_)) {
      if (monitor_.heartbeat_fresh(now_ns) && slave_.state().q.allFinite()) {
        monitor_.reset(now_ns);
        mode_ = LoopMode::kWaitingForInput;  // then the normal resume rules (neutral, ramp)
        ++c_.acks_accepted;
      } else {
        ++c_.acks_refused;
      }
    }
  }

  // 1. Read the master (RT).
  MasterSample s;
  if (device_.read(s, now_ns)) {
    last_good_read_ns_ = now_ns;
    const bool sane = s.valid && s.x.allFinite() && s.xd.allFinite();
    if (sane) {
      sample_ = s;
      have_sample_ = true;
    } else {
      sample_.valid = false;  // an explicit invalid reading stops at once
    }
  } else {
    ++c_.missed_reads;
  }

  // 2. Watchdog.
  const std::int64_t age = have_sample_ ? now_ns - sample_.t_ns : INT64_MAX;
  const bool fresh = have_sample_ && sample_.valid && age <= timeout_ns_ && age >= -timeout_ns_ &&
                     now_ns - last_good_read_ns_ <= timeout_ns_;
  if (!fresh) ++c_.stale_ticks;
  if (!is_latched(mode_)) {
    if (!fresh) {
      if (mode_ == LoopMode::kRunning || mode_ == LoopMode::kResuming || mode_ == LoopMode::kWaitingForNeutral) {
        ++c_.watchdog_trips;
        mode_ = LoopMode::kWatchdogStop;
      } else if (mode_ == LoopMode::kPaused) {
        mode_ = LoopMode::kWatchdogStop;
      }
    } else if (command_.pause) {
      mode_ = LoopMode::kPaused;
    } else {
      const bool pv = coupling_ == control::CouplingMode::kPositionVelocity;
      switch (mode_) {
        case LoopMode::kWaitingForInput:
        case LoopMode::kWatchdogStop:
        case LoopMode::kPaused:
          mode_ = LoopMode::kWaitingForNeutral;
          [[fallthrough]];
        case LoopMode::kWaitingForNeutral:
          if (!pv || handle_near_zero()) begin_resume(now_ns);
          break;
        case LoopMode::kResuming: {
          gain_ = static_cast<double>(now_ns - ramp_start_ns_) / (cfg_.resume_ramp_s * 1e9);
          if (gain_ >= 1.0) {
            gain_ = 1.0;
            mode_ = LoopMode::kRunning;
          }
          break;
        }
        case LoopMode::kRunning:
        case LoopMode::kFault:
        case LoopMode::kSlaveStall: break;
      }
    }
  }
  const bool engaged = mode_ == LoopMode::kRunning || mode_ == LoopMode::kResuming;
  if (!engaged) gain_ = 0.0;

  // 3. Controller (its CommandGuard limits the command).
  const sim::SlaveState& st = slave_.state();
  if (cfg_.hold_on_grasp && !hold_set_ && st.object_grasped) {
    controller_.set_hold(true);
    hold_set_ = true;
  }
  in_.q = st.q;
  in_.stop = false;
  in_.extra_cost = extra_cost_;
  if (engaged) {
    in_.master.x = sample_.x * gain_;
    in_.master.xd = sample_.xd * gain_;
    in_.master.clutch = sample_.clutch;
    in_.object_valid = object_source_ ? object_source_->sense(st, now_ns, in_.base_T_object) : true;
    if (!object_source_) in_.base_T_object = st.base_T_object;
    close_gripper_ = sample_.gripper;
  } else {
    // Neutral master and no object: nothing drives the arm. The watchdog and the latched
    // stops also request the guard's stop ramp (to rest within stop_time_s); a pause and the
    // waiting states decelerate at the acceleration limits. The gripper keeps its state (a
    // stop must not drop the object).
    in_.master = control::MasterState{};
    in_.object_valid = false;
    in_.stop = mode_ == LoopMode::kWatchdogStop || is_latched(mode_);
  }
  const control::StepResult res = controller_.step(in_, out_);
  if (res == control::StepResult::kStopped) ++c_.controller_stops;
  if (res == control::StepResult::kLimited) ++c_.limited_ticks;

  // 4. Final check, right before the slave (the stop ramp may brake harder than q̈_max).
  slave_cmd_.qd = out_.qd_command;
  const bool stopping = res == control::StepResult::kStopped && (out_.guard_flags & control::kGuardStopping) != 0;
  if (!check_.check(slave_cmd_.qd, stopping)) ++c_.check_rejections;
  slave_cmd_.close_gripper = close_gripper_;

  // 5. Slave, and the slave monitor on what it did with the command.
  const JointVec q_before = st.q;
  const sim::SlaveStatus sst = slave_.step(slave_cmd_, cfg_.period_s);
  const StallReason why = monitor_.update(now_ns, slave_cmd_.qd, cfg_.period_s, q_before, slave_.state());
  if (sst == sim::SlaveStatus::kFault) {
    ++c_.slave_faults;
    if (mode_ != LoopMode::kFault) {
      stall_reason_ = StallReason::kSlaveFault;
      stall_joint_ = -1;
    }
    mode_ = LoopMode::kFault;
  } else if (cfg_.stall_detection && why != StallReason::kNone && !is_latched(mode_)) {
    ++c_.slave_stalls;
    stall_reason_ = why;
    stall_joint_ = why == StallReason::kTracking ? monitor_.stalled_joint() : -1;
    mode_ = LoopMode::kSlaveStall;
  }
  if (is_latched(mode_)) ++c_.latched_ticks;

  // 6. Master wrench (zero while disengaged: the input is stale or the slave is stopping, so
  // the operator is not pushed by stale cues).
  Wrench tau = engaged && !is_latched(mode_) ? out_.master_wrench : Wrench::Zero();
  if (!tau.allFinite()) tau.setZero();
  device_.write(tau);

  // 7. Snapshot and log.
  ++c_.ticks;
  c_.log_drops = log_.dropped();
  const sim::SlaveState& st2 = slave_.state();
  LoopSnapshot& snap = snapshots_.write_slot();
  snap.tick = tick_;
  snap.t_ns = now_ns;
  snap.mode = mode_;
  snap.input_gain = gain_;
  snap.input_age_s = have_sample_ ? static_cast<double>(age) * 1e-9 : INFINITY;
  snap.master = sample_;
  snap.q = st2.q;
  snap.qd_command = slave_cmd_.qd;
  snap.master_wrench = tau;
  const int k = static_cast<int>(out_.lambda.size());
  snap.operator_dof = k;
  for (int i = 0; i < 6; ++i) {
    snap.lambda[static_cast<std::size_t>(i)] = i < k ? out_.lambda[i] : 0.0;
    snap.cues[static_cast<std::size_t>(i)] = i < static_cast<int>(out_.cues.size()) ? out_.cues[i] : 0.0;
  }
  snap.cost = out_.cost;
  snap.task_status = out_.task.status;
  snap.distance_m = out_.task.distance_m;
  snap.task_error = out_.task.error;
  snap.base_T_tool = out_.base_T_tool;
  snap.base_T_object = st2.base_T_object;
  snap.gripper_opening_m = st2.gripper_opening_m;
  snap.close_gripper = close_gripper_;
  snap.gripper_closed = st2.gripper_closed;
  snap.object_grasped = st2.object_grasped;
  snap.table_contact = st2.table_contact;
  snap.guard_flags = out_.guard_flags;
  snap.step_result = res;
  snap.slave_status = sst;
  snap.stall_reason = stall_reason_;
  snap.stall_joint = stall_joint_;
  snap.slave_heartbeat_age_s = monitor_.heartbeat_age_s(now_ns);
  snap.counters = c_;
  snapshots_.publish();

  LogRecord rec;
  rec.tick = tick_;
  rec.t_ns = now_ns;
  rec.period_ns = period;
  rec.compute_ns = last_compute_ns_;
  rec.mode = mode_;
  rec.master_x = sample_.x;
  rec.q = st2.q;
  rec.qd_command = slave_cmd_.qd;
  rec.master_wrench = tau;
  rec.cost = out_.cost;
  rec.guard_flags = out_.guard_flags;
  rec.close_gripper = close_gripper_;
  log_.push(rec);

  ++tick_;
  mode_atomic_.store(static_cast<std::uint8_t>(mode_), std::memory_order_relaxed);
  publish_counters();
  last_compute_ns_ = steady_now_ns() - t_work0;
  compute_hist_.add(last_compute_ns_);
  return mode_;
}

void ControlLoop::publish_counters() noexcept {
  const std::uint64_t v[] = {c_.ticks,        c_.missed_reads,     c_.stale_ticks,     c_.watchdog_trips,
                             c_.check_rejections, c_.controller_stops, c_.limited_ticks, c_.slave_faults,
                             c_.overruns,     c_.skipped_periods,  log_.dropped(),     c_.slave_stalls,
                             c_.latched_ticks, c_.acks_accepted,   c_.acks_refused};
  static_assert(sizeof(v) / sizeof(v[0]) == std::tuple_size_v<decltype(counters_pub_)>, "publish every counter");
  for (std::size_t i = 0; i < counters_pub_.size(); ++i) counters_pub_[i].store(v[i], std::memory_order_relaxed);
}

LoopCounters ControlLoop::counters() const noexcept {
  LoopCounters c;
  std::uint64_t* f[] = {&c.ticks,        &c.missed_reads,     &c.stale_ticks,     &c.watchdog_trips,
                        &c.check_rejections, &c.controller_stops, &c.limited_ticks, &c.slave_faults,
                        &c.overruns,     &c.skipped_periods,  &c.log_drops,       &c.slave_stalls,
                        &c.latched_ticks, &c.acks_accepted,   &c.acks_refused};
  static_assert(sizeof(f) / sizeof(f[0]) == std::tuple_size_v<decltype(counters_pub_)>, "read every counter");
  for (std::size_t i = 0; i < counters_pub_.size(); ++i) *f[i] = counters_pub_[i].load(std::memory_order_relaxed);
  return c;
}

// ---------------------------------------------------------------------------- thread

void ControlLoop::start() {
  if (running_.exchange(true)) throw std::logic_error("ControlLoop::start: already running");
  stop_requested_.store(false);
  rt_report_ = RtSetupReport{};
  try {
    thread_ = std::thread([this] { thread_main(); });
  } catch (...) {
    running_.store(false);
    throw;
  }
}

void ControlLoop::stop() noexcept {
  stop_requested_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  running_.store(false, std::memory_order_release);
}

void ControlLoop::thread_main() {
  // Real-time options, each optional; failures are reported in rt_report_ (read it after
  // stop(), or after a few ticks).
  rt_report_ = apply_rt_options({cfg_.sched_fifo, cfg_.fifo_priority, cfg_.cpu_affinity, cfg_.lock_memory});

  // Absolute deadlines on CLOCK_MONOTONIC (= steady_clock on Linux): sleeping until the
  // next deadline, never for a duration, so lateness does not accumulate.
  TimeNs next = steady_now_ns() + period_ns_;
  while (!stop_requested_.load(std::memory_order_acquire)) {
    timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    const TimeNs now = steady_now_ns();
    const std::int64_t late = now - next;
    lateness_hist_.add(late);
    if (late >= period_ns_) {
      // Missed whole periods: drop them rather than running a burst of catch-up ticks.
      const std::int64_t skipped = late / period_ns_;
      ++c_.overruns;
      c_.skipped_periods += static_cast<std::uint64_t>(skipped);
      next += skipped * period_ns_;
    }
    step(now);
    next += period_ns_;
  }
}

LoopTimingReport timing_report(const ControlLoop& loop) {
  LoopTimingReport r;
  r.period = loop.period_histogram().summary();
  r.period_error = loop.period_error_histogram().summary();
  r.lateness = loop.lateness_histogram().summary();
  r.compute = loop.compute_histogram().summary();
  r.counters = loop.counters();
  return r;
}

}  // namespace nudge::runtime
