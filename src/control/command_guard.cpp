#include "nudge/control/command_guard.hpp"

#include <algorithm>
#include <cmath>

namespace nudge::control {

std::uint32_t CommandGuard::filter(const JointVec& q, const JointVec& request, JointVec& command) noexcept {
  std::uint32_t flags = kGuardNone;
  if (!last_.allFinite()) last_.setZero();
  JointVec target = request;
  if (!request.allFinite()) {
    flags |= kGuardNonFinite;
    target.setZero();
  }

  // Velocity limits: scale the whole vector so the gripper keeps its direction.
  double ratio = 0.0;
  for (int i = 0; i < kArmDof; ++i) ratio = std::max(ratio, std::abs(target[i]) / lim_.qd_max[i]);
  if (ratio > 1.0) {
    target /= ratio;
    flags |= kGuardVelocityScaled;
  }

  // Position limits: no joint faster than it can still stop before its limit.
  if (q.allFinite()) {
    for (int i = 0; i < kArmDof; ++i) {
      const double a = lim_.qdd_max[i];
      const double room = target[i] > 0.0 ? lim_.q_max[i] - q[i] : q[i] - lim_.q_min[i];
      const double v_max = room <= 0.0 ? 0.0 : std::min(std::sqrt(2.0 * a * room), room / lim_.dt_s);
      if (std::abs(target[i]) > v_max) {
        target[i] = std::copysign(v_max, target[i]);
        flags |= kGuardPositionBrake;
      }
    }
  }

  // Acceleration limits, per joint: decelerating joints are never held back by others.
  for (int i = 0; i < kArmDof; ++i) {
    const double step = lim_.qdd_max[i] * lim_.dt_s;
    const double delta = target[i] - last_[i];
    if (std::abs(delta) > step) {
      target[i] = last_[i] + std::copysign(step, delta);
      flags |= kGuardAccelLimited;
    }
  }
  command = target;
  last_ = target;
  return flags;
}

}  // namespace nudge::control
