#pragma once
// --robot, --base, --tip: the arm of the commands that run the scene (trial, study, loop,
// slave, master, console, demo), over the configuration's robot: section (docs/robots.md).
#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>

#include "command.hpp"
#include "nudge/sim/robot.hpp"
#include "nudge/sim/scene.hpp"

namespace nudge::app {

struct RobotArgs {
  std::string robot, base, tip;
  bool given() const noexcept { return !robot.empty(); }
};

inline void add_robot_options(CLI::App& sub, RobotArgs& a) {
  sub.add_option("--robot", a.robot, "The arm: viper850 (built in, the default) or a URDF file (with --base and --tip)");
  sub.add_option("--base", a.base, "Base link of the URDF chain (with --robot FILE.urdf)");
  sub.add_option("--tip", a.tip, "Flange link of the URDF chain, where the gripper is mounted (with --robot FILE.urdf)");
}

// The arm the options name. Throws UsageError for an incomplete or contradictory set.
inline sim::RobotSpec robot_spec(const RobotArgs& a, const sim::RobotSpec& from_config) {
  if (!a.given()) {
    if (!a.base.empty() || !a.tip.empty()) throw UsageError("--base and --tip need --robot FILE.urdf");
    return from_config;
  }
  sim::RobotSpec s;
  s.qdd_max_rad_s2 = from_config.qdd_max_rad_s2;
  s.place_object = from_config.place_object;  // the scene's rule and gripper mount, whichever arm
  s.mount_xyz_m = from_config.mount_xyz_m;
  s.mount_rpy_deg = from_config.mount_rpy_deg;
  const std::filesystem::path p(a.robot);
  if (p.extension() == ".urdf" || a.robot.find('/') != std::string::npos) {
    if (a.base.empty() || a.tip.empty()) throw UsageError("--robot " + a.robot + " needs --base and --tip");
    s.urdf = std::filesystem::absolute(p).lexically_normal().string();
    s.base_link = a.base;
    s.tip_link = a.tip;
  } else {
    if (!a.base.empty() || !a.tip.empty()) throw UsageError("--base and --tip are for --robot FILE.urdf");
    s.builtin = a.robot;
  }
  return s;
}

// Puts the arm the options name into `scene` (none given: the scene's own, from its
// configuration). Throws UsageError as robot_spec does, std::invalid_argument for an arm
// that cannot be built.
inline void apply_robot(const RobotArgs& a, sim::Scene& scene) {
  const sim::RobotSpec spec = robot_spec(a, scene.robot);
  if (a.given()) sim::set_robot(scene, spec);
}

}  // namespace nudge::app
