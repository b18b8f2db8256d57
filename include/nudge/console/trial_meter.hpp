#pragma once
// ADAPTER, to be replaced by the sim module's trial metrics once they land: the paper's
// per-trial metrics (Sect. III-D) accumulated from the gripper pose at every control tick.
//   time   from the first tick the arm is commanded to move to the tick the block is lifted,
//   length Σ |Δp_TCP| over ticks,
//   angle  Σ angle(R_k⁻¹ R_{k+1}) over ticks (accumulated rotation, rad).
// Samples before the first motion are ignored (the paper starts the clock then).
#include <cstdint>

#include "nudge/console/study.hpp"
#include "nudge/math/types.hpp"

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
  bool started_ = false, finished_ = false;
  double t0_ = 0.0, t_last_ = 0.0, t_end_ = 0.0;
  double length_ = 0.0, angle_ = 0.0;
  Pose last_ = Pose::Identity();
};

}  // namespace nudge::console
