#pragma once
// A ros2_control arm as a nudge slave (backend "ros2", docs/ros2.md), over Cyclone DDS with
// rmw_cyclonedds's wire names, without a ROS 2 installation:
//
//   in   <joint_states_topic>  sensor_msgs/JointState   by joint name, any order, extra joints ignored
//   out  /<controller>/commands std_msgs/Float64MultiArray  joint velocities (rad/s) in joint_names order,
//                               for a forward_command_controller / JointGroupVelocityController
//   out  <gripper_topic>       std_msgs/Bool            true = close (empty topic: no gripper)
//
// QoS (as ros2_control's controllers and joint_state_broadcaster use them, rclcpp's
// "system default" = reliable, volatile, keep last):
//   joint states: reader best effort, volatile, keep last 1 (matches reliable and best-effort
//                 writers: a reliable reader would match only reliable ones)
//   commands, gripper: writer reliable, volatile, keep last 1
//
// Threads. Construction and destruction (not real-time) make the participant, the topics,
// a reader listener and a writer thread; they throw std::invalid_argument / std::runtime_error.
// Cyclone's listener thread takes each JointState (deserializing allocates there, never in the
// tick), matches the names, drops bad samples (missing joint, NaN/inf, a stamp older than the
// last accepted one) and leaves the good ones in a triple buffer (net::Mailbox). step() (the
// 1 kHz tick) reads that buffer, puts the command in a second triple buffer and wakes the
// writer thread (std::atomic::notify_one: a futex wake, no allocation); the writer thread
// does the dds_write (which allocates inside Cyclone). So step() allocates nothing, takes no
// lock and does no I/O (tests/ros2/test_ros2_slave.cpp counts allocations).
//
// Staleness: no accepted joint state for stale_after_s (counted in step()'s dt, so a fake
// clock can test it) -> step() commands zero velocity and returns kFault: the loop latches
// its fault stop, as for any other slave fault. Between joint states (drivers publish them at
// 50-500 Hz) state().q holds the newest and state().t_s = its stamp + the time since, so the
// loop's heartbeat (a 1 kHz slave's) watches this process and stale_after_s the arm.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "nudge/hw/slave.hpp"
#include "nudge/net/transport.hpp"

namespace nudge::ros2 {

struct Ros2SlaveOptions {
  // Domain id, network interface, unicast peers, security, insecure (as for `nudge slave`: a
  // network other than loopback needs DDS Security or `insecure`). Its `partition` is not used.
  net::DdsOptions dds = default_dds();
  // DDS partition: "" = the default partition, the one ROS 2 uses. Set one only to isolate
  // nudge and a ROS 2 setup configured for it from the other nodes of the domain.
  std::string partition;
  std::string joint_states_topic = "/joint_states";
  std::string controller = "forward_velocity_controller";  // -> /<controller>/commands
  std::string gripper_topic = "/gripper/command";           // "" = no gripper topic
  // The arm's joints in the order nudge's model numbers them (and the controller's `joints`
  // parameter lists them); empty = the model's joint names.
  std::vector<std::string> joint_names;
  double stale_after_s = 0.1;  // (0, 10]: joint_state_broadcaster publishes at 50-100 Hz
  // reset() waits this long for the first joint state and the controller's command reader.
  double connect_timeout_s = 10.0;  // (0, 600]

  // As ROS 2 reads its environment: ROS_DOMAIN_ID (if set) as domain; ROS_LOCALHOST_ONLY=1:
  // network interface lo. Throws std::invalid_argument for a ROS_DOMAIN_ID out of [0, 232].
  static net::DdsOptions default_dds();
  // Throws std::invalid_argument: bad topic or controller names, bad joint names, stale_after_s.
  void validate() const;
  std::string commands_topic() const { return "/" + controller + "/commands"; }
};

// "/joint_states" -> "rt/joint_states" (rmw_cyclonedds's topic prefix). Throws
// std::invalid_argument for a name that is not a valid absolute or relative ROS 2 topic name.
std::string dds_topic_name(const std::string& ros_topic);

struct Ros2SlaveCounters {
  std::uint64_t received = 0;          // JointState samples taken
  std::uint64_t accepted = 0;          // ... and used
  std::uint64_t missing_joint = 0;     // dropped: a joint of joint_names not in the message
  std::uint64_t non_finite = 0;        // dropped: NaN/inf position or velocity of one of our joints
  std::uint64_t out_of_order = 0;      // dropped: stamp older than the last accepted one
  std::uint64_t malformed = 0;         // dropped: position/velocity arrays not as long as name
  std::uint64_t commands_published = 0, write_errors = 0;
  std::uint64_t stale_faults = 0;      // step() calls that faulted on stale joint states
  int matched_command_readers = 0;     // of the commands topic
  int matched_joint_state_writers = 0; // of the joint states topic
};

class Ros2Slave final : public hw::Slave {
 public:
  // `model_joint_names`: the model's nq joint names (used when options.joint_names is empty).
  Ros2Slave(const Ros2SlaveOptions& options, const std::vector<std::string>& model_joint_names);
  ~Ros2Slave() override;
  Ros2Slave(const Ros2Slave&) = delete;
  Ros2Slave& operator=(const Ros2Slave&) = delete;

  std::string_view name() const override { return "ros2"; }
  // The real arm cannot be moved to q0: reset() waits (connect_timeout_s) for a joint state
  // and for the controller's command reader, takes the measured joints as the state, keeps
  // the object pose and restarts the staleness clock. Throws std::runtime_error naming the
  // topic when the arm or the controller does not answer in time.
  void reset(const JointVec& q0, const Pose& base_T_object) override;
  hw::SlaveStatus step(const hw::SlaveCommand& cmd, double dt_s) noexcept override;
  const hw::SlaveState& state() const noexcept override { return state_; }

  Ros2SlaveCounters counters() const;  // non-real-time (any thread)
  // Blocks (bounded) until a joint state has been accepted and the commands topic has a
  // matched reader. Non-real-time.
  bool wait_for_arm(double timeout_s) const;
  const std::vector<std::string>& joint_names() const noexcept { return names_; }

  struct Impl;

 private:
  std::vector<std::string> names_;
  std::unique_ptr<Impl> impl_;
  hw::SlaveState state_;
  double since_fresh_s_ = 0.0;
  double last_stamp_s_ = 0.0;
  bool have_state_ = false;
};

}  // namespace nudge::ros2
