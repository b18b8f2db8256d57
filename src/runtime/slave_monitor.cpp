#include "nudge/runtime/slave_monitor.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace nudge::runtime {

const char* to_string(StallReason r) noexcept {
  switch (r) {
    case StallReason::kNone: return "none";
    case StallReason::kHeartbeat: return "heartbeat";
    case StallReason::kTracking: return "tracking";
    case StallReason::kSlaveFault: return "slave_fault";
  }
  return "unknown";
}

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

void SlaveMonitor::reset(hw::TimeNs now_ns) noexcept {
  have_t_ = false;
  last_t_s_ = 0.0;
  last_advance_ns_ = now_ns;
  active_.fill(false);
  cmd_disp_.fill(0.0);
  window_s_.fill(0.0);
  q0_.fill(0.0);
  joint_ = -1;
}

bool SlaveMonitor::heartbeat_fresh(hw::TimeNs now_ns) const noexcept {
  return now_ns - last_advance_ns_ <= hb_timeout_ns_;
}

double SlaveMonitor::heartbeat_age_s(hw::TimeNs now_ns) const noexcept {
  return static_cast<double>(now_ns - last_advance_ns_) * 1e-9;
}

StallReason SlaveMonitor::update(hw::TimeNs now_ns, const JointVec& qd_cmd, double dt_s, const JointVec& q_before,
                                 const hw::SlaveState& after) noexcept {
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
  for (int i = 0; i < kMaxDof; ++i) {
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

}  // namespace nudge::runtime
