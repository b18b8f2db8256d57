#pragma once
// MJCF generated from nudge's robot Model, so MuJoCo and nudge share one source of truth
// for the kinematics. Body i of the arm sits at parent_T_joint_i · Motion_z(q_offset_i) in
// body i−1 and carries a hinge (or slide) about its local z axis, so with hinge angle q_i
// its frame is parent_T_joint_i · Motion_z(q_i + q_offset_i) — exactly the joint frame of
// model::forward_kinematics. Sites "flange" (last_T_flange) and "tool" (· flange_T_tool)
// sit in body 6. Joint ranges are the model's limits.
#include <string>

#include "nudge/model/model.hpp"
#include "nudge/physics/options.hpp"

namespace nudge::physics {

// Names used in the generated MJCF.
namespace mjcf_names {
inline constexpr const char* kFlangeSite = "flange";
inline constexpr const char* kToolSite = "tool";
inline constexpr const char* kObjectBody = "object";
inline constexpr const char* kObjectJoint = "object_free";
inline constexpr const char* kObjectGeom = "object_geom";
inline constexpr const char* kTableGeom = "table_top";
inline constexpr const char* kFingerJointLeft = "finger_left";    // +y side of the tool frame
inline constexpr const char* kFingerJointRight = "finger_right";  // −y side
inline constexpr const char* kPadGeomLeft = "pad_left";
inline constexpr const char* kPadGeomRight = "pad_right";
inline constexpr const char* kFingerActLeft = "finger_left_act";
inline constexpr const char* kFingerActRight = "finger_right_act";
inline constexpr const char* kGripperBody = "gripper";
}  // namespace mjcf_names

// Collision categories (contype = own bit, conaffinity = bits it collides with): the table
// collides with robot and block, the block with table and robot, robot geoms with table and
// block but never with each other (no link-link collisions: cheap, and the arm cannot
// reach itself in this task).
inline constexpr int kCollideTable = 1, kCollideObject = 2, kCollideRobot = 4;

// The whole scene as an MJCF document. Throws std::invalid_argument on bad options
// (validate()) or a model MuJoCo cannot represent.
std::string make_mjcf(const model::Model& model, const PhysicsOptions& options);

}  // namespace nudge::physics
