#pragma once
// Small rigid-body helpers. Header-only, allocation-free.
#include <cmath>

#include "nudge/math/types.hpp"

namespace nudge {

inline Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return m;
}

// Rotation about the local z axis by angle (rad).
inline Mat3 rot_z(double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Mat3 r;
  r << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return r;
}

inline Pose make_pose(const Mat3& r, const Vec3& p) {
  Pose t = Pose::Identity();
  t.linear() = r;
  t.translation() = p;
  return t;
}

// Rotation vector (axis * angle, rad) of a rotation matrix; robust near 0 and π.
inline Vec3 log_so3(const Mat3& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

inline Mat3 exp_so3(const Vec3& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Mat3::Identity() + skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

// Adjoint that maps a twist expressed in frame b (at b's origin) to frame a (at a's origin).
inline Mat6 adjoint(const Pose& a_T_b) {
  Mat6 ad = Mat6::Zero();
  const Mat3& r = a_T_b.linear();
  ad.topLeftCorner<3, 3>() = r;
  ad.topRightCorner<3, 3>() = skew(a_T_b.translation()) * r;
  ad.bottomRightCorner<3, 3>() = r;
  return ad;
}

template <typename Derived>
inline bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

inline bool all_finite(const Pose& t) { return t.matrix().allFinite(); }

}  // namespace nudge
