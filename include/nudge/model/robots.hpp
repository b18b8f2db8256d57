#pragma once
// Built-in robot models and loaders.
#include <string>

#include "nudge/model/model.hpp"

namespace nudge::model {

// Standard Denavit-Hartenberg row: T = Rz(θ + offset)·Tz(d)·Tx(a)·Rx(α).
struct DhRow {
  double a_m, d_m, alpha_rad, theta_offset_rad;
};

// Adept Viper S850 with the DH parameters of ViSP's vpViper850 and a flange at Tz(0.1816 m)
// from the wrist. flange_T_tool is the gripper mounting (identity: F_G = F_e).
// Its q_home is viper850_home().
Model viper850(const Pose& flange_T_tool = Pose::Identity());

// The Viper's start pose over the experiment's table (sim::Scene): TCP ≈ (0.537, −0.110,
// 0.296) m with the scene's 17 cm gripper, Z_G pointing down; wrist (q5 = 1.02, σ ≈ 0.7),
// elbow (q3 far from 1.789) and shoulder away from singularities; every joint outside its
// cue band.
inline JointVec viper850_home() { return (JointVec() << -0.20, -1.58, 3.50, 0.0, 1.02, 0.0, 0.0).finished(); }

// Builds a canonical 6-DoF model from a standard DH table (6 rows), then a fixed
// last_T_flange after row 6. Limits are given per joint (the first 6 entries).
Model from_dh(const std::string& name, const std::array<DhRow, 6>& dh,
              const Pose& last_T_flange, const JointVec& q_min, const JointVec& q_max,
              const JointVec& qd_max, const JointVec& qdd_max);

}  // namespace nudge::model
