#include "nudge/model/model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "nudge/math/lie.hpp"

namespace nudge::model {
namespace {

// sin and cos of the kMaxDof joint angles without libm: Cody-Waite reduction to
// r ∈ [−π/4, π/4] with a 3-part π/2 (exact products for |k| < 2^20), the Taylor series
// of sin (to r^15) and cos (to r^16), whose truncation errors there are < 5e-17, then the
// quadrant k mod 4 from a table. Within ~1 ulp of std::sin/std::cos (max. error 1.1e-16
// measured over ±600 rad). Written as branch-free loops over the six angles so that the
// compiler vectorizes them (SSE2): several times cheaper than twelve libm calls on the
// 1 kHz path (the padding angles of a 6-DoF arm are zeros). Angles beyond ±1e5 rad
// (continuous joints only) fall back to libm.
inline void sincos_joints(const double* x, double* s_out, double* c_out) {
  double max_abs = 0.0;
  for (int i = 0; i < kMaxDof; ++i) max_abs = std::max(max_abs, std::abs(x[i]));
  if (!(max_abs < 1e5)) {
    for (int i = 0; i < kMaxDof; ++i) {
      s_out[i] = std::sin(x[i]);
      c_out[i] = std::cos(x[i]);
    }
    return;
  }
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kPio2_1 = 1.5707963267341256;      // first 33 bits of π/2
  constexpr double kPio2_2 = 6.077100506303966e-11;   // next 33 bits
  constexpr double kPio2_3 = 2.0222662487959506e-21;  // rest
  constexpr double kRoundMagic = 6755399441055744.0;  // 1.5·2^52: (x + M) − M rounds x to an integer
  // ±1/n!
  constexpr double s3 = -1.0 / 6, s5 = 1.0 / 120, s7 = -1.0 / 5040, s9 = 1.0 / 362880, s11 = -1.0 / 39916800,
                   s13 = 1.0 / 6227020800.0, s15 = -1.0 / 1307674368000.0;
  constexpr double c2 = -0.5, c4 = 1.0 / 24, c6 = -1.0 / 720, c8 = 1.0 / 40320, c10 = -1.0 / 3628800,
                   c12 = 1.0 / 479001600, c14 = -1.0 / 87178291200.0, c16 = 1.0 / 20922789888000.0;
  double sp[kMaxDof], cp[kMaxDof], kd[kMaxDof];
  for (int i = 0; i < kMaxDof; ++i) {
    const double k = (x[i] * kTwoOverPi + kRoundMagic) - kRoundMagic;
    kd[i] = k;
    const double r = ((x[i] - k * kPio2_1) - k * kPio2_2) - k * kPio2_3;
    const double z = r * r;
    sp[i] = r + r * z * (s3 + z * (s5 + z * (s7 + z * (s9 + z * (s11 + z * (s13 + z * s15))))));
    cp[i] = 1.0 + z * (c2 + z * (c4 + z * (c6 + z * (c8 + z * (c10 + z * (c12 + z * (c14 + z * c16)))))));
  }
  // sin(r + kπ/2) = sin r cos(kπ/2) + cos r sin(kπ/2), and likewise for cos.
  static constexpr double kSinQuadrant[4] = {0, 1, 0, -1}, kCosQuadrant[4] = {1, 0, -1, 0};
  for (int i = 0; i < kMaxDof; ++i) {
    const int n = static_cast<int>(static_cast<long>(kd[i]) & 3);
    s_out[i] = sp[i] * kCosQuadrant[n] + cp[i] * kSinQuadrant[n];
    c_out[i] = cp[i] * kCosQuadrant[n] - sp[i] * kSinQuadrant[n];
  }
}

// A rotation as a signed axis permutation, or the "general" default.
Model::AxisPermutation classify_rotation(const Mat3& r) {
  constexpr double kTol = 1e-15;
  Model::AxisPermutation p;
  bool used[3] = {false, false, false};
  for (int j = 0; j < 3; ++j) {
    int found = -1;
    for (int k = 0; k < 3; ++k) {
      const double v = r(k, j);
      if (std::abs(std::abs(v) - 1.0) < kTol) {
        if (found >= 0) return Model::AxisPermutation{};
        found = k;
      } else if (std::abs(v) >= kTol) {
        return Model::AxisPermutation{};
      }
    }
    if (found < 0 || used[found]) return Model::AxisPermutation{};
    used[found] = true;
    p.index[j] = static_cast<std::int8_t>(found);
    p.sign[j] = r(found, j) > 0.0 ? 1.0 : -1.0;
  }
  return p;
}

// out = r · rotation, where perm describes `rotation` (a signed permutation: column copies).
// The column picked by a branch on the index and the sign applied by negation rather than
// by indexing r in memory and multiplying by ±1: the same values (x·(±1) is ±x), fewer
// instructions, and the branches are the same at every tick for a given joint.
inline void compose_rotation(const Mat3& r, const Model::AxisPermutation& perm, const Mat3& rotation, Mat3& out) {
  if (perm.index[0] >= 0) {
    for (int j = 0; j < 3; ++j) {
      const int k = perm.index[j];
      const Vec3 c = k == 0 ? r.col(0) : (k == 1 ? r.col(1) : r.col(2));
      if (perm.sign[j] < 0.0)
        out.col(j) = -c;
      else
        out.col(j) = c;
    }
  } else {
    out.noalias() = r * rotation;
  }
}

// Distance from point p to the line through o with unit direction z.
double distance_to_axis(const Vec3& p, const Vec3& o, const Vec3& z) {
  const Vec3 d = p - o;
  return (d - d.dot(z) * z).norm();
}

void detect_spherical_wrist(Model& m) {
  m.spherical_wrist = false;
  if (m.nq != 6) return;  // the block inverse is for 6-DoF arms
  for (int i = 3; i < 6; ++i)
    if (m.joints[i].type != JointType::kRevolute) return;
  // Closest point of axis 4 to axis 5 at a generic configuration, then checked at others.
  Data data;
  JointVec q = JointVec::Zero();
  q.head<6>() << 0.3, -0.7, 1.1, 0.4, 0.9, -0.5;
  forward_kinematics(m, q, data);
  const Vec3 o4 = data.base_T_joint[3].translation(), z4 = data.base_T_joint[3].linear().col(2);
  const Vec3 o5 = data.base_T_joint[4].translation(), z5 = data.base_T_joint[4].linear().col(2);
  const Vec3 w0 = o4 - o5;
  const double b = z4.dot(z5), d = z4.dot(w0), e = z5.dot(w0);
  const double den = 1.0 - b * b;
  if (den < 1e-9) return;  // axes 4 and 5 parallel: not a spherical wrist
  const double t4 = (b * e - d) / den;
  const Vec3 p_base = o4 + t4 * z4;
  const Vec3 joint4_p = data.base_T_joint[3].inverse() * p_base;
  const double tol = 1e-9 * std::max(1.0, m.characteristic_length_m);
  JointVec q3 = JointVec::Zero();
  q3.head<6>() << -1.0, 0.4, -0.3, 2.0, -1.2, 1.7;
  const JointVec probes[] = {q, JointVec::Zero(), q3};
  for (const JointVec& qp : probes) {
    forward_kinematics(m, qp, data);
    const Vec3 p = data.base_T_joint[3] * joint4_p;
    for (int i = 3; i < 6; ++i) {
      const Pose& f = data.base_T_joint[i];
      if (distance_to_axis(p, f.translation(), f.linear().col(2)) > tol) return;
    }
  }
  m.spherical_wrist = true;
  m.joint4_p_wrist = joint4_p;
}

}  // namespace

void finalize(Model& m) {
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument("robot model '" + m.name + "': " + what);
  };
  if (m.nq != 6 && m.nq != 7) fail("has " + std::to_string(m.nq) + " joints; nudge drives arms with 6 or 7");
  double reach = m.last_T_flange.translation().norm();
  for (int i = m.nq; i < kMaxDof; ++i) {  // padding: no joint, benign limits
    m.joints[i] = Joint{};
    m.q_min[i] = -1.0;
    m.q_max[i] = 1.0;
    m.qd_max[i] = 1.0;
    m.qdd_max[i] = 1.0;
  }
  for (int i = 0; i < m.nq; ++i) {
    const Joint& j = m.joints[i];
    const std::string id = "joint " + std::to_string(i + 1) + (j.name.empty() ? "" : " (" + j.name + ")");
    if (!all_finite(j.parent_T_joint) || !std::isfinite(j.q_offset)) fail(id + " has a non-finite transform");
    if (!std::isfinite(j.q_min) || !std::isfinite(j.q_max) || !(j.q_min < j.q_max))
      fail(id + " needs finite position limits with q_min < q_max");
    if (!std::isfinite(j.qd_max) || j.qd_max <= 0.0) fail(id + " needs a positive velocity limit");
    if (!std::isfinite(j.qdd_max) || j.qdd_max <= 0.0) fail(id + " needs a positive acceleration limit");
    m.q_min[i] = j.q_min;
    m.q_max[i] = j.q_max;
    m.qd_max[i] = j.qd_max;
    m.qdd_max[i] = j.qdd_max;
    reach += j.parent_T_joint.translation().norm();
  }
  if (!all_finite(m.last_T_flange) || !all_finite(m.flange_T_tool)) fail("non-finite flange or tool transform");
  if (!m.q_home.allFinite()) fail("non-finite home pose");
  if (!m.q_home.isZero(0.0) && !within_limits(m, m.q_home)) fail("home pose outside the joint limits");
  m.characteristic_length_m = reach > 1e-6 ? reach : 1.0;
  for (int i = 0; i < m.nq; ++i) m.fk_rotation[i] = classify_rotation(m.joints[i].parent_T_joint.linear());
  m.fk_rotation[m.nq] = classify_rotation(m.last_T_flange.linear());
  detect_spherical_wrist(m);
}

namespace {
// The chain walk for N joints, so that the loop over the joints has a compile-time bound
// (unrolled for the 6-DoF arms of the 1 kHz path).
template <int N>
void forward_kinematics_n(const Model& m, const JointVec& q, Data& data) {
  // Composed by hand on 3x3 rotations and translations (no 4x4 products): per joint one
  // rotation composition with the constant parent_T_joint (column copies when it is an
  // axis permutation), the translation, and a column mix for the motion about z (or a
  // shift along z for prismatic joints). The sines and cosines are computed together.
  double angle[kMaxDof] = {}, c[kMaxDof], s[kMaxDof];
  for (int i = 0; i < N; ++i) angle[i] = q[i] + m.joints[i].q_offset;
  sincos_joints(angle, s, c);
  Mat3 r = Mat3::Identity(), next;
  Vec3 p = Vec3::Zero();
  for (int i = 0; i < N; ++i) {
    const Joint& joint = m.joints[i];
    p.noalias() += r * joint.parent_T_joint.translation();
    compose_rotation(r, m.fk_rotation[i], joint.parent_T_joint.linear(), next);
    if (joint.type == JointType::kRevolute) {
      r.col(0) = c[i] * next.col(0) + s[i] * next.col(1);
      r.col(1) = c[i] * next.col(1) - s[i] * next.col(0);
      r.col(2) = next.col(2);
    } else {
      r = next;
      p += angle[i] * r.col(2);
    }
    Pose& out = data.base_T_joint[i];
    out.linear() = r;
    out.translation() = p;
  }
  data.base_T_flange.translation() = p + r * m.last_T_flange.translation();
  compose_rotation(r, m.fk_rotation[N], m.last_T_flange.linear(), next);
  data.base_T_flange.linear() = next;
  data.base_T_tool.translation() = data.base_T_flange.translation() + next * m.flange_T_tool.translation();
  data.base_T_tool.linear().noalias() = next * m.flange_T_tool.linear();
  data.base_p_wrist = data.base_T_joint[3].translation() + data.base_T_joint[3].linear() * m.joint4_p_wrist;
}
}  // namespace

void forward_kinematics(const Model& m, const JointVec& q, Data& data) {
  if (m.nq == 7)
    forward_kinematics_n<7>(m, q, data);
  else
    forward_kinematics_n<6>(m, q, data);
}

bool same_kinematics(const Model& a, const Model& b) noexcept {
  auto same_pose = [](const Pose& x, const Pose& y) { return x.matrix() == y.matrix(); };
  auto same_perm = [](const Model::AxisPermutation& x, const Model::AxisPermutation& y) {
    for (int j = 0; j < 3; ++j)
      if (x.index[j] != y.index[j] || x.sign[j] != y.sign[j]) return false;
    return true;
  };
  if (a.nq != b.nq || !same_pose(a.last_T_flange, b.last_T_flange) || !same_pose(a.flange_T_tool, b.flange_T_tool) ||
      a.joint4_p_wrist != b.joint4_p_wrist || !same_perm(a.fk_rotation[a.nq], b.fk_rotation[b.nq]))
    return false;
  for (int i = 0; i < a.nq; ++i) {
    const Joint &ja = a.joints[i], &jb = b.joints[i];
    if (ja.type != jb.type || ja.q_offset != jb.q_offset || !same_pose(ja.parent_T_joint, jb.parent_T_joint) ||
        !same_perm(a.fk_rotation[i], b.fk_rotation[i]))
      return false;
  }
  return true;
}

const Pose& frame_pose(const Data& data, Frame frame) {
  return frame == Frame::kTool ? data.base_T_tool : data.base_T_flange;
}

void jacobian_base(const Model& m, const Data& data, Frame frame, Jacobian& j) {
  const Vec3 p = frame_pose(data, frame).translation();
  if (m.nq < kMaxDof) j.rightCols<kMaxDof - 6>().setZero();
  for (int i = 0; i < m.nq; ++i) {
    const Vec3 z = data.base_T_joint[i].linear().col(2);
    if (m.joints[i].type == JointType::kRevolute) {
      j.block<3, 1>(0, i) = z.cross(p - data.base_T_joint[i].translation());
      j.block<3, 1>(3, i) = z;
    } else {
      j.block<3, 1>(0, i) = z;
      j.block<3, 1>(3, i).setZero();
    }
  }
}

void jacobian_local(const Model& m, const Data& data, Frame frame, Jacobian& j) {
  jacobian_base(m, data, frame, j);
  const Mat3 rt = frame_pose(data, frame).linear().transpose();
  j.topRows<3>() = (rt * j.topRows<3>()).eval();
  j.bottomRows<3>() = (rt * j.bottomRows<3>()).eval();
}

JointVec tool_lever_bound_m(const Model& m) {
  JointVec bound = JointVec::Zero();
  // From the tool back to joint 0: the distance from joint i's origin (on its axis) to the
  // tool is at most the sum of the translations after it (prismatic joints: their travel).
  double behind = m.last_T_flange.translation().norm() + m.flange_T_tool.translation().norm();
  for (int i = m.nq - 1; i >= 0; --i) {
    const Joint& j = m.joints[i];
    if (j.type == JointType::kPrismatic) {
      bound[i] = 1.0;
      behind += std::max(std::abs(j.q_min + j.q_offset), std::abs(j.q_max + j.q_offset));
    } else {
      bound[i] = behind;
    }
    behind += j.parent_T_joint.translation().norm();
  }
  return bound;
}

bool within_limits(const Model& m, const JointVec& q) {
  for (int i = 0; i < kMaxDof; ++i) {
    if (i >= m.nq) {
      if (q[i] != 0.0) return false;  // the padding is zero
    } else if (!(q[i] >= m.q_min[i] && q[i] <= m.q_max[i])) {
      return false;
    }
  }
  return true;
}

}  // namespace nudge::model
