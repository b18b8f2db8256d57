#include "nudge/control/cost.hpp"

namespace nudge::control {

double JointLimitCost::value(const JointVec& q) const noexcept {
  JointVec unused;
  return value_and_gradient(q, unused);
}

JointVec JointLimitCost::gradient(const JointVec& q) const noexcept {
  JointVec g;
  value_and_gradient(q, g);
  return g;
}

double JointLimitCost::value_and_gradient(const JointVec& q, JointVec& g) const noexcept {
  double h = 0.0;
  g.setZero();
  for (int i = 0; i < kMaxDof; ++i) {
    const double hi = q_max[i] - params.q_threshold_rad, lo = q_min[i] + params.q_threshold_rad;
    if (q[i] >= hi) {
      h += (q[i] - hi) * (q[i] - hi);
      g[i] = 2.0 * params.k_h * (q[i] - hi);
    } else if (q[i] <= lo) {
      h += (lo - q[i]) * (lo - q[i]);
      g[i] = -2.0 * params.k_h * (lo - q[i]);
    }
  }
  return params.k_h * h;
}

bool JointLimitCost::active(const JointVec& q) const noexcept {
  for (int i = 0; i < kMaxDof; ++i)
    if (q[i] >= q_max[i] - params.q_threshold_rad || q[i] <= q_min[i] + params.q_threshold_rad) return true;
  return false;
}

}  // namespace nudge::control
