#include "nudge/runtime/command_check.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nudge::runtime {

CommandCheck::CommandCheck(const JointVec& qd_max, const JointVec& qdd_max, double dt_s, double tolerance)
    : qd_max_(qd_max), dqd_max_(qdd_max * dt_s), tol_(tolerance) {
  if (!(qd_max.array() > 0.0).all() || !(qdd_max.array() > 0.0).all() || !(dt_s > 0.0) || !(tolerance >= 0.0))
    throw std::invalid_argument("CommandCheck: limits, dt and tolerance must be positive");
}

bool CommandCheck::check(JointVec& cmd, bool stopping) noexcept {
  bool ok = cmd.allFinite();
  for (int i = 0; ok && i < kMaxDof; ++i) {
    const double v_lim = qd_max_[i] * (1.0 + tol_) + 1e-12;
    const double a_lim = dqd_max_[i] * (1.0 + tol_) + 1e-12;
    ok = std::abs(cmd[i]) <= v_lim;
    if (!ok) break;
    if (std::abs(cmd[i] - last_[i]) <= a_lim) continue;
    // The guard's stop ramp may decelerate faster than q̈_max, never accelerate or reverse.
    ok = stopping && cmd[i] * last_[i] >= 0.0 && std::abs(cmd[i]) <= std::abs(last_[i]);
  }
  if (!ok) {
    // Brake: previous command towards zero at the acceleration limit.
    for (int i = 0; i < kMaxDof; ++i) {
      const double v = last_[i];
      const double step = std::min(std::abs(v), dqd_max_[i]);
      cmd[i] = std::clamp(v - std::copysign(step, v), -qd_max_[i], qd_max_[i]);
    }
    ++rejections_;
  }
  last_ = cmd;
  return ok;
}

}  // namespace nudge::runtime
