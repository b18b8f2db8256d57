#pragma once
// The ROS 2 recording of a tick: mcap::RecordChannel encoders that turn a TickRecord into
// ROS 2 messages (message encoding "cdr": XCDR1 little-endian, encapsulation header
// 00 01 00 00) with "ros2msg" schemas (ROS 2's .msg text, the nested types' definitions
// appended after a line of 80 '=' and "MSG: pkg/Type", as ros2 bag writes them). The .msg
// texts are third_party/ros2_interfaces', embedded at build time. docs/recording.md lists
// the topics, types and the guidance layout.
//
//   topic                   type                               from TickRecord
//   /joint_states           sensor_msgs/msg/JointState         q_rad, qd_rad_s (effort empty)
//   /nudge/joint_command    std_msgs/msg/Float64MultiArray     qd_command_rad_s
//   /nudge/master/pose      geometry_msgs/msg/PoseStamped      master_p_m, master_q_wxyz
//   /nudge/master/twist     geometry_msgs/msg/TwistStamped     master_twist
//   /nudge/master/wrench    geometry_msgs/msg/WrenchStamped    master_wrench (the force cue sent)
//   /nudge/tool/pose        geometry_msgs/msg/PoseStamped      base_p_tool_m, base_q_tool_wxyz
//   /nudge/object/pose      geometry_msgs/msg/PoseStamped      base_p_object_m, base_q_object_wxyz
//   /nudge/guidance         std_msgs/msg/Float64MultiArray     kGuidanceFields, in that order
//   /tf                     tf2_msgs/msg/TFMessage             runtime::tf_dynamic (ros2_view.hpp): base -> tool
//                                                              (or base -> flange, flange -> tool with
//                                                              Ros2ChannelOptions::flange_T_tool), base -> object;
//                                                              a transform with a non-finite entry is left out
#include <array>
#include <map>
#include <optional>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "nudge/mcap/recorder.hpp"
#include "nudge/runtime/ros2_view.hpp"

namespace nudge::mcap {

struct Ros2ChannelOptions {
  // header.stamp = TickRecord::t_ns + stamp_offset_ns: use RecorderOptions::time_offset_ns,
  // so that stamps equal the MCAP log times.
  std::int64_t stamp_offset_ns = 0;
  std::string base_frame_id = "base";      // tool and object poses (the robot base)
  std::string master_frame_id = "master";  // handle pose, twist and wrench (the device's frame)
  std::string tool_frame_id = "tool";      // /tf child of base_frame_id: the gripper frame F_G
  std::string object_frame_id = "object";  // /tf child of base_frame_id: the object
  std::string flange_frame_id = "flange";  // /tf child of base_frame_id with flange_T_tool
  // The tool's mounting on the flange: given, /tf carries base -> flange and flange -> tool
  // (the frames of `nudge slave`'s live /tf and /tf_static) instead of base -> tool.
  std::optional<Pose> flange_T_tool;
  // For sources that do not have every field (a study's trial logs, docs/recording.md):
  // false: JointState.velocity is empty (ROS 2's "not available"), not the record's qd_rad_s.
  bool joint_velocity = true;
  // Names of kGuidanceFields the source does not have: written as NaN (listed in the
  // channel's metadata "unavailable"). Throws std::invalid_argument on an unknown name.
  std::vector<std::string> guidance_unavailable;
  // false: the source has no device wrench (`nudge slave`: the master's device is remote):
  // /nudge/master/wrench is written with NaN force and torque, and its channel's metadata
  // "unavailable" says "wrench".
  bool master_wrench = true;
  // true: one more channel, /nudge/cue_wrench (geometry_msgs/msg/WrenchStamped, frame
  // master_frame_id): TickRecord::cue_wrench (`nudge slave`: the cue wrench it sends,
  // net::StateMsg::cue_wrench; `nudge master`: the channel force it renders,
  // net::MasterNode::channel_force). Written after the trial channels.
  bool cue_wrench = false;
  // true: two more channels for simulated trials, /nudge/operator/hand_wrench
  // (geometry_msgs/msg/WrenchStamped: hand_wrench, frame master_frame_id) and /nudge/trial
  // (std_msgs/msg/Float64MultiArray: kTrialFields).
  bool trial = false;
};

// /nudge/trial (Ros2ChannelOptions::trial): Float64MultiArray data in this order; phase is
// sim::OperatorPhase, event sim::TrialEvent (the channel's metadata "phases" and "events"
// list their names by value, comma-separated, when given to ros2_channels).
inline constexpr std::array<std::string_view, 4> kTrialFields = {"phase", "event", "clutch", "task_error_rad"};

// /nudge/guidance: Float64MultiArray data, one entry per name, in this order; the layout and
// its indices are in runtime/ros2_view.hpp (shared with `nudge slave`'s live topic). The
// channel's metadata "fields" lists the names, comma-separated.
using runtime::kGuidanceFields;

// The nine channels above, in that order (eleven with options.trial: the two trial channels
// after them; one more with options.cue_wrench, last). A record's
// TickRecord::guidance_unavailable bits are NaN in its /nudge/guidance message, on top of
// options.guidance_unavailable. joint_names: the robot's joints (1..kMaxDof, non-empty, unique), in order; an
// encoder throws (failing the recording) for a record whose n_joints differs. Throws
// std::invalid_argument on bad names. trial_metadata: added to the /nudge/trial channel's
// metadata (the phase and event names).
std::vector<RecordChannel> ros2_channels(const std::vector<std::string>& joint_names,
                                         const Ros2ChannelOptions& options = {},
                                         const std::map<std::string, std::string>& trial_metadata = {});

// The /nudge/guidance values of a record (before the unavailable fields are set to NaN), and
// its /tf input: one mapping for the recording and the live topics of `nudge loop
// --ros2-topics`, so that both show the same numbers.
runtime::GuidanceValues guidance_values(const TickRecord& r) noexcept;
runtime::TfInput tf_input(const TickRecord& r) noexcept;

// The ros2msg schema of a type ("geometry_msgs/msg/PoseStamped" or "geometry_msgs/PoseStamped"):
// its .msg text, then each type it uses (depth first, each once) after a line of 80 '=' and
// "MSG: pkg/Name". Throws std::invalid_argument for a type (or a nested one) not in
// third_party/ros2_interfaces.
std::string ros2msg_schema(std::string_view type);

}  // namespace nudge::mcap
