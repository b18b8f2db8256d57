#include "nudge/model/robots.hpp"

#include <numbers>

#include "nudge/math/lie.hpp"

namespace nudge::model {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Tz(d)·Tx(a)·Rx(α): the fixed part of a standard DH row.
Pose dh_fixed(const DhRow& r) {
  Pose t = Pose::Identity();
  t.translate(Vec3(0, 0, r.d_m));
  t.translate(Vec3(r.a_m, 0, 0));
  t.rotate(Eigen::AngleAxisd(r.alpha_rad, Vec3::UnitX()));
  return t;
}

}  // namespace

Model from_dh(const std::string& name, const std::array<DhRow, 6>& dh, const Pose& last_T_flange,
              const JointVec& q_min, const JointVec& q_max, const JointVec& qd_max, const JointVec& qdd_max) {
  Model m;
  m.name = name;
  m.nq = 6;
  for (int i = 0; i < 6; ++i) {
    Joint& j = m.joints[i];
    j.name = "joint" + std::to_string(i + 1);
    j.type = JointType::kRevolute;
    j.parent_T_joint = i == 0 ? Pose::Identity() : dh_fixed(dh[i - 1]);
    j.q_offset = dh[i].theta_offset_rad;
    j.q_min = q_min[i];
    j.q_max = q_max[i];
    j.qd_max = qd_max[i];
    j.qdd_max = qdd_max[i];
  }
  m.last_T_flange = dh_fixed(dh[5]) * last_T_flange;
  finalize(m);
  return m;
}

Model viper850(const Pose& flange_T_tool) {
  const double pi = std::numbers::pi;
  const std::array<DhRow, 6> dh{{
      {0.075, 0.335, -pi / 2, 0.0},
      {0.365, 0.0, 0.0, 0.0},
      {0.090, 0.0, -pi / 2, -pi},
      {0.0, 0.405, pi / 2, 0.0},
      {0.0, 0.0, -pi / 2, 0.0},
      {0.0, 0.0, 0.0, -pi},
  }};
  Pose wrist_T_flange = Pose::Identity();
  wrist_T_flange.translate(Vec3(0, 0, 0.1816));
  JointVec q_min = JointVec::Zero(), q_max = JointVec::Zero(), qd_max = JointVec::Zero(), qdd_max = JointVec::Zero();
  q_min.head<6>() << -170, -190, -29, -190, -120, -360;
  q_max.head<6>() << 170, 45, 256, 190, 120, 360;
  // Rated joint speeds of the Adept Viper s850 (deg/s).
  qd_max.head<6>() << 328, 300, 375, 375, 375, 600;
  // Not published by Adept: a conservative value for teleoperation (deg/s²).
  qdd_max.head<6>() << 600, 600, 600, 1200, 1200, 1200;
  Model m = from_dh("viper850", dh, wrist_T_flange, q_min * kDeg, q_max * kDeg, qd_max * kDeg, qdd_max * kDeg);
  m.flange_T_tool = flange_T_tool;
  m.q_home = viper850_home();
  finalize(m);
  return m;
}

}  // namespace nudge::model
