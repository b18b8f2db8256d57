#pragma once
// Plain-double wrapper around ViSP 3.5's vpViper850 (compiled as C++17 in
// visp_viper850.cpp, because ViSP 3.5's headers do not compile as C++20). Test-only.
namespace nudge_test {

// For joint positions q (rad): fMe = base_T_flange (4x4 row-major), fJe and eJe the 6x6
// row-major Jacobians of F_e's twist [v; ω] in the base frame and in F_e.
void visp_viper850(const double q[6], double fMe[16], double fJe[36], double eJe[36]);

// ViSP's joint limits (rad).
void visp_viper850_limits(double q_min[6], double q_max[6]);

}  // namespace nudge_test
