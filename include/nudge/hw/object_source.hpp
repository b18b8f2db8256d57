#pragma once
// Where the controller gets the object pose from (paper Sect. II-A: an exteroceptive
// camera): a simulated camera (sim::SimulatedCamera), a tracker, a ROS 2 topic. Without a
// source the loop uses the slave's true pose.
#include "nudge/hw/master_device.hpp"
#include "nudge/hw/slave.hpp"
#include "nudge/math/types.hpp"

namespace nudge::hw {

class ObjectPoseSource {
 public:
  virtual ~ObjectPoseSource() = default;
  // Real-time (no allocation, lock, I/O or exception): the pose the controller sees this
  // tick. Returns false when there is none (the autonomy then holds still).
  virtual bool sense(const SlaveState& slave, TimeNs now_ns, Pose& base_T_object) noexcept = 0;
};

}  // namespace nudge::hw
