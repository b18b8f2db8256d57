#pragma once
// The paper's per-trial metrics (Sect. III-D) from the gripper pose at every control tick of
// the loop's log, with the sim module's sim::PathMetrics (as the virtual study):
//   time   from the first motion (commanded, and the TCP moving faster than
//          sim::TrialSettings' thresholds) to the tick the block is lifted,
//   length Σ |Δp_TCP|, angle Σ angle(R_k⁻¹ R_{k+1}) from the first motion on.
#include <cstdint>

#include "nudge/console/study.hpp"
#include "nudge/math/types.hpp"
#include "nudge/sim/trial.hpp"

namespace nudge::console {

class TrialMeter {
 public:
  void reset() noexcept { *this = TrialMeter{}; }
  // t_s: tick time; moving: the arm is commanded to move in this tick.
  void add(double t_s, const Pose& base_T_tool, bool moving) noexcept;
  // The block was lifted at t_s.
  void finish(double t_s) noexcept;
  bool started() const noexcept { return started_; }
  bool finished() const noexcept { return finished_; }
  double start_time_s() const noexcept { return t0_; }
  // Metrics so far (time up to the last sample when not finished).
  TrialMetricsResult result() const noexcept;

 private:
  sim::TrialSettings settings_;
  sim::PathMetrics path_;
  bool started_ = false, finished_ = false, have_last_ = false;
  double t0_ = 0.0, t_last_ = 0.0, t_end_ = 0.0;
};

}  // namespace nudge::console
