#pragma once
// The arm the control tests drive: the Viper S850 with a 16 cm gripper (F_G 0.16 m along
// the flange's z axis).
#include "nudge/model/robots.hpp"

namespace nudge::test {

inline Pose tool_transform() {
  Pose t = Pose::Identity();
  t.translate(Vec3(0, 0, 0.16));
  return t;
}

inline model::Model viper_with_gripper() { return model::viper850(tool_transform()); }

}  // namespace nudge::test
