#pragma once
// The two 1 kHz streams between `nudge master` and `nudge slave`, as plain fixed-size C++
// structs (no DDS types leak out of src/net). Their wire form is the ROS 2 interface package ros2/nudge_msgs;
// src/net converts field by field. Times (stamp_ns) are nanoseconds of the sender's steady clock; a receiver never compares them with its own clock (the two
// hosts' clocks are not synchronised), except for echoes of its own stamps.
#include <cstdint>

#include "nudge/control/coupling.hpp"
#include "nudge/net/link.hpp"
#include "nudge/math/types.hpp"

namespace nudge::net {

// master -> slave (rt/nudge/operator_command).
struct CommandMsg {
  std::uint64_t session = 0;   // random per master run
  std::uint64_t sequence = 0;  // +1 per master tick, starting at 1
  std::int64_t stamp_ns = 0;   // master clock at send
  control::MasterState master;  // x_M, ẋ_M, clutch (master frame)
  int lambda_dof = 0;
  Vec6 lambda = Vec6::Zero();  // λ as the master computed it (informational)
  bool close_gripper = false;
  Vec6 energy_in_J = Vec6::Zero();  // TDPA, per master axis: energy into the channel at the master port
  std::uint64_t state_sequence_echo = 0;
  Handover handover = Handover::kNone;  // release the link at exit, or take over a silent one
  std::uint32_t link_alarms = 0;        // LinkAlarm bits of the master's side
};

enum class LinkState : std::uint8_t {
  kWaiting = 0,    // no fresh, continuous command stream: the slave is stopping / stopped
  kFollowing = 1,  // commands are fresh: the slave follows them
};

// slave -> master (rt/nudge/slave_state).
struct StateMsg {
  std::uint64_t session = 0;   // random per slave run
  std::uint64_t sequence = 0;
  std::int64_t stamp_ns = 0;   // slave clock at send
  std::uint64_t command_sequence_echo = 0;
  std::int64_t command_stamp_echo_ns = 0;  // master clock (echo)
  std::int64_t command_hold_ns = 0;        // slave clock: arrival of that command -> this send
  JointVec q = JointVec::Zero();
  JointVec qd = JointVec::Zero();
  JointVec qd_command = JointVec::Zero();
  double gripper_opening_m = 0.0;
  bool gripper_closed = false;
  bool object_grasped = false;
  Pose base_T_tool = Pose::Identity();
  Pose base_T_object = Pose::Identity();
  int cue_dof = 0;
  Vec6 cues = Vec6::Zero();        // f (λ space)
  Mat6 operator_basis = Mat6::Zero();  // n_1..n_k in the first k columns (tool frame)
  Wrench cue_wrench = Wrench::Zero();  // f in master axes, scaled by cue_gain (no saturation)
  double cost = 0.0;               // H(q)
  LinkState link_state = LinkState::kWaiting;
  std::uint8_t step_result = 0;
  std::uint32_t guard_flags = 0;
  Vec6 energy_in_J = Vec6::Zero();  // TDPA, per master axis: energy into the channel at the slave port
  // The master session whose commands the slave accepts (0: none): a master uses only the
  // states of a slave that names it here (the slave's acknowledgement of its commander).
  std::uint64_t commander_session = 0;
  std::uint32_t link_alarms = 0;    // LinkAlarm bits of the slave's side
  // Slave-local, not on the link's wire (to_wire ignores them; a received state has the
  // defaults): for the slave's own ROS 2 topics (/nudge/guidance, runtime/ros2_view.hpp).
  Vec6 lambda = Vec6::Zero();       // λ as the slave's controller used it (from cue_dof on: 0)
  double distance_m = 0.0;          // task distance d
  std::uint8_t task_status = 0;     // control::TaskStatus
  std::uint8_t slave_status = 0;    // hw::SlaveStatus of the tick
  bool close_gripper = false;       // the gripper command sent
  bool table_contact = false;
  Vec6 energy_out_J = Vec6::Zero();  // TDPA, per master axis: energy out of the channel at the slave port
};

// Why a received message cannot be used, or nullptr if it can. The receiving endpoint drops
// such a sample as a whole and counts it (EndpointStatus::invalid): non-finite or absurd
// values never reach the controller, and a stream of them goes stale, so the slave stops.
const char* invalid_reason(const CommandMsg& m) noexcept;
const char* invalid_reason(const StateMsg& m) noexcept;

// The version of the two streams' wire form (ros2/nudge_msgs). 2: protocol_version and
// the sender's arm (fingerprint and name) appended to both; 1: before them.
inline constexpr std::uint32_t kProtocolVersion = 2;

// Topic names (ROS 2 convention: "rt/" + the ROS topic name).
inline constexpr const char* kCommandTopic = "rt/nudge/operator_command";
inline constexpr const char* kStateTopic = "rt/nudge/slave_state";
inline constexpr const char* kJointStateTopic = "rt/joint_states";
inline constexpr const char* kCommandType = "nudge_msgs::msg::dds_::OperatorCommand_";
inline constexpr const char* kStateType = "nudge_msgs::msg::dds_::SlaveState_";
inline constexpr const char* kJointStateType = "sensor_msgs::msg::dds_::JointState_";

}  // namespace nudge::net
