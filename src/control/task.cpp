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

// n1..n4 of eq. 5 written straight into the first four columns of `n` (vector algebra
// instead of building P_s and [s]x: this runs every tick).
template <typename Basis>
inline void write_bearing_basis(const Vec3& s, double d, Basis& n) {
  const double inv_d = 1.0 / d;
  n.col(0) << s, Vec3::Zero();
  n.col(1) << Vec3::Zero(), s;
  // −[s]x e_y = (s_z, 0, −s_x);  −P_s e_y / d = −(e_y − s s_y)/d
  n.col(2) << s.z(), 0.0, -s.x(), s.x() * s.y() * inv_d, (s.y() * s.y() - 1.0) * inv_d, s.z() * s.y() * inv_d;
  // [s]x e_x = (0, s_z, −s_y);  P_s e_x / d = (e_x − s s_x)/d
  n.col(3) << 0.0, s.z(), -s.y(), (1.0 - s.x() * s.x()) * inv_d, -s.y() * s.x() * inv_d, -s.z() * s.x() * inv_d;
}

// Shared by the bearing tasks: s, d, status, the primary twist of eq. 2 and the basis of
// eq. 5 (4 columns of out.basis).
// Twists computed for F_V (origin r behind the TCP on Z_G) expressed for F_G:
// v_G = v_V + ω × (r Z_G) = v_V + r (ω_y, −ω_x, 0).
template <typename T>
inline void shift_twist_to_tool(double r, T&& u) {
  const double wx = u[3], wy = u[4];
  u[0] += r * wy;
  u[1] -= r * wx;
}

void evaluate_bearing_at(const TaskInput& in, const ApproachParams& p, bool hold, TaskOutput& out);

void evaluate_bearing(const TaskInput& in, const ApproachParams& p, bool hold, TaskOutput& out) {
  evaluate_bearing_at(in, p, hold, out);
  const double r = p.aim_offset_m;
  if (r == 0.0) return;
  shift_twist_to_tool(r, out.primary);
  for (int i = 0; i < out.basis.cols(); ++i) shift_twist_to_tool(r, out.basis.col(i));
}

void evaluate_bearing_at(const TaskInput& in, const ApproachParams& p, bool hold, TaskOutput& out) {
  const Vec3 s_d = Vec3::UnitZ();  // Z_G is the approach axis
  const Vec3 g_p_o = object_in_tool(in) + p.aim_offset_m * s_d;  // seen from F_V
  const double d = g_p_o.norm();
  out.distance_m = d;
  out.status = TaskStatus::kOk;
  out.primary.setZero();
  out.s = d > 1e-12 ? Vec3(g_p_o / d) : s_d;
  out.error = angle_between_unit(out.s, s_d);
  out.basis.resize(6, 4);

  if (hold) {
    // After a grasp the object sits in the gripper: the bearing is meaningless. Freeze the
    // basis as if the object were hold_distance ahead on the approach axis.
    write_bearing_basis(s_d, p.hold_distance_m, out.basis);
    return;
  }
  if (d < p.d_min_m) {
    out.status = TaskStatus::kNearObject;
    write_bearing_basis(out.s, p.d_min_m, out.basis);
    return;
  }
  Vec3 e = s_d - out.s;
  if (out.s.dot(s_d) < kAntipodalCos) {
    // Object straight behind the gripper: P_s (s_d − s) = 0 and eq. 2 would stall on an
    // unstable equilibrium. Turn about X_G until regular regulation takes over.
    out.status = TaskStatus::kAntipodal;
    e = Vec3::UnitX();
  }
  // k_G L_s⁺ e with L_s⁺ = d²/(1+d²) [−P_s/d; −[s]x] (see interaction_pseudo_inverse).
  const double c = p.k_gain * d * d / (1.0 + d * d);
  const Vec3 p_s_e = e - out.s * out.s.dot(e);
  out.primary.head<3>() = -(c / d) * p_s_e;
  out.primary.tail<3>() = -c * out.s.cross(e);
  write_bearing_basis(out.s, d, out.basis);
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
  Eigen::Matrix<double, 6, 4> n;
  write_bearing_basis(s, d, n);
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
  evaluate_bearing(in, p_, hold_, out);
}

void ApproachAxisRollTask::evaluate(const TaskInput& in, TaskOutput& out) const noexcept {
  evaluate_bearing(in, p_, hold_, out);
  const Eigen::Matrix<double, 6, 4> n = out.basis.leftCols<4>();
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
