#pragma once
// Fixed-size linear-algebra vocabulary shared by every nudge module.
// Twists are ordered [v; ω] (linear first), wrenches [f; τ].
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace nudge {

// Joint-space vectors have room for the arms nudge drives: 6-DoF arms and 7-DoF redundant
// arms (Franka Panda, KUKA iiwa, Kinova Gen3). A Model has nq (6 or 7) joints; the entries
// of a JointVec from nq on are zero (the padding), so fixed-size code runs for either arm
// without allocation, and per-joint loops over kMaxDof leave the padding at rest.
inline constexpr int kMaxDof = 7;

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Pose = Eigen::Isometry3d;  // a_T_b maps coordinates in frame b to frame a

using JointVec = Eigen::Matrix<double, kMaxDof, 1>;
using Jacobian = Eigen::Matrix<double, 6, kMaxDof>;      // columns from nq on are zero
using JointInverse = Eigen::Matrix<double, kMaxDof, 6>;  // twist -> joint velocities (rows from nq on zero)
using JointMat = Eigen::Matrix<double, kMaxDof, kMaxDof>;
using Twist = Vec6;   // [v; ω]
using Wrench = Vec6;  // [f; τ]

// Up to 6 operator (or task) directions, fixed capacity so nothing allocates.
using DirVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
using DirBasis = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6>;

}  // namespace nudge
