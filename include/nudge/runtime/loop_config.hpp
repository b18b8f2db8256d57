#pragma once
// The real-time loop's settings (the `runtime:` section of the configuration).
#include <cstddef>

#include "nudge/config/reader.hpp"

namespace nudge::runtime {

struct LoopConfig {
  double period_s = 1e-3;
  double watchdog_timeout_s = 0.010;   // master input older than this stops the slave
  double resume_ramp_s = 0.5;          // operator input ramps from 0 to 1 after a stop
  double resume_threshold_m = 0.01;    // PV: handle translation must be this close to 0 ...
  double resume_threshold_rad = 0.05;  // ... and its rotation this close, on the driven axes
  bool hold_on_grasp = true;           // Controller::set_hold(true) once the slave grasps
  // Defence-in-depth check before Slave::step: relative tolerance on the limits the
  // controller's guard applies (model limits × velocity_scale, model acceleration limits).
  double check_tolerance = 1e-6;
  // Real-time thread options (threaded mode only). Off by default: measured worse on the
  // shared 2-core machines (docs/runtime.md). Failures are reported, not fatal.
  bool sched_fifo = false;
  int fifo_priority = 80;
  int cpu_affinity = -1;               // CPU index, -1: any
  bool lock_memory = false;            // mlockall(MCL_CURRENT | MCL_FUTURE)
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

}  // namespace nudge::runtime
