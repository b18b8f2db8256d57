#include "nudge/console/trial_meter.hpp"

namespace nudge::console {

// Path length and angular motion come from the sim module's sim::PathMetrics (the same code
// as the virtual study); the first motion uses its default thresholds (TrialSettings).
void TrialMeter::add(double t_s, const Pose& base_T_tool, bool moving) noexcept {
  if (finished_) return;
  double dp = 0.0, da = 0.0;
  if (!started_) {
    path_.add(base_T_tool, /*accumulate=*/false, &dp, &da);
    const double dt = have_last_ ? t_s - t_last_ : 0.0;
    const bool tcp_moved = dt > 0.0 && (dp / dt > settings_.motion_threshold_m_s ||
                                        da / dt > settings_.motion_threshold_rad_s);
    have_last_ = true;
    t_last_ = t_s;
    if (!(moving && tcp_moved)) return;
    started_ = true;
    t0_ = t_s;
    return;
  }
  path_.add(base_T_tool, true);
  t_last_ = t_s;
}

void TrialMeter::finish(double t_s) noexcept {
  if (finished_ || !started_) return;
  finished_ = true;
  t_end_ = t_s;
}

TrialMetricsResult TrialMeter::result() const noexcept {
  TrialMetricsResult r;
  if (!started_) return r;
  r.time_s = (finished_ ? t_end_ : t_last_) - t0_;
  r.length_m = path_.length_m;
  r.angle_rad = path_.angle_rad;
  return r;
}

}  // namespace nudge::console
