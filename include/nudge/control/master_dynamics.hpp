#pragma once
// Simulated grounded haptic master (eq. 6): M ẍ + C ẋ = τ + τ_h, gravity precompensated,
// integrated at the control rate (semi-implicit Euler). M and C are constant diagonal
// here (a Virtuose-like device near its centre); the workspace is bounded by stiff walls.
#include "nudge/control/coupling.hpp"

namespace nudge::control {

struct MasterDynamicsParams {
  Vec6 mass = (Vec6() << 1.0, 1.0, 1.0, 0.01, 0.01, 0.01).finished();  // kg, kg·m²
  Vec6 viscous = (Vec6() << 2.0, 2.0, 2.0, 0.02, 0.02, 0.02).finished();  // C: device friction
  double workspace_radius_m = 0.9;  // translational workspace: a sphere (paper, Sect. III-A)
  double rotation_limit_rad = 1.2;  // per rotational axis
  double wall_stiffness_N_per_m = 5000.0, wall_stiffness_Nm_per_rad = 50.0;
};

class MasterDynamics {
 public:
  explicit MasterDynamics(MasterDynamicsParams p = {}) : p_(p) {}
  const MasterState& state() const noexcept { return s_; }
  void reset(const MasterState& s = {}) noexcept { s_ = s; }
  void set_clutch(bool held) noexcept { s_.clutch = held; }
  // Advances by dt under control wrench tau and hand wrench tau_h. Non-finite inputs are
  // treated as zero (the device would ignore them).
  void step(const Wrench& tau, const Wrench& tau_h, double dt) noexcept;
  const MasterDynamicsParams& params() const noexcept { return p_; }

 private:
  MasterDynamicsParams p_;
  MasterState s_;
};

}  // namespace nudge::control
