#pragma once
// Everything the MuJoCo slave is built from: the scene (table, wooden block), the pneumatic
// gripper, the arm's mass properties and the low-level joint controller. All lengths in m,
// masses in kg, forces in N, times in s, angles in rad. Frames: the MuJoCo world frame IS
// nudge's robot base frame F_B (z up), so poses need no conversion.
#include <array>
#include <vector>

#include "nudge/math/types.hpp"
#include "nudge/model/urdf.hpp"

namespace nudge::physics {

// Table and object of the paper's setup (Sect. III-A: a 21 × 9 × 3 cm wooden block of 0.28 kg
// on a table in front of the robot). The sim module's scene will carry the same numbers;
// scene_from(...) in the sim module (or the trial runner) copies them in here.
struct SceneSpec {
  double table_top_z_m = 0.0;                 // table surface height in F_B (robot stands on it)
  Vec3 table_center_m{0.35, 0.0, 0.0};        // x, y of the table's centre (z ignored)
  Vec3 table_half_size_m{0.7, 0.6, 0.02};     // half extents of the top slab (under the robot too)
  Vec3 object_half_size_m{0.105, 0.045, 0.015};  // 21 × 9 × 3 cm
  double object_x_m = 0.55, object_y_m = 0.10;   // block centre until reset() moves it
  double object_mass_kg = 0.28;
  double object_friction = 0.5;               // wood on rubber pads / wood table (0.4-0.6)
  double table_friction = 0.4;
};

// Pneumatic parallel gripper mounted on the flange, with the conventions of sim::Scene:
// the tool origin O_G (TCP) is midway between the two fingertips, Z_G the approach axis
// (palm -> fingertips), X_G the finger closing direction; the palm face is finger_length_m
// behind the tips. The rubber pads cover the last 2·pad_half_size.z of each finger.
// The double-acting cylinder is modelled as a pressure p ∈ [-1, 1] that follows the valve
// with a dead time and a first-order lag; each finger is pushed by p · finger_force_N
// (p > 0 closes). Joint damping sets the free finger speed; options_from_scene chooses it so
// a free finger pair crosses the stroke in the scene's close_time_s counted from the valve
// command (dead time, pressure build-up from −1 and the finger's mass lag included).
// The stroke ends are stiff joint limits (time constant 2 timesteps): the open fingers,
// pushed outward at full pressure, stay within 0.1 mm of max_opening_m.
struct GripperSpec {
  double max_opening_m = 0.12;    // pad-to-pad distance when fully open (block is 9 cm wide)
  double min_opening_m = 0.0;     // mechanical stop when closed on nothing
  double finger_force_N = 40.0;   // squeeze force per finger at full pressure
  double valve_dead_time_s = 0.015;
  double pressure_time_constant_s = 0.025;
  double finger_damping_Ns_per_m = 160.0;  // free closing speed = force / damping
  double finger_mass_kg = 0.08;
  double finger_armature_kg = 0.01;     // reflected inertia of rack and piston, per finger
  double palm_mass_kg = 0.7;
  Vec3 pad_half_size_m{0.005, 0.01, 0.015};  // x (thickness, closing axis), y (width), z (height)
  double finger_length_m = 0.06;             // palm face -> fingertip along Z_G
  Vec3 palm_half_size_m{0.085, 0.035, 0.025};  // x must cover the open fingers
  double pad_friction = 0.6;                 // rubber pads
  double torsional_friction = 0.004;         // resists the block spinning in the grasp
};

// Mass properties of the six moving links (the fixed base is static). Adept does not publish
// link inertias; each link is taken as a uniform solid cylinder along its kinematic segment
// (joint origin to the next joint origin, or to the flange for the last link), with masses
// chosen so the arm weighs ~28 kg with its base, as in the Viper S850 data sheet.
struct ArmDynamicsSpec {
  // Per joint (the first nq are used; the 7th entry is for 7-DoF arms).
  std::array<double, kMaxDof> link_mass_kg{6.5, 6.0, 3.5, 2.6, 1.2, 0.35, 0.35};
  std::array<double, kMaxDof> link_radius_m{0.08, 0.065, 0.06, 0.045, 0.04, 0.035, 0.035};
  double base_mass_kg = 7.5;  // static, for the record only
  // Reflected rotor inertia of the gear motors (kg·m²): dominates the wrist.
  std::array<double, kMaxDof> armature{0.4, 0.4, 0.15, 0.03, 0.03, 0.015, 0.015};
  std::array<double, kMaxDof> joint_damping{0.5, 0.5, 0.3, 0.05, 0.05, 0.03, 0.03};  // N·m·s/rad
  std::array<double, kMaxDof> torque_limit_Nm{250, 250, 120, 40, 40, 25, 25};
};

// Low-level joint controller of the slave, tracking the velocity command:
//   q_ref += q̇_cmd · h (clamped to the joint range),
//   τ = M(q) [q̈_ff + ω² (q_ref − q) + 2ζω (q̇_cmd − q̇)] + qfrc_bias(q, q̇),
// i.e. computed-torque PD with gravity/Coriolis compensation written into qfrc_applied;
// q̈_ff is the command's change over the last tick (the CommandGuard bounds it), each τ_i
// saturates at the joint's torque limit.
struct JointControllerSpec {
  double bandwidth_rad_s = 40.0;
  double damping_ratio = 1.0;
  bool gravity_compensation = true;  // false only to show in tests what the compensation does
  bool inertia_scaling = true;       // false: gains scaled by diag(M) at reset (plain PD)
  bool acceleration_feedforward = true;
};

// The arm's own collision geometry: a URDF's <collision> primitives of the links moving with
// joint i (model::urdf_collisions_file), in body i's frame; capsules[i]: body i keeps nudge's
// capsules along the link (a mesh collision, or none given). Default: capsules only (the Viper).
struct ArmShapesSpec {
  std::array<std::vector<model::CollisionShape>, kMaxDof> shapes;
  std::array<bool, kMaxDof> capsules{true, true, true, true, true, true, true};
};

struct PhysicsOptions {
  double timestep_s = 0.001;   // 1 kHz physics
  double impratio = 5.0;       // friction-to-normal impedance ratio (stiff, non-slipping grasp)
  int solver_iterations = 30;
  SceneSpec scene;
  GripperSpec gripper;
  ArmDynamicsSpec arm;
  ArmShapesSpec arm_shapes;
  JointControllerSpec control;
  // object_grasped: both fingers touch the block and the block moves with the gripper
  // (its speed relative to the gripper frame, low-pass filtered, stays below this).
  double grasp_relative_speed_m_s = 0.03;
  bool arm_block_collisions = true;  // arm links also collide with the block
};

// Checks the options; throws std::invalid_argument naming the bad field.
void validate(const PhysicsOptions& options);

}  // namespace nudge::physics
