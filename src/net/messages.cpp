#include <cmath>

#include "nudge/net/messages.hpp"

namespace nudge::net {
namespace {

bool finite_pose(const Pose& p) { return p.matrix().allFinite(); }
// Energies are monotone sums of |power|·dt: negative or non-finite values are corrupt.
bool energy_ok(const Vec6& e) { return e.allFinite() && (e.array() >= 0.0).all(); }

}  // namespace

const char* invalid_reason(const CommandMsg& m) noexcept {
  if (m.sequence == 0) return "sequence number 0";
  if (!m.master.x.allFinite()) return "non-finite handle position";
  if (!m.master.xd.allFinite()) return "non-finite handle velocity";
  if (!m.lambda.allFinite()) return "non-finite lambda";
  if (m.lambda_dof < 0 || m.lambda_dof > 6) return "lambda_dof out of range";
  if (!energy_ok(m.energy_in_J)) return "invalid passivity energy";
  if (static_cast<std::uint8_t>(m.handover) > static_cast<std::uint8_t>(Handover::kTakeOver)) return "unknown handover request";
  return nullptr;
}

const char* invalid_reason(const StateMsg& m) noexcept {
  if (m.sequence == 0) return "sequence number 0";
  if (!m.q.allFinite() || !m.qd.allFinite() || !m.qd_command.allFinite()) return "non-finite joint state";
  if (!std::isfinite(m.gripper_opening_m)) return "non-finite gripper opening";
  if (!finite_pose(m.base_T_tool) || !finite_pose(m.base_T_object)) return "invalid pose (non-finite or zero quaternion)";
  if (m.cue_dof < 0 || m.cue_dof > 6) return "cue_dof out of range";
  if (!m.cues.allFinite() || !m.cue_wrench.allFinite() || !m.operator_basis.allFinite()) return "non-finite cues";
  if (!std::isfinite(m.cost)) return "non-finite cost";
  if (!energy_ok(m.energy_in_J)) return "invalid passivity energy";
  return nullptr;
}

}  // namespace nudge::net
