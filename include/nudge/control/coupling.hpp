#pragma once
// Master/slave coupling (Sect. II-C, III-B): master configuration or velocity -> operator
// commands λ, and the force the master renders: centring spring, damping, force cues.
//
// The master has 6 axes in its own frame, x_M = [x y z rx ry rz] (m, rad): x forward (away
// from the operator, towards the robot), y left, z up; rotations about those axes. An
// AxisMap says which master axis drives each operator direction λ_i and with which sign.
// Master axes that drive nothing are blocked by a stiff virtual spring to zero (in shared
// control two rotations are blocked, as in the paper).
#include <array>

#include "nudge/math/types.hpp"

namespace nudge::control {

enum class CouplingMode {
  kPositionVelocity,  // λ = K_λ x_M (eqs. 7, 12), τ = −B ẋ − K x + f (eqs. 8, 13)
  kVelocityVelocity,  // λ = K_λ,vel ẋ_M (eqs. 10, 15), τ = −B ẋ + f (eqs. 11, 16), clutch
};

struct AxisMap {
  int dof = 0;                       // k operator directions
  std::array<int, 6> axis{};         // master axis index (0..5) driving λ_i
  std::array<double, 6> sign{};      // +1 or −1
  // The paper's shared-control mapping: λ1 (approach, n1) <- x, λ2 (roll about s, n2) <- rx,
  // λ3 (n3, over the sphere) <- y, λ4 (n4) <- z; ry and rz blocked.
  static AxisMap shared_default();
  // Teleoperation: tool-frame twist component j <- master axis j (identity).
  static AxisMap identity(int dof);
  bool valid() const noexcept;  // distinct axes in range, signs ±1
};

struct CouplingParams {
  CouplingMode mode = CouplingMode::kPositionVelocity;
  // Gains per operator direction λ_i (PV: λ per m or rad of handle displacement;
  // VV: λ per m/s or rad/s of handle velocity).
  std::array<double, 6> k_lambda{};
  Vec6 k_spring = Vec6::Zero();   // K_M per master axis (N/m, N·m/rad), PV only
  Vec6 b_damping = Vec6::Zero();  // B_M per master axis (N·s/m, N·m·s/rad)
  double k_block_N_per_m = 2000.0, k_block_Nm_per_rad = 20.0;  // blocked axes
  double b_block_Ns_per_m = 20.0, b_block_Nms_per_rad = 0.2;
  double cue_gain = 1.0;          // scales f before rendering
  double max_force_N = 30.0;      // Virtuose 6D
  double max_torque_Nm = 3.0;
};

struct MasterState {
  Vec6 x = Vec6::Zero();   // handle configuration (m, rad), master frame
  Vec6 xd = Vec6::Zero();  // its rate (m/s, rad/s)
  bool clutch = false;     // held: slave decoupled (VV); the handle can be repositioned
};

struct CouplingOutput {
  DirVec lambda;                    // operator commands λ (k)
  Wrench master_wrench = Wrench::Zero();  // τ to render on the handle (after saturation)
  bool saturated = false;           // the force or torque limit was hit
};

// λ from the master state. No allocation.
void operator_commands(const CouplingParams& p, const AxisMap& map, const MasterState& m, DirVec& lambda) noexcept;

// The handle's per-axis stiffness and damping for a coupling and axis map: K_M and B_M on the
// axes that drive a direction (K_M in PV only), the blocking spring on the others. Constant
// for a controller, so it is computed once, at setup.
struct FeedbackGains {
  Vec6 k = Vec6::Zero();  // N/m on x, y, z; N·m/rad on rx, ry, rz
  Vec6 b = Vec6::Zero();  // N·s/m; N·m·s/rad
};
FeedbackGains feedback_gains(const CouplingParams& p, const AxisMap& map) noexcept;

// τ from the master state and the cues f (k, in λ space). No allocation.
void master_feedback(const CouplingParams& p, const AxisMap& map, const MasterState& m, const DirVec& cues,
                     Wrench& tau, bool& saturated) noexcept;
// The same with the gains of feedback_gains(p, map) (the real-time tick's form).
void master_feedback(const CouplingParams& p, const FeedbackGains& gains, const AxisMap& map, const MasterState& m,
                     const DirVec& cues, Wrench& tau, bool& saturated) noexcept;

}  // namespace nudge::control
