#include "nudge/model/model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "nudge/math/lie.hpp"

namespace nudge::model {
namespace {

// Joint motion about/along the local z axis, composed on the right of `t` in place.
inline void apply_motion(const Joint& joint, double q, Pose& t) {
  const double v = q + joint.q_offset;
  if (joint.type == JointType::kRevolute) {
    const double c = std::cos(v), s = std::sin(v);
    auto r = t.linear();
    const Vec3 x = r.col(0), y = r.col(1);
    r.col(0) = c * x + s * y;
    r.col(1) = -s * x + c * y;
  } else {
    t.translation() += v * t.linear().col(2);
  }
}

// Distance from point p to the line through o with unit direction z.
double distance_to_axis(const Vec3& p, const Vec3& o, const Vec3& z) {
  const Vec3 d = p - o;
  return (d - d.dot(z) * z).norm();
}

void detect_spherical_wrist(Model& m) {
  m.spherical_wrist = false;
  for (int i = 3; i < kArmDof; ++i)
    if (m.joints[i].type != JointType::kRevolute) return;
  // Closest point of axis 4 to axis 5 at a generic configuration, then checked at others.
  Data data;
  JointVec q;
  q << 0.3, -0.7, 1.1, 0.4, 0.9, -0.5;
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
  const JointVec probes[] = {q, JointVec::Zero(), (JointVec() << -1.0, 0.4, -0.3, 2.0, -1.2, 1.7).finished()};
  for (const JointVec& qp : probes) {
    forward_kinematics(m, qp, data);
    const Vec3 p = data.base_T_joint[3] * joint4_p;
    for (int i = 3; i < kArmDof; ++i) {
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
  double reach = m.last_T_flange.translation().norm();
  for (int i = 0; i < kArmDof; ++i) {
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
  m.characteristic_length_m = reach > 1e-6 ? reach : 1.0;
  detect_spherical_wrist(m);
}

void forward_kinematics(const Model& m, const JointVec& q, Data& data) {
  Pose t = Pose::Identity();
  for (int i = 0; i < kArmDof; ++i) {
    t = t * m.joints[i].parent_T_joint;
    apply_motion(m.joints[i], q[i], t);
    data.base_T_joint[i] = t;
  }
  data.base_T_flange = t * m.last_T_flange;
  data.base_T_tool = data.base_T_flange * m.flange_T_tool;
  data.base_p_wrist = data.base_T_joint[3] * m.joint4_p_wrist;
}

const Pose& frame_pose(const Data& data, Frame frame) {
  return frame == Frame::kTool ? data.base_T_tool : data.base_T_flange;
}

void jacobian_base(const Model& m, const Data& data, Frame frame, Jacobian& j) {
  const Vec3 p = frame_pose(data, frame).translation();
  for (int i = 0; i < kArmDof; ++i) {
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

bool within_limits(const Model& m, const JointVec& q) {
  return (q.array() >= m.q_min.array()).all() && (q.array() <= m.q_max.array()).all();
}

}  // namespace nudge::model
