#pragma once
// ViSP 3.5 (vpViper850) kinematics for bench_anchors.cpp, behind a plain-double interface:
// ViSP's headers do not compile as C++20, so anchors_visp.cpp is built as C++17 and linked
// into nudge_benchmarks only (ViSP is GPL: benchmark-only, never in a nudge library).
namespace nudge_bench {

// For joints q (rad) and a tool offset tool_z_m along the flange z axis: base_T_tool (4x4
// row-major) and the inverse of the tool Jacobian in the tool frame (6x6 row-major), i.e.
// q̇ = J⁻¹ [v; ω]_tool. pinv: vpMatrix::pseudoInverse (SVD) as ViSP users write it;
// otherwise vpMatrix::inverseByLU.
void visp_tool_kinematics(const double q[6], double tool_z_m, bool pinv, double base_T_tool[16],
                          double j_inv[36]);
// FK + Jacobian only (get_fMe, get_eJe), for the kinematics-only comparison.
void visp_fk_jacobian(const double q[6], double fMe[16], double eJe[36]);

}  // namespace nudge_bench
