#pragma once
// Fixed-size linear-algebra vocabulary shared by every nudge module.
// Twists are ordered [v; ω] (linear first), wrenches [f; τ].
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace nudge {

inline constexpr int kArmDof = 6;  // nudge's control laws assume a non-redundant 6-DoF arm

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Pose = Eigen::Isometry3d;  // a_T_b maps coordinates in frame b to frame a

using JointVec = Eigen::Matrix<double, kArmDof, 1>;
using Jacobian = Eigen::Matrix<double, 6, kArmDof>;
using Twist = Vec6;   // [v; ω]
using Wrench = Vec6;  // [f; τ]

// Up to 6 operator (or task) directions, fixed capacity so nothing allocates.
using DirVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
using DirBasis = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6>;

}  // namespace nudge
