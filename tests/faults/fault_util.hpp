#pragma once
// Shared pieces of the fault-injection tests: the scene's Viper S850 under the real
// Controller, a kinematic slave, and a checker for the command bounds every tick must keep.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "nudge/control/condition.hpp"
#include "nudge/model/inverse.hpp"
#include "nudge/sim/kinematic_slave.hpp"
#include "nudge/sim/scene.hpp"

namespace nudge::faults {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// Counts of violated bounds over a run (each is a count of ticks).
struct Violations {
  std::uint64_t non_finite = 0, velocity = 0, acceleration = 0, joint_limit = 0, ticks = 0;
  std::uint64_t total() const { return non_finite + velocity + acceleration + joint_limit; }
};

// The bounds a command must keep: finite; |q̇_i| ≤ velocity_scale · q̇_max,i (the guard's
// limit); |q̇_i(k) − q̇_i(k−1)| ≤ q̈_max,i · dt; and the joints q within [q_min, q_max].
class BoundsChecker {
 public:
  BoundsChecker(const model::Model& m, const control::ControllerConfig& c)
      : qd_lim_(m.qd_max * c.velocity_scale), dqd_lim_(m.qdd_max * c.dt_s), q_min_(m.q_min), q_max_(m.q_max) {}
  void reset(const JointVec& qd = JointVec::Zero()) { prev_ = qd; }
  // Returns true when everything held this tick.
  bool check(const control::ControlOutput& out, const JointVec& q_after, Violations& v) {
    ++v.ticks;
    bool ok = true;
    const JointVec& qd = out.qd_command;
    if (!qd.allFinite() || !out.master_wrench.allFinite() || !std::isfinite(out.cost) ||
        !out.cues.allFinite() || !q_after.allFinite()) {
      ++v.non_finite;
      ok = false;
    }
    if (((qd.cwiseAbs() - qd_lim_).array() > 1e-9 * qd_lim_.array()).any()) {
      ++v.velocity;
      ok = false;
    }
    if ((((qd - prev_).cwiseAbs() - dqd_lim_).array() > 1e-9 * dqd_lim_.array() + 1e-12).any()) {
      ++v.acceleration;
      ok = false;
    }
    if ((q_after.array() < q_min_.array()).any() || (q_after.array() > q_max_.array()).any()) {
      ++v.joint_limit;
      ok = false;
    }
    prev_ = qd;
    return ok;
  }

 private:
  JointVec qd_lim_, dqd_lim_, q_min_, q_max_;
  JointVec prev_ = JointVec::Zero();
};

// The object 0.35 m ahead of the tool along its approach axis (a regular shared-control task).
inline Pose object_ahead(const model::Model& m, const JointVec& q, double dist = 0.35) {
  model::Data d;
  model::forward_kinematics(m, q, d);
  Pose p = Pose::Identity();
  p.translation() = d.base_T_tool * Vec3(0.05, 0.0, dist);
  return p;
}

// Viper S850 pose with the wrist centre on axis 1 (shoulder singularity): with q1 = 0 the
// wrist centre's x in the base frame changes sign along q2 for a fixed q3; bisection on it.
// Returns false when no such q2 exists inside the limits for this q3.
inline bool shoulder_singular_pose(const model::Model& m, double q3, JointVec& q) {
  q << 0.0, 0.0, q3, 0.3, 1.0, 0.2, 0.0;
  model::Data d;
  auto wx = [&](double q2) {
    q[1] = q2;
    model::forward_kinematics(m, q, d);
    return d.base_p_wrist.x();
  };
  const int n = 400;
  double a = m.q_min[1], fa = wx(a);
  for (int i = 1; i <= n; ++i) {
    const double b = m.q_min[1] + (m.q_max[1] - m.q_min[1]) * i / n, fb = wx(b);
    if ((fa <= 0) != (fb <= 0)) {
      double lo = a, hi = b, flo = fa;
      for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi), fm = wx(mid);
        if ((fm <= 0) == (flo <= 0)) lo = mid, flo = fm;
        else hi = mid;
      }
      wx(0.5 * (lo + hi));
      return true;
    }
    a = b;
    fa = fb;
  }
  return false;
}

}  // namespace nudge::faults
