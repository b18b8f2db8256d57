#include "nudge/console/trial_meter.hpp"

#include <Eigen/Geometry>

namespace nudge::console {

void TrialMeter::add(double t_s, const Pose& base_T_tool, bool moving) noexcept {
  if (finished_) return;
  if (!started_) {
    if (!moving) {
      last_ = base_T_tool;  // the pose the motion starts from
      return;
    }
    started_ = true;
    t0_ = t_s;
  }
  length_ += (base_T_tool.translation() - last_.translation()).norm();
  const Eigen::AngleAxisd d(last_.linear().transpose() * base_T_tool.linear());
  angle_ += std::abs(d.angle());
  last_ = base_T_tool;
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
  r.length_m = length_;
  r.angle_rad = angle_;
  return r;
}

}  // namespace nudge::console
