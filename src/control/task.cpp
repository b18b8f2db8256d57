#include "nudge/control/task.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "nudge/math/lie.hpp"

namespace nudge::control {
namespace {

constexpr double kAntipodalCos = -1.0 + 1e-6;  // s·s_d below this: eq. 2 has no tangent error

// Bearing of the object seen from the tool, ᴳP_O = ᴳR_B (ᴮP_O − ᴮP_G).
inline Vec3 object_in_tool(const TaskInput& in) {
  return in.base_T_tool.linear().transpose() * (in.base_T_object.translation() - in.base_T_tool.translation());
}

inline double angle_between_unit(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Shared by the bearing tasks: s, d, status, primary twist of eq. 2 and the basis of eq. 5.
void evaluate_bearing(const TaskInput& in, const ApproachParams& p, bool hold, TaskOutput& out,
                      Eigen::Matrix<double, 6, 4>& n) {
  const Vec3 s_d = Vec3::UnitZ();  // Z_G is the approach axis
  const Vec3 g_p_o = object_in_tool(in);
  const double d = g_p_o.norm();
  out.distance_m = d;
  out.status = TaskStatus::kOk;
  out.primary.setZero();
  out.s = d > 1e-12 ? Vec3(g_p_o / d) : s_d;
  out.error = angle_between_unit(out.s, s_d);

  if (hold) {
    // After a grasp the object sits in the gripper: the bearing is meaningless. Freeze the
    // basis as if the object were hold_distance ahead on the approach axis.
    n = bearing_null_basis(s_d, p.hold_distance_m);
    return;
  }
  if (d < p.d_min_m) {
    out.status = TaskStatus::kNearObject;
    n = bearing_null_basis(out.s, p.d_min_m);
    return;
  }
  Vec3 e = s_d - out.s;
  if (out.s.dot(s_d) < kAntipodalCos) {
    // Object straight behind the gripper: P_s (s_d − s) = 0 and eq. 2 would stall on an
    // unstable equilibrium. Turn about X_G until regular regulation takes over.
    out.status = TaskStatus::kAntipodal;
    e = Vec3::UnitX();
  }
  out.primary = p.k_gain * interaction_pseudo_inverse(out.s, d) * e;
  n = bearing_null_basis(out.s, d);
}

}  // namespace

Eigen::Matrix<double, 3, 6> interaction_matrix(const Vec3& s, double d) {
  Eigen::Matrix<double, 3, 6> l;
  const Mat3 p_s = Mat3::Identity() - s * s.transpose();
  l.leftCols<3>() = -p_s / d;
  l.rightCols<3>() = skew(s);
  return l;
}

Eigen::Matrix<double, 6, 3> interaction_pseudo_inverse(const Vec3& s, double d) {
  // L Lᵀ = (1 + 1/d²) P_s and P_s⁺ = P_s, so L⁺ = Lᵀ (L Lᵀ)⁺ = d²/(1+d²) [−P_s/d; −[s]×].
  const Mat3 p_s = Mat3::Identity() - s * s.transpose();
  const double c = d * d / (1.0 + d * d);
  Eigen::Matrix<double, 6, 3> l_pinv;
  l_pinv.topRows<3>() = -(c / d) * p_s;
  l_pinv.bottomRows<3>() = -c * skew(s);
  return l_pinv;
}

Eigen::Matrix<double, 6, 4> bearing_null_basis(const Vec3& s, double d) {
  const Mat3 p_s = Mat3::Identity() - s * s.transpose();
  const Mat3 s_x = skew(s);
  const Vec3 ex = Vec3::UnitX(), ey = Vec3::UnitY();
  Eigen::Matrix<double, 6, 4> n;
  n.col(0) << s, Vec3::Zero();
  n.col(1) << Vec3::Zero(), s;
  n.col(2) << -s_x * ey, -p_s * ey / d;
  n.col(3) << s_x * ex, p_s * ex / d;
  return n;
}

void TeleopTask::evaluate(const TaskInput& in, TaskOutput& out) const noexcept {
  const Vec3 g_p_o = object_in_tool(in);
  out.distance_m = g_p_o.norm();
  out.s = out.distance_m > 1e-12 ? Vec3(g_p_o / out.distance_m) : Vec3::UnitZ();
  out.error = angle_between_unit(out.s, Vec3::UnitZ());
  out.status = TaskStatus::kOk;
  out.primary.setZero();
  out.basis.resize(6, 6);
  out.basis.setZero();
  if (frame_ == CommandFrame::kTool) {
    out.basis.setIdentity();
  } else {
    // Column j: the tool-frame twist of a unit base-axis motion j.
    const Mat3 rt = in.base_T_tool.linear().transpose();
    out.basis.block<3, 3>(0, 0) = rt;
    out.basis.block<3, 3>(3, 3) = rt;
  }
}

void ApproachAxisTask::evaluate(const TaskInput& in, TaskOutput& out) const noexcept {
  Eigen::Matrix<double, 6, 4> n;
  evaluate_bearing(in, p_, hold_, out, n);
  out.basis.resize(6, 4);
  out.basis = n;
}

void ApproachAxisRollTask::evaluate(const TaskInput& in, TaskOutput& out) const noexcept {
  Eigen::Matrix<double, 6, 4> n;
  evaluate_bearing(in, p_, hold_, out, n);
  if (!hold_ && out.status == TaskStatus::kOk) {
    // Roll about s so the finger axis X_G (projected on the plane normal to s) lies along the
    // object's Y axis (its 9 cm side). The grasp is symmetric: angles are taken modulo π.
    const Mat3 p_s = Mat3::Identity() - out.s * out.s.transpose();
    const Vec3 w = p_s * (in.base_T_tool.linear().transpose() * in.base_T_object.linear().col(1));
    const Vec3 x = p_s * Vec3::UnitX();
    if (w.norm() > 1e-6 && x.norm() > 1e-6) {
      double theta = std::atan2(out.s.dot(x.cross(w)), x.dot(w));
      if (theta > std::numbers::pi / 2) theta -= std::numbers::pi;
      if (theta < -std::numbers::pi / 2) theta += std::numbers::pi;
      out.primary += k_roll_ * theta * n.col(1);
      out.error = std::hypot(out.error, theta);
    }
  }
  out.basis.resize(6, 3);
  out.basis.col(0) = n.col(0);
  out.basis.col(1) = n.col(2);
  out.basis.col(2) = n.col(3);
}

std::unique_ptr<PrimaryTask> make_task(TaskKind kind, const ApproachParams& p) {
  switch (kind) {
    case TaskKind::kTeleop:
      return std::make_unique<TeleopTask>();
    case TaskKind::kApproachAxis:
      return std::make_unique<ApproachAxisTask>(p);
    case TaskKind::kApproachAxisRoll:
      return std::make_unique<ApproachAxisRollTask>(p);
  }
  return nullptr;
}

}  // namespace nudge::control
