#include "nudge/control/task.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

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

constexpr double kNotComputed = std::numeric_limits<double>::quiet_NaN();  // TaskInput::want_error false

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
  out.error = in.want_error ? angle_between_unit(out.s, s_d) : kNotComputed;
  out.basis.resize(6, 4);

  if (hold) {
    // After a grasp the object sits in the gripper: the bearing is meaningless. Freeze the
    // basis as if the object were hold_distance ahead on the approach axis.
    write_bearing_basis(s_d, p.hold_distance_m, out.basis);
    return;
  }
  if (d < p.d_min_m) {
    // The bearing is ill-defined this close (it turns through any angle as the TCP passes
    // the object centre): no regulation, and the operator's directions are those of the
    // regulated state (s = Z_G) at d_min, so they do not turn with the noise of s.
    out.status = TaskStatus::kNearObject;
    write_bearing_basis(s_d, p.d_min_m, out.basis);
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

// Roll about s that turns the finger axis X_G (projected on the plane normal to s) onto the
// object's Y axis (its 9 cm side), modulo π (the grasp is symmetric); 0 when undefined.
double roll_to_object(const TaskInput& in, const Vec3& s) noexcept {
  const Mat3 p_s = Mat3::Identity() - s * s.transpose();
  const Vec3 w = p_s * (in.base_T_tool.linear().transpose() * in.base_T_object.linear().col(1));
  const Vec3 x = p_s * Vec3::UnitX();
  if (w.norm() <= 1e-6 || x.norm() <= 1e-6) return 0.0;
  double theta = std::atan2(s.dot(x.cross(w)), x.dot(w));
  if (theta > std::numbers::pi / 2) theta -= std::numbers::pi;
  if (theta < -std::numbers::pi / 2) theta += std::numbers::pi;
  return theta;
}

// The 5-DoF part shared by ApproachLineTask and AutonomousGraspTask, after evaluate_bearing
// (basis: the 4 shifted columns n1..n4): the roll, and the motion of the aim point F_V over
// the sphere of radius d towards the top of the object (where the bearing s is −Z_O), along
// n3 and n4, which keep the bearing. Returns the angle between s and −Z_O.
double add_line_autonomy(const TaskInput& in, double k_roll, double sphere_gain, double d, TaskOutput& out) noexcept {
  const Vec3& s = out.s;
  const double theta_roll = roll_to_object(in, s);
  out.primary += k_roll * theta_roll * out.basis.col(1);
  const Vec3 s_goal = -(in.base_T_tool.linear().transpose() * in.base_T_object.linear().col(2));
  const Vec3 t = s_goal - s * s.dot(s_goal);  // towards s_goal, normal to s
  const double t_norm = t.norm();
  const double line_angle = std::atan2(t_norm, s.dot(s_goal));
  if (in.want_error) out.error = std::sqrt(out.error * out.error + theta_roll * theta_roll + line_angle * line_angle);
  if (t_norm < 1e-9) return line_angle;  // on the line (antipodal: below the object, out of reach)
  // ds/dt = −P_s v / d for a velocity v of F_V: v = −k d θ t̂ turns s towards s_goal at rate k θ.
  const Vec3 v = (-sphere_gain * d * line_angle / t_norm) * t;
  // Translational parts of n3, n4 at F_V (eq. 5); least squares for their coefficients.
  Eigen::Matrix<double, 3, 2> tr;
  tr.col(0) << s.z(), 0.0, -s.x();
  tr.col(1) << 0.0, s.z(), -s.y();
  const Eigen::Matrix2d a = tr.transpose() * tr;
  const double det = a.determinant();
  if (!(det > 1e-6)) return line_angle;  // s far from Z_G: the bearing is regulated first
  const Eigen::Vector2d mu = a.inverse() * (tr.transpose() * v);
  out.primary += mu[0] * out.basis.col(2) + mu[1] * out.basis.col(3);
  return line_angle;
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
  out.error = in.want_error ? angle_between_unit(out.s, Vec3::UnitZ()) : kNotComputed;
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
      if (in.want_error) out.error = std::hypot(out.error, theta);
    }
  }
  out.basis.resize(6, 3);
  out.basis.col(0) = n.col(0);
  out.basis.col(1) = n.col(2);
  out.basis.col(2) = n.col(3);
}

void ApproachLineTask::evaluate(const TaskInput& in, TaskOutput& out) const noexcept {
  evaluate_bearing(in, p_, hold_, out);
  if (!hold_ && out.status == TaskStatus::kOk) add_line_autonomy(in, k_roll_, a_.sphere_gain, out.distance_m, out);
  out.basis.conservativeResize(6, 1);  // n1 (fixed maximum size: no allocation)
}

AutonomousGraspTask::AutonomousGraspTask(ApproachParams p, double k_roll, AutonomyParams a)
    : p_(p), k_roll_(k_roll), a_(a) {
  if (!(p_.aim_offset_m - a_.grasp_depth_m >= p_.d_min_m))
    throw std::invalid_argument(
        "autonomous_grasp: approach.aim_offset_m must be at least approach.d_min_m + autonomy.grasp_depth_m (the "
        "distance at the grasp, aim_offset_m - grasp_depth_m, must be one the task regulates)");
}

void AutonomousGraspTask::evaluate(const TaskInput& in, TaskOutput& out) const noexcept {
  evaluate_bearing(in, p_, hold_, out);
  if (hold_) {
    // The block is held: lift it straight up (base Z), orientation held, by lift_height_m.
    const double z = in.base_T_tool.translation().z();
    if (!lift_started_) {
      lift_started_ = true;
      lift_z0_m_ = z;
    }
    const double rest = lift_z0_m_ + a_.lift_height_m - z;
    const double vz = std::clamp(a_.distance_gain * rest, 0.0, a_.lift_speed_m_s);
    out.primary.setZero();
    out.primary.head<3>() = in.base_T_tool.linear().transpose() * Vec3(0.0, 0.0, vz);
    out.error = in.want_error ? std::max(0.0, rest) : kNotComputed;
  } else if (out.status == TaskStatus::kOk) {
    const double d = out.distance_m;
    const double line_angle = add_line_autonomy(in, k_roll_, a_.sphere_gain, d, out);
    // Distance along the line: stay pregrasp_height_m above the grasp point while the bearing
    // is more than descend_angle_rad off the vertical, all the way down once it is within a
    // quarter of that, linearly in between.
    const double d_grasp = p_.aim_offset_m - a_.grasp_depth_m;
    const double up = std::clamp((line_angle / a_.descend_angle_rad - 0.25) / 0.75, 0.0, 1.0);
    const double d_goal = d_grasp + a_.pregrasp_height_m * up;
    out.primary += (a_.distance_gain * (d - d_goal)) * out.basis.col(0);  // n1 = [s; 0]: d decreases
  }
  out.basis.conservativeResize(6, 0);
}

std::string_view task_name(TaskKind kind) {
  switch (kind) {
    case TaskKind::kTeleop: return "teleop";
    case TaskKind::kApproachAxis: return "approach_axis";
    case TaskKind::kApproachAxisRoll: return "approach_axis_roll";
    case TaskKind::kApproachLine: return "approach_line";
    case TaskKind::kAutonomousGrasp: return "autonomous_grasp";
  }
  return "?";
}

int task_operator_dof(TaskKind kind) {
  switch (kind) {
    case TaskKind::kTeleop: return 6;
    case TaskKind::kApproachAxis: return 4;
    case TaskKind::kApproachAxisRoll: return 3;
    case TaskKind::kApproachLine: return 1;
    case TaskKind::kAutonomousGrasp: return 0;
  }
  return 6;
}

std::unique_ptr<PrimaryTask> make_task(TaskKind kind, const ApproachParams& p, double k_roll, const AutonomyParams& a) {
  switch (kind) {
    case TaskKind::kTeleop:
      return std::make_unique<TeleopTask>();
    case TaskKind::kApproachAxis:
      return std::make_unique<ApproachAxisTask>(p);
    case TaskKind::kApproachAxisRoll:
      return std::make_unique<ApproachAxisRollTask>(p, k_roll);
    case TaskKind::kApproachLine:
      return std::make_unique<ApproachLineTask>(p, k_roll, a);
    case TaskKind::kAutonomousGrasp:
      return std::make_unique<AutonomousGraspTask>(p, k_roll, a);
  }
  return nullptr;
}

std::unique_ptr<PrimaryTask> make_task(TaskKind kind, const ApproachParams& p) {
  switch (kind) {
    case TaskKind::kTeleop:
      return std::make_unique<TeleopTask>();
    case TaskKind::kApproachAxis:
      return std::make_unique<ApproachAxisTask>(p);
    case TaskKind::kApproachAxisRoll:
      return std::make_unique<ApproachAxisRollTask>(p);
    case TaskKind::kApproachLine:
      return std::make_unique<ApproachLineTask>(p);
    case TaskKind::kAutonomousGrasp:
      return std::make_unique<AutonomousGraspTask>(p);
  }
  return nullptr;
}

}  // namespace nudge::control
