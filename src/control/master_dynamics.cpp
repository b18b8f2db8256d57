#include "nudge/control/master_dynamics.hpp"

#include <cmath>

namespace nudge::control {

void MasterDynamics::step(const Wrench& tau, const Wrench& tau_h, double dt) noexcept {
  Wrench total = Wrench::Zero();
  if (tau.allFinite()) total += tau;
  if (tau_h.allFinite()) total += tau_h;

  // Workspace walls: the mechanical end stops of a grounded device.
  // The radius itself only near or beyond the wall: below (1 − 1e-12)·R² the rounded
  // radius is below R (no square root on the common tick).
  const Vec3 p = s_.x.head<3>();
  const double r2 = p.squaredNorm(), wall = p_.workspace_radius_m;
  const bool inside = wall > 1e-100 && wall < 1e100 && r2 < wall * wall * (1.0 - 1e-12);
  const double r = inside ? 0.0 : std::sqrt(r2);
  if (!inside && r > wall) {
    const Vec3 n = p / r;
    const double vn = s_.xd.head<3>().dot(n);
    const double b = 2.0 * std::sqrt(p_.wall_stiffness_N_per_m * p_.mass[0]);
    total.head<3>() -= (p_.wall_stiffness_N_per_m * (r - p_.workspace_radius_m) + (vn > 0 ? b * vn : 0.0)) * n;
  }
  for (int j = 3; j < 6; ++j) {
    const double over = std::abs(s_.x[j]) - p_.rotation_limit_rad;
    if (over > 0.0) {
      const double sgn = s_.x[j] > 0 ? 1.0 : -1.0;
      const double b = 2.0 * std::sqrt(p_.wall_stiffness_Nm_per_rad * p_.mass[j]);
      total[j] -= sgn * p_.wall_stiffness_Nm_per_rad * over + (s_.xd[j] * sgn > 0 ? b * s_.xd[j] : 0.0);
    }
  }
  // M ẍ + C ẋ = τ + τ_h, semi-implicit Euler (stable for the stiff walls at 1 kHz).
  for (int j = 0; j < 6; ++j) {
    const double acc = (total[j] - p_.viscous[j] * s_.xd[j]) / p_.mass[j];
    s_.xd[j] += acc * dt;
    s_.x[j] += s_.xd[j] * dt;
  }
}

}  // namespace nudge::control
