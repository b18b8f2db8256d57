#pragma once
// The slave arm behind one interface, so the kinematic slave and the MuJoCo physics slave
// are interchangeable in trials, studies, the console and the DDS slave process.
// reset() is non-real-time (may allocate, may throw); step() is real-time (no allocation,
// no exceptions) and advances the slave by dt under a joint-velocity command.
#include <cstdint>
#include <string_view>

#include "nudge/math/types.hpp"

namespace nudge::sim {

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

enum class SlaveStatus { kOk, kClamped, kFault };

class Slave {
 public:
  virtual ~Slave() = default;
  virtual std::string_view name() const = 0;
  virtual void reset(const JointVec& q0, const Pose& base_T_object) = 0;
  virtual SlaveStatus step(const SlaveCommand& cmd, double dt_s) noexcept = 0;
  virtual const SlaveState& state() const noexcept = 0;
};

}  // namespace nudge::sim
