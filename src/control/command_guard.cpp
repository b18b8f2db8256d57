#include "nudge/control/command_guard.hpp"

#include <algorithm>
#include <cmath>

namespace nudge::control {

std::uint32_t CommandGuard::stop(JointVec& command) noexcept {
  if (!last_.allFinite()) last_.setZero();
  if (!stopping_) {
    // Linear ramp over stop_time_s, proportional per joint so all reach zero on the same tick.
    const double ticks = std::max(1.0, std::ceil(lim_.stop_time_s / lim_.dt_s - 1e-9));
    stop_step_ = (last_.cwiseAbs() / ticks).cwiseMax(lim_.qdd_max * lim_.dt_s);
    stop_ticks_left_ = static_cast<int>(ticks);
    stopping_ = true;
  }
  // The tick count, not the subtraction, ends the ramp: rounding cannot leave a residue.
  if (--stop_ticks_left_ <= 0) last_.setZero();
  for (int i = 0; i < kArmDof; ++i) {
    const double magnitude = std::max(std::abs(last_[i]) - stop_step_[i], 0.0);
    last_[i] = std::copysign(magnitude, last_[i]);
  }
  command = last_;
  return kGuardStopping;
}

std::uint32_t CommandGuard::filter(const JointVec& q, const JointVec& request, JointVec& command) noexcept {
  std::uint32_t flags = kGuardNone;
  stopping_ = false;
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
      // Largest v such that after this tick (q += v·dt) the joint can still stop within the
      // room left, decelerating by a·dt per tick: v²/(2a) + 1.5·v·dt ≤ room.
      const double dt = lim_.dt_s;
      const double v_max = room <= 0.0 ? 0.0 : a * (-1.5 * dt + std::sqrt(2.25 * dt * dt + 2.0 * room / a));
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
