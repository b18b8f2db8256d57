#pragma once
// The last check of every joint command before it reaches the slave (libfranka's single
// checkpoint): defence in depth behind the controller's CommandGuard.
#include <cstdint>

#include "nudge/math/types.hpp"

namespace nudge::runtime {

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

}  // namespace nudge::runtime
