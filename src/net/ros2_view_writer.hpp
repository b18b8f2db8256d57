#pragma once
// Internal to src/net: the writers of what nudge shows ROS 2 tools, in the default partition
// (docs/ros2.md): /joint_states (sensor_msgs/JointState), /tf and /tf_static
// (tf2_msgs/TFMessage, runtime/ros2_view.hpp's frames), /nudge/guidance
// (std_msgs/Float64MultiArray, runtime::kGuidanceFields) and, once, /robot_description
// (std_msgs/String). One implementation for `nudge slave` (SlaveEndpoint, from its writer
// thread) and `nudge loop --ros2-topics` (Ros2TopicsPublisher, from its log thread).
//
// Construction (non-RT) makes the topics and writers on the given participant, with the QoS
// tf2_ros, robot_state_publisher and joint_state_broadcaster use, and writes /tf_static and
// /robot_description. The write_* calls prepare nothing: buffers (frame ids, joint names, the
// guidance dimension) are made here; Cyclone serializes (and allocates) inside dds_write, so
// they belong on a non-real-time thread, never in the tick.
#include <dds/dds.h>

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "builtin_interfaces/msg/Time.h"
#include "geometry_msgs/msg/TransformStamped.h"
#include "nudge/math/types.hpp"
#include "nudge/runtime/ros2_view.hpp"
#include "std_msgs/msg/MultiArrayDimension.h"

namespace nudge::net::detail {

struct Ros2ViewWriterOptions {
  std::vector<std::string> joint_names;  // 1..kMaxDof
  std::string ros_namespace;             // joint states and robot_description under /<ns>/
  bool joint_states = true;              // /joint_states
  bool tf_and_guidance = true;           // /tf, /nudge/guidance (and /tf_static with flange_T_tool)
  std::optional<Pose> flange_T_tool;     // /tf_static flange -> tool, /tf base -> flange; none: base -> tool
  std::string robot_description;         // "" = not published
};

class Ros2ViewWriter {
 public:
  // check(entity, what) returns the entity or throws (std::runtime_error with the reason).
  using Check = std::function<dds_entity_t(dds_entity_t, const std::string&)>;
  Ros2ViewWriter(dds_entity_t participant, Ros2ViewWriterOptions options, const Check& check);
  // The messages' buffers point into the members: neither copied nor moved.
  Ros2ViewWriter(const Ros2ViewWriter&) = delete;
  Ros2ViewWriter& operator=(const Ros2ViewWriter&) = delete;

  // n = the number of joints; q, qd their values (rad, rad/s).
  void write_joint_states(const double* q, const double* qd, const builtin_interfaces_msg_dds__Time_& stamp) noexcept;
  void write_tf(const runtime::TfInput& in, const builtin_interfaces_msg_dds__Time_& stamp) noexcept;
  void write_guidance(const runtime::GuidanceValues& g) noexcept;

  const Ros2ViewWriterOptions& options() const noexcept { return opt_; }
  const Pose* flange_T_tool() const noexcept { return opt_.flange_T_tool ? &*opt_.flange_T_tool : nullptr; }

 private:
  void fill_transform(const runtime::TfTransform& t, geometry_msgs_msg_dds__TransformStamped_& out) noexcept;

  Ros2ViewWriterOptions opt_;
  std::array<char*, kMaxDof> name_ptrs_{};
  std::array<std::string, 4> frame_ids_;  // by runtime::TfFrame
  std::string guidance_label_ = "guidance";
  std_msgs_msg_dds__MultiArrayDimension_ guidance_dim_{};
  runtime::GuidanceArray guidance_{};
  dds_entity_t js_writer_ = 0, tf_writer_ = 0, guidance_writer_ = 0;
};

}  // namespace nudge::net::detail
