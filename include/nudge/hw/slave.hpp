#pragma once
// The slave arm behind one interface (nudge's hardware-interface layer, as ros2_control's
// hardware_interface): the kinematic slave, the MuJoCo physics slave, a remote slave over
// DDS and a ros2_control arm are interchangeable in trials, studies, the console and the
// DDS slave process. Backends are made in one place: nudge/slaves/slaves.hpp.
//
// Two halves, as libfranka and ros2_control separate them:
//   - non-real-time lifecycle: construction and reset() may allocate, block and throw;
//   - real-time: step() sends one joint-velocity command, advances (or waits for) the arm by
//     dt and returns a status; state() is the newest measurement. No allocation, lock,
//     blocking I/O or exception.
#include <cstdint>
#include <string_view>

#include "nudge/math/types.hpp"

namespace nudge::hw {

struct SlaveCommand {
  JointVec qd = JointVec::Zero();  // joint velocity command (rad/s), already checked by the CommandGuard
  bool close_gripper = false;      // pneumatic gripper valve: true = close
};

struct SlaveState {
  double t_s = 0.0;
  JointVec q = JointVec::Zero();   // measured joints (rad)
  JointVec qd = JointVec::Zero();  // measured joint velocities (rad/s)
  double gripper_opening_m = 0.0;  // distance between the fingers
  bool gripper_closed = false;     // fingers reached the closed state (or stalled on the object)
  Pose base_T_object = Pose::Identity();  // true object pose (the sensor adds noise on top)
  bool object_grasped = false;     // the object is held by the fingers
  bool table_contact = false;      // gripper or arm touches the table (physics slave)
  std::uint64_t joint_limit_clamps = 0;  // ticks in which a joint was stopped at its limit
};

// kClamped: the slave stopped a joint at its limit this tick (counted in
// SlaveState::joint_limit_clamps); kFault: the slave cannot follow (the loop latches a stop).
enum class SlaveStatus { kOk, kClamped, kFault };

class Slave {
 public:
  virtual ~Slave() = default;
  virtual std::string_view name() const = 0;
  virtual void reset(const JointVec& q0, const Pose& base_T_object) = 0;
  virtual SlaveStatus step(const SlaveCommand& cmd, double dt_s) noexcept = 0;
  virtual const SlaveState& state() const noexcept = 0;
};

}  // namespace nudge::hw
