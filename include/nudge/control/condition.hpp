#pragma once
// The paper's experimental conditions (Sect. III-B) and the `control:` configuration
// section from which a Controller is made for any of them.
#include <array>
#include <memory>
#include <string>
#include <string_view>

#include "nudge/config/reader.hpp"
#include "nudge/control/controller.hpp"

namespace nudge::control {

enum class Involvement { kShared, kTeleop };

struct Condition {
  Involvement involvement = Involvement::kShared;
  CouplingMode coupling = CouplingMode::kPositionVelocity;
  bool operator==(const Condition&) const = default;
};

// "S+PV", "S+VV", "T+PV", "T+VV".
std::string to_string(const Condition& c);
Condition parse_condition(std::string_view label);  // throws std::invalid_argument
inline constexpr std::array<Condition, 4> kPaperConditions{{
    {Involvement::kShared, CouplingMode::kPositionVelocity},
    {Involvement::kShared, CouplingMode::kVelocityVelocity},
    {Involvement::kTeleop, CouplingMode::kPositionVelocity},
    {Involvement::kTeleop, CouplingMode::kVelocityVelocity},
}};

struct ControlSettings {
  ControllerConfig common;  // dt, limits, damping, cost (coupling field unused here)
  ApproachParams approach;
  TaskKind shared_task = TaskKind::kApproachAxis;  // or kApproachAxisRoll, kApproachLine, kAutonomousGrasp
  double roll_gain = 1.0;                          // for kApproachAxisRoll, kApproachLine, kAutonomousGrasp
  AutonomyParams autonomy;                         // for kApproachLine, kAutonomousGrasp
  TeleopTask::CommandFrame teleop_frame = TeleopTask::CommandFrame::kTool;
  AxisMap shared_map = AxisMap::shared_default();
  AxisMap teleop_map = AxisMap::identity(6);
  CouplingParams shared_pv, shared_vv, teleop_pv, teleop_vv;

  const CouplingParams& coupling(const Condition& c) const;
};

// Documented defaults (docs/configuration.md).
ControlSettings default_control_settings();

// Reads the `control:` section (keys absent keep their defaults). Throws
// config::ConfigError naming the key on unknown keys or invalid values.
ControlSettings read_control_settings(config::Reader& section);

// The axis map used for a condition (depends on the task's operator DoF).
AxisMap axis_map_for(const ControlSettings& s, const Condition& c);
std::unique_ptr<PrimaryTask> task_for(const ControlSettings& s, const Condition& c);
// DoF the autonomy controls in a condition: 6 − the task's operator DoF (teleoperation: 0).
int autonomous_dof(const ControlSettings& s, const Condition& c);
Controller make_controller(const model::Model& model, const ControlSettings& s, const Condition& c);

}  // namespace nudge::control
