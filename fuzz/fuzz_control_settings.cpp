// The `control:` section alone (control::read_control_settings through
// config::Reader::from_string). The input is the section's body; an accepted configuration
// must give, for every condition, a Controller that steps with finite output within the
// Viper's velocity limits and the device's force limits.
#include "fuzz_common.hpp"
#include "nudge/config/reader.hpp"
#include "nudge/model/robots.hpp"

int nudge_fuzz_control_settings(const std::uint8_t* data, std::size_t size) {
  using namespace nudge;
  control::ControlSettings s;
  try {
    config::Reader r = config::Reader::from_string(fuzz::as_string(data, size), "<fuzz>");
    s = control::read_control_settings(r);
  } catch (const config::ConfigError&) {
    return 0;
  }
  static const model::Model robot = [] {
    Pose t = Pose::Identity();
    t.translate(Vec3(0, 0, 0.17));
    return model::viper850(t);
  }();
  JointVec q0 = JointVec::Zero();
  q0 = model::viper850_home();
  Pose obj = Pose::Identity();
  obj.translation() = Vec3(0.55, 0.10, 0.015);
  fuzz::check_controllers(robot, s, q0, obj, 8);
  return 0;
}

NUDGE_FUZZ_ENTRY(control_settings)
