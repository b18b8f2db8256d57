#pragma once
// The one place every joint-velocity command passes before it reaches the slave
// (libfranka's idea): finite, within velocity limits (scaled as a whole so the direction
// is kept), within acceleration limits, and braking so no joint can pass its position
// limit. A non-finite request brings the arm to rest at the acceleration limit.
#include <cstdint>

#include "nudge/math/types.hpp"

namespace nudge::control {

enum GuardFlag : std::uint32_t {
  kGuardNone = 0,
  kGuardNonFinite = 1u << 0,       // request had NaN/Inf: decelerating to rest
  kGuardVelocityScaled = 1u << 1,  // scaled down to the velocity limits
  kGuardAccelLimited = 1u << 2,    // change limited by the acceleration limits
  kGuardPositionBrake = 1u << 3,   // slowed so a joint stops at its limit
};

struct GuardLimits {
  JointVec q_min, q_max;  // rad
  JointVec qd_max;        // rad/s
  JointVec qdd_max;       // rad/s²
  double dt_s = 1e-3;
};

class CommandGuard {
 public:
  CommandGuard() = default;
  explicit CommandGuard(const GuardLimits& limits) : lim_(limits) {}
  void reset(const JointVec& qd = JointVec::Zero()) noexcept { last_ = qd; }
  // q: measured joints; request: desired q̇. Writes the command actually allowed.
  std::uint32_t filter(const JointVec& q, const JointVec& request, JointVec& command) noexcept;
  const JointVec& last() const noexcept { return last_; }
  const GuardLimits& limits() const noexcept { return lim_; }

 private:
  GuardLimits lim_{};
  JointVec last_ = JointVec::Zero();
};

}  // namespace nudge::control
