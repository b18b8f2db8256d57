#include "nudge/control/command_guard.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nudge::control {

namespace {
// The left side of "too fast for the room left" (filter()): v·(½v/a + 1.5·dt), v ≥ 0.
inline double stopping_need(double v, double a, double dt) noexcept { return v * (0.5 * v / a + 1.5 * dt); }
}  // namespace

CommandGuard::CommandGuard(const GuardLimits& limits) : lim_(limits) {
  for (int i = 0; i < kMaxDof; ++i) {
    const double need = stopping_need(lim_.qd_max[i], lim_.qdd_max[i], lim_.dt_s);
    // With a margin, so that a compiler contracting the two expressions differently (FMA)
    // cannot matter. Not finite (a limit of 0 or ∞): no shortcut, every test is made.
    room_clear_[i] = std::isfinite(need) && need >= 0.0 ? need * (1.0 + 1e-9) + 1e-300
                                                        : std::numeric_limits<double>::infinity();
  }
}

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
  for (int i = 0; i < kMaxDof; ++i) {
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
  // The ratios only when a joint is over its limit: |t| ≤ qd_max gives a rounded ratio ≤ 1.
  bool over = false;
  for (int i = 0; i < kMaxDof; ++i) over |= std::abs(target[i]) > lim_.qd_max[i];
  if (over) {
    double ratio = 0.0;
    for (int i = 0; i < kMaxDof; ++i) ratio = std::max(ratio, std::abs(target[i]) / lim_.qd_max[i]);
    if (ratio > 1.0) {
      target /= ratio;
      flags |= kGuardVelocityScaled;
    }
  }

  // Position limits, per joint (safety before direction): no joint faster than it can still
  // stop before its limit. A joint whose wanted or current velocity exceeds that bound is
  // "braking": it is clipped on its own and changes at its full acceleration, so it is never
  // held back by the common scaling below.
  bool braking[kMaxDof] = {};
  if (q.allFinite()) {
    const double dt = lim_.dt_s;
    for (int i = 0; i < kMaxDof; ++i) {
      const double a = lim_.qdd_max[i];
      // A speed v toward a limit is allowed when after this tick (q += v·dt) the joint can
      // still stop within the room left, decelerating by a·dt per tick:
      // v²/(2a) + 1.5·v·dt ≤ room. The test needs no square root; the largest allowed v
      // (its root) is computed only when a joint must be clipped.
      auto too_fast = [&](double v, double room) { return v > 0.0 && (room <= 0.0 || stopping_need(v, a, dt) > room); };
      auto v_max = [&](double room) {
        return room <= 0.0 ? 0.0 : a * (-1.5 * dt + std::sqrt(2.25 * dt * dt + 2.0 * room / a));
      };
      const double room_up = lim_.q_max[i] - q[i], room_down = q[i] - lim_.q_min[i];
      // Far from both limits at speeds within the limit, every test below is false: the
      // need is monotone in v, also as rounded, and at most room_clear_ (no division).
      const double vmax = lim_.qd_max[i];
      if (room_up > room_clear_[i] && room_down > room_clear_[i] && std::abs(target[i]) <= vmax &&
          std::abs(last_[i]) <= vmax)
        continue;
      if (too_fast(target[i], room_up)) {
        target[i] = v_max(room_up);
        flags |= kGuardPositionBrake;
        braking[i] = true;
      } else if (too_fast(-target[i], room_down)) {
        target[i] = -v_max(room_down);
        flags |= kGuardPositionBrake;
        braking[i] = true;
      }
      if (too_fast(last_[i], room_up) || too_fast(-last_[i], room_down)) braking[i] = true;  // must slow at once
    }
  }

  // Acceleration limits: the change Δ = target − last is scaled by one factor α for all
  // non-braking joints, so from rest (or along an unchanged direction) the command stays
  // parallel to the wanted one; braking joints are limited on their own.
  double alpha = 1.0;
  for (int i = 0; i < kMaxDof; ++i) {
    const double delta = std::abs(target[i] - last_[i]);
    const double step = lim_.qdd_max[i] * lim_.dt_s;
    if (!braking[i] && delta > step) alpha = std::min(alpha, step / delta);
  }
  if (alpha < 1.0) flags |= kGuardAccelLimited;
  for (int i = 0; i < kMaxDof; ++i) {
    const double delta = target[i] - last_[i];
    if (!braking[i]) {
      if (alpha < 1.0) target[i] = last_[i] + alpha * delta;
      continue;
    }
    const double step = lim_.qdd_max[i] * lim_.dt_s;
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
