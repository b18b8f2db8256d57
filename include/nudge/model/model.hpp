#pragma once
// Constant serial-arm model and per-tick kinematic data (the Pinocchio/MuJoCo split):
// a Model is built once (setup may allocate and throw); forward_kinematics and the
// Jacobians write into a caller-owned Data and never allocate.
//
// Canonical chain: every joint moves about (revolute) or along (prismatic) the local z
// axis of its joint frame, so that
//   base_T_flange = Π_{i<nq} [ parent_T_joint_i · Motion_z(q_i + q_offset_i) ] · last_T_flange
// A DH table or a URDF chain with arbitrary axes is brought to this form when loaded.
// nq is 6 (a non-redundant arm) or 7 (a redundant one); joints from nq on are padding.
#include <array>
#include <cstdint>
#include <string>

#include "nudge/math/types.hpp"

namespace nudge::model {

enum class JointType { kRevolute, kPrismatic };

struct Joint {
  std::string name;
  JointType type = JointType::kRevolute;
  Pose parent_T_joint = Pose::Identity();  // previous joint frame (after its motion) -> this joint frame
  double q_offset = 0.0;                   // added to q before the motion (rad or m)
  double q_min = 0.0, q_max = 0.0;         // position limits (rad or m)
  double qd_max = 0.0;                     // velocity limit (rad/s or m/s), > 0
  double qdd_max = 0.0;                    // acceleration limit (rad/s² or m/s²), > 0
};

// Which frame of the arm a quantity refers to.
enum class Frame {
  kFlange,  // F_e, the robot's mounting flange
  kTool,    // F_G = F_e · flange_T_tool, the gripper frame of the paper
};

struct Model {
  std::string name;
  int nq = 6;  // joints of the arm: 6 or 7 (finalize() checks)
  std::array<Joint, kMaxDof> joints;
  Pose last_T_flange = Pose::Identity();  // last joint frame (after its motion) -> flange F_e
  Pose flange_T_tool = Pose::Identity();  // F_e -> gripper frame F_G
  // The robot's start pose (rad): inside the limits, away from singularities, tool over the
  // workspace. Checked by finalize() when nonzero.
  JointVec q_home = JointVec::Zero();

  // Derived in finalize(): limits as vectors and the wrist structure. The padding entries
  // (from nq on) get benign limits (±1, 1, 1) so that per-joint code over kMaxDof entries
  // leaves a padding joint at rest without dividing by zero.
  JointVec q_min = JointVec::Zero(), q_max = JointVec::Zero();
  JointVec qd_max = JointVec::Zero(), qdd_max = JointVec::Zero();
  bool spherical_wrist = false;  // 6-DoF, axes 4, 5, 6 revolute and meeting in one point
  Vec3 joint4_p_wrist = Vec3::Zero();  // that point, in joint 4's frame (constant there)
  double characteristic_length_m = 1.0;  // scales linear vs. angular parts (reach of the arm)

  // Filled by finalize() for forward_kinematics: the rotation of each parent_T_joint
  // (entries 0..nq-1) and of last_T_flange (entry nq) as a signed axis permutation when it is
  // one within 1e-15 (DH rows with α ∈ {0, ±π/2}, most URDFs), so composing it needs no
  // multiplication. The default (index[0] = -1) means "general rotation": a Model that
  // was not finalized still gets correct kinematics. Call finalize() again after editing
  // joints or last_T_flange.
  struct AxisPermutation {
    std::int8_t index[3] = {-1, -1, -1};  // column j of the rotation is sign[j] · e_index[j]
    double sign[3] = {1.0, 1.0, 1.0};
  };
  std::array<AxisPermutation, kMaxDof + 1> fk_rotation;
};

// Checks nq and the joints (finite transforms, q_min < q_max, positive rate limits), fills
// the derived fields and detects a spherical wrist. Throws std::invalid_argument on bad input.
void finalize(Model& model);

struct Data {
  std::array<Pose, kMaxDof> base_T_joint;  // joint frames after their motion; z = joint axis (first nq)
  Pose base_T_flange = Pose::Identity();
  Pose base_T_tool = Pose::Identity();
  Vec3 base_p_wrist = Vec3::Zero();  // wrist centre (valid when model.spherical_wrist)
};

// Fills data for joint positions q (the first nq entries are used). No allocation; q must
// be finite.
void forward_kinematics(const Model& model, const JointVec& q, Data& data);

// True when forward_kinematics gives the same bits for both models at every q: the same
// chain, offsets, joint types, flange, tool and wrist point (names and limits may differ).
bool same_kinematics(const Model& a, const Model& b) noexcept;

const Pose& frame_pose(const Data& data, Frame frame);

// Geometric Jacobian mapping q̇ to the twist [v; ω] of the frame's origin, expressed in
// the base frame (columns from nq on are zero). Requires forward_kinematics for the same q.
void jacobian_base(const Model& model, const Data& data, Frame frame, Jacobian& j);

// Same twist expressed in the frame itself (body coordinates).
void jacobian_local(const Model& model, const Data& data, Frame frame, Jacobian& j);

// For each joint i, an upper bound of ‖∂p_tool/∂q_i‖ (m/rad; 1 for a prismatic joint) over
// every configuration within the limits: the sum of the link offsets from joint i to the
// tool, with the largest travel of the prismatic joints in between. So for any two
// configurations a, b within the limits, ‖p_tool(b) − p_tool(a)‖ ≤ Σ_i |b_i − a_i| · bound_i
// (the straight joint-space path stays within the limits). Padding entries are 0.
JointVec tool_lever_bound_m(const Model& model);

// True when every q_i (i < nq) lies inside [q_min, q_max] and the padding is zero.
bool within_limits(const Model& model, const JointVec& q);

}  // namespace nudge::model
