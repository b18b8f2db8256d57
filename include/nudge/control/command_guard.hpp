#pragma once
// The one place every joint-velocity command passes before it reaches the slave
// (libfranka's idea): finite, within velocity limits (scaled as a whole so the direction
// is kept), within acceleration limits (the change q̇_wanted − q̇_prev scaled by one common
// factor α = min(1, min_i q̈max_i·dt/|Δ_i|), so a ramp from rest is exactly parallel to the
// wanted command), and braking so no joint can pass its position limit. Braking is per
// joint (safety before direction): a joint too fast for the room before its limit is
// clipped and decelerates at its own full rate, outside the common α. A non-finite request
// brings the arm to rest at the acceleration limit (all joints together); a stop request
// (lost link, stale master) brings it to rest within stop_time_s.
#include <cstdint>

#include "nudge/math/types.hpp"

namespace nudge::control {

enum GuardFlag : std::uint32_t {
  kGuardNone = 0,
  kGuardNonFinite = 1u << 0,       // request had NaN/Inf: decelerating to rest
  kGuardVelocityScaled = 1u << 1,  // scaled down to the velocity limits
  kGuardAccelLimited = 1u << 2,    // change scaled (α < 1) or clipped by the acceleration limits
  kGuardPositionBrake = 1u << 3,   // slowed so a joint stops at its limit
  kGuardStopping = 1u << 4,        // stop request: ramping to rest within stop_time_s
};

struct GuardLimits {
  JointVec q_min, q_max;  // rad
  JointVec qd_max;        // rad/s
  JointVec qdd_max;       // rad/s²
  double dt_s = 1e-3;
  // A stop request ramps the command to zero within this time, all joints together (the
  // gripper keeps its path), at least as fast as qdd_max. It is an emergency stop: the
  // deceleration may exceed qdd_max, so set it to what the robot's drives can do.
  double stop_time_s = 0.003;
};

class CommandGuard {
 public:
  CommandGuard() = default;
  explicit CommandGuard(const GuardLimits& limits);
  void reset(const JointVec& qd = JointVec::Zero()) noexcept {
    last_ = qd;
    stopping_ = false;
  }
  // q: measured joints; request: desired q̇. Writes the command actually allowed.
  std::uint32_t filter(const JointVec& q, const JointVec& request, JointVec& command) noexcept;
  // Stop request, once per tick while it lasts: writes the next command of the ramp to rest.
  // The ramp is fixed when the stop begins; filter() afterwards accelerates from where it left.
  std::uint32_t stop(JointVec& command) noexcept;
  const JointVec& last() const noexcept { return last_; }
  const GuardLimits& limits() const noexcept { return lim_; }

 private:
  GuardLimits lim_{};
  // Per joint, the braking test's left side v·(½v/a + 1.5·dt) at v = qd_max, as filter()
  // rounds it: with room beyond it and |v| ≤ qd_max, no speed is too fast (the rounded
  // operations are monotone), so the test's division is needed only near a limit.
  JointVec room_clear_ = JointVec::Zero();
  JointVec last_ = JointVec::Zero();
  JointVec stop_step_ = JointVec::Zero();  // per-tick decrement of |q̇| during a stop
  int stop_ticks_left_ = 0;
  bool stopping_ = false;
};

}  // namespace nudge::control
