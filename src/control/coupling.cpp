#include "nudge/control/coupling.hpp"

#include <cmath>

namespace nudge::control {

AxisMap AxisMap::shared_default() {
  AxisMap m;
  m.dof = 4;
  m.axis = {0, 3, 1, 2, 4, 5};
  m.sign = {1, 1, 1, 1, 1, 1};
  return m;
}

AxisMap AxisMap::identity(int dof) {
  AxisMap m;
  m.dof = dof;
  for (int i = 0; i < 6; ++i) {
    m.axis[i] = i;
    m.sign[i] = 1.0;
  }
  return m;
}

bool AxisMap::valid() const noexcept {
  if (dof < 0 || dof > 6) return false;  // 0: the autonomy has every DoF (autonomous_grasp)
  bool used[6] = {false, false, false, false, false, false};
  for (int i = 0; i < dof; ++i) {
    if (axis[i] < 0 || axis[i] > 5 || used[axis[i]]) return false;
    if (sign[i] != 1.0 && sign[i] != -1.0) return false;
    used[axis[i]] = true;
  }
  return true;
}

void operator_commands(const CouplingParams& p, const AxisMap& map, const MasterState& m, DirVec& lambda) noexcept {
  lambda.resize(map.dof);
  lambda.setZero();
  if (m.clutch) return;  // decoupled: the slave does not follow the handle
  const Vec6& src = p.mode == CouplingMode::kPositionVelocity ? m.x : m.xd;
  for (int i = 0; i < map.dof; ++i) lambda[i] = p.k_lambda[i] * map.sign[i] * src[map.axis[i]];
}

FeedbackGains feedback_gains(const CouplingParams& p, const AxisMap& map) noexcept {
  FeedbackGains g;
  bool driven[6] = {false, false, false, false, false, false};
  for (int i = 0; i < map.dof; ++i) driven[map.axis[i]] = true;
  for (int j = 0; j < 6; ++j) {
    const bool rot = j >= 3;
    if (driven[j]) {
      g.k[j] = p.mode == CouplingMode::kPositionVelocity ? p.k_spring[j] : 0.0;
      g.b[j] = p.b_damping[j];
    } else {
      // Blocked axis (shared control): a stiff spring to zero.
      g.k[j] = rot ? p.k_block_Nm_per_rad : p.k_block_N_per_m;
      g.b[j] = rot ? p.b_block_Nms_per_rad : p.b_block_Ns_per_m;
    }
  }
  return g;
}

void master_feedback(const CouplingParams& p, const AxisMap& map, const MasterState& m, const DirVec& cues,
                     Wrench& tau, bool& saturated) noexcept {
  master_feedback(p, feedback_gains(p, map), map, m, cues, tau, saturated);
}

void master_feedback(const CouplingParams& p, const FeedbackGains& gains, const AxisMap& map, const MasterState& m,
                     const DirVec& cues, Wrench& tau, bool& saturated) noexcept {
  saturated = false;
  if (!m.x.allFinite() || !m.xd.allFinite()) {  // render nothing rather than a wild force
    tau.setZero();
    return;
  }
  // Built in a local and stored once: element-wise stores into `tau` followed by the
  // vector loads of the norms below stall store forwarding.
  Wrench t = -(gains.k.cwiseProduct(m.x) + gains.b.cwiseProduct(m.xd));
  if (!m.clutch && cues.size() == map.dof && cues.allFinite())
    for (int i = 0; i < map.dof; ++i) t[map.axis[i]] += p.cue_gain * map.sign[i] * cues[i];

  // Saturate to the device's force and torque limits, keeping each direction.
  // A huge but finite handle deflection must not overflow to inf and zero the wrench: the
  // squared norm overflows only beyond ~1e154, and only then is the slower stableNorm used.
  auto norm = [](const auto& v) {
    const double n2 = v.squaredNorm();
    return std::isfinite(n2) ? std::sqrt(n2) : v.stableNorm();
  };
  // The norms themselves only near or over a limit: a squared norm below (1 − 1e-12)·limit²
  // has its rounded square root below the limit (no square root on the common tick; limits
  // whose squares are subnormal always take the exact path).
  auto clearly_below = [](double n2, double lim) { return lim > 1e-100 && n2 < lim * lim * (1.0 - 1e-12); };
  if (!clearly_below(t.head<3>().squaredNorm(), p.max_force_N)) {
    const double f = norm(t.head<3>());
    if (f > p.max_force_N) {
      t.head<3>() *= p.max_force_N / f;
      saturated = true;
    }
  }
  if (!clearly_below(t.tail<3>().squaredNorm(), p.max_torque_Nm)) {
    const double r = norm(t.tail<3>());
    if (r > p.max_torque_Nm) {
      t.tail<3>() *= p.max_torque_Nm / r;
      saturated = true;
    }
  }
  tau = t;
}

}  // namespace nudge::control
