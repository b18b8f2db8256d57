#include "nudge/runtime/loop_config.hpp"

namespace nudge::runtime {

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

}  // namespace nudge::runtime
