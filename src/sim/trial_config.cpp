// The trial configuration: the whole YAML file (control, scene, operator, master, trial).
#include <filesystem>
#include <string>

#include <yaml-cpp/yaml.h>

#include "nudge/sim/trial.hpp"

namespace nudge::sim {
namespace {

control::MasterDynamicsParams read_master(config::Reader& r, control::MasterDynamicsParams p) {
  std::array<double, 6> m, c;
  for (int j = 0; j < 6; ++j) m[j] = p.mass[j], c[j] = p.viscous[j];
  m = r.get_array<6>("mass", m, 1e-6, 1e3);
  c = r.get_array<6>("viscous", c, 0.0, 1e3);
  for (int j = 0; j < 6; ++j) p.mass[j] = m[j], p.viscous[j] = c[j];
  p.workspace_radius_m = r.get_positive("workspace_radius_m", p.workspace_radius_m, 10.0);
  p.rotation_limit_rad = r.get_positive("rotation_limit_rad", p.rotation_limit_rad, 6.3);
  p.wall_stiffness_N_per_m = r.get_positive("wall_stiffness_N_per_m", p.wall_stiffness_N_per_m, 1e6);
  p.wall_stiffness_Nm_per_rad = r.get_positive("wall_stiffness_Nm_per_rad", p.wall_stiffness_Nm_per_rad, 1e4);
  r.finish();
  return p;
}

TrialConfig read_config(config::Reader& root, const std::filesystem::path& config_dir) {
  TrialConfig c;
  {
    config::Reader s = root.section("control");
    c.control = control::read_control_settings(s);
  }
  const bool robot_given = root.has("robot");
  RobotSpec robot;
  {
    config::Reader s = root.section("robot");
    robot = read_robot(s, config_dir);
  }
  {
    config::Reader s = root.section("scene");
    Scene base = default_scene();
    base.robot = robot;  // the scene's own checks (q_home_deg) are the arm's
    c.scene = read_scene(s, base);
  }
  if (robot_given) {
    try {
      set_robot(c.scene, robot);
    } catch (const std::exception& e) {
      throw config::ConfigError(root.path().empty() ? std::string("robot: ") + e.what()
                                                    : root.path() + ".robot: " + e.what());
    }
  }
  {
    config::Reader s = root.section("operator");
    c.population = read_population(s, c.control.common.dt_s);  // the delay limit depends on the tick
  }
  {
    config::Reader s = root.section("master");
    c.master = read_master(s, c.master);
  }
  {
    config::Reader s = root.section("trial");
    auto& t = c.trial;
    t.time_limit_s = s.get_positive("time_limit_s", t.time_limit_s, 3600.0);
    t.motion_threshold_m_s = s.get_positive("motion_threshold_m_s", t.motion_threshold_m_s, 1.0);
    t.motion_threshold_rad_s = s.get_positive("motion_threshold_rad_s", t.motion_threshold_rad_s, 10.0);
    t.log_decimation = s.get_int("log_decimation", t.log_decimation, 1, 1000000);
    t.log_enabled = s.get_bool("log_enabled", t.log_enabled);
    s.finish();
  }
  root.finish();  // unknown top-level sections
  return c;
}

}  // namespace

TrialConfig default_trial_config() { return TrialConfig{}; }

namespace {
// yaml-cpp may throw while a value is converted: report it as a configuration error too.
TrialConfig read_config_checked(config::Reader& r, const std::string& origin, const std::filesystem::path& dir) {
  try {
    return read_config(r, dir);
  } catch (const YAML::Exception& e) {
    throw config::ConfigError(origin + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}
}  // namespace

TrialConfig load_trial_config(const std::string& path) {
  config::Reader r = config::Reader::from_file(path);
  return read_config_checked(r, path, std::filesystem::path(path).parent_path());
}

TrialConfig parse_trial_config(const std::string& yaml, const std::string& origin) {
  config::Reader r = config::Reader::from_string(yaml, origin);
  return read_config_checked(r, origin, {});
}

}  // namespace nudge::sim
