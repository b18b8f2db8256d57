#pragma once
// Shared helpers for the model tests: random joint vectors and finite-difference Jacobians.
#include <random>

#include "nudge/math/lie.hpp"
#include "nudge/model/model.hpp"

inline constexpr int kViperDof = 6;  // the 6-joint Viper S850 these tests drive

namespace nudge::model::test {

inline JointVec random_q(const Model& m, std::mt19937& rng, double margin = 0.0) {
  JointVec q = JointVec::Zero();  // padding joints of a 6-joint arm stay zero
  for (int i = 0; i < m.nq; ++i) {
    std::uniform_real_distribution<double> u(m.q_min[i] + margin, m.q_max[i] - margin);
    q[i] = u(rng);
  }
  return q;
}

// Base Jacobian by central finite differences of forward_kinematics: linear rows from the
// origin's displacement, angular rows from log(R(q+h) R(q−h)ᵀ).
inline Jacobian fd_jacobian_base(const Model& m, const JointVec& q, Frame f, double h = 1e-6) {
  Jacobian j = Jacobian::Zero();
  Data dp, dm;
  for (int i = 0; i < m.nq; ++i) {
    JointVec qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    forward_kinematics(m, qp, dp);
    forward_kinematics(m, qm, dm);
    const Pose& tp = frame_pose(dp, f);
    const Pose& tm = frame_pose(dm, f);
    j.block<3, 1>(0, i) = (tp.translation() - tm.translation()) / (2 * h);
    j.block<3, 1>(3, i) = log_so3(tp.linear() * tm.linear().transpose()) / (2 * h);
  }
  return j;
}

inline double max_abs(const Eigen::MatrixXd& a) { return a.cwiseAbs().maxCoeff(); }

}  // namespace nudge::model::test
