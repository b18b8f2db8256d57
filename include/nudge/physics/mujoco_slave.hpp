#pragma once
// The slave as a physical simulation in MuJoCo 2.2: the Viper S850 (kinematics generated
// from nudge's Model), a pneumatic parallel gripper with force-limited fingers, the table
// and the wooden block as a free body. Grasps hold or slip by contact and friction.
//
//   auto slave = physics::make_mujoco_slave(model::viper850(flange_T_tool), physics::PhysicsOptions{});
//   slave->reset(q_home, base_T_object);           // non-real-time
//   slave->step({qd, close}, 1e-3);                // real-time: no allocation, no exceptions
//
// step(cmd, dt) runs round(dt / timestep) physics steps (at least one) of 1 ms. The joint
// velocity command is tracked by a computed-torque PD on an integrated reference (see
// JointControllerSpec); gravity and Coriolis forces are compensated by writing qfrc_bias
// into qfrc_applied (MuJoCo 2.2 has no gravcomp attribute).
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "nudge/hw/slave.hpp"
#include "nudge/model/model.hpp"
#include "nudge/physics/options.hpp"

struct mjModel_;
struct mjData_;

namespace nudge::physics {

// Contact bookkeeping of the last tick (for tests, logs and cues).
struct ContactInfo {
  bool left_pad_on_object = false;
  bool right_pad_on_object = false;
  bool robot_on_table = false;    // any arm, palm or finger geom touches the table
  bool object_on_table = false;
  double object_speed_in_gripper_m_s = 0.0;  // filtered speed of the block in the tool frame
  int contacts = 0;                          // total active contacts
};

class MujocoSlave final : public hw::Slave {
 public:
  // Builds the MJCF from the model, compiles it and allocates everything. Throws
  // std::invalid_argument (bad options) or std::runtime_error (MuJoCo refused the model).
  MujocoSlave(const model::Model& model, const PhysicsOptions& options);
  ~MujocoSlave() override;
  MujocoSlave(const MujocoSlave&) = delete;
  MujocoSlave& operator=(const MujocoSlave&) = delete;

  std::string_view name() const override { return "mujoco"; }
  // Arm at q0 (clamped into the joint range) at rest, gripper open, block at base_T_object
  // (put it on the table: z = table_top + half height). Throws on non-finite input.
  void reset(const JointVec& q0, const Pose& base_T_object) override;
  // kFault (and no motion) on a non-finite command or dt, or if MuJoCo reported an
  // unstable simulation (the state is then reset to the last reset()).
  hw::SlaveStatus step(const hw::SlaveCommand& cmd, double dt_s) noexcept override;
  const hw::SlaveState& state() const noexcept override { return state_; }

  // Ticks (physics steps) in which the robot touched the table, since reset().
  std::uint64_t table_contact_ticks() const noexcept { return table_contact_ticks_; }
  // MuJoCo fatal errors (mju_error) caught in step(): each one is a kFault and puts the
  // simulation back at the last reset() state (or, if that fails too, faults every step
  // until reset()). Without nudge's hook MuJoCo would exit the process.
  std::uint64_t fatal_errors() const noexcept { return fatal_errors_; }
  const char* last_fatal_error() const noexcept { return last_fatal_error_; }  // "" if none
  const ContactInfo& contacts() const noexcept { return contact_info_; }
  // Gripper pressure p ∈ [-1, 1] (1 = fully closing).
  double gripper_pressure() const noexcept { return pressure_; }
  // From MuJoCo's sites, as of the kinematics pass at the start of the last physics step
  // (one step behind state().q).
  Pose base_T_tool() const noexcept;
  Pose base_T_flange() const noexcept;

  const model::Model& model() const noexcept { return model_; }
  const PhysicsOptions& options() const noexcept { return options_; }
  const std::string& mjcf() const noexcept { return mjcf_; }
  // Raw MuJoCo access (rendering, tests). The mjData is owned by this slave.
  const mjModel_* mj_model() const noexcept { return m_; }
  const mjData_* mj_data() const noexcept { return d_; }
  mjData_* mj_data_mutable() noexcept { return d_; }

 private:
  void physics_tick(const hw::SlaveCommand& cmd, double h, bool& clamped) noexcept;
  void update_state() noexcept;
  void scan_contacts(double h) noexcept;
  void restore_reset_state() noexcept;
  // mjData at q_reset_ (fingers open) with the block at object_reset_, kinematics computed.
  // Calls MuJoCo: run it inside detail::guarded().
  void load_reset_pose() noexcept;

  model::Model model_;
  PhysicsOptions options_;
  std::string mjcf_;
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;

  // Indices into the MuJoCo model.
  int arm_qpos_[kMaxDof]{}, arm_dof_[kMaxDof]{};
  int finger_qpos_[2]{}, finger_dof_[2]{}, finger_act_[2]{};
  int object_body_ = -1, object_qpos_ = -1, object_geom_ = -1, table_geom_ = -1;
  int pad_geom_[2]{};
  int tool_site_ = -1, flange_site_ = -1;
  int robot_geom_begin_ = 0, robot_geom_end_ = 0;  // robot geoms are contiguous ids

  JointVec q_ref_ = JointVec::Zero();
  JointVec qd_cmd_prev_ = JointVec::Zero(), qdd_ff_ = JointVec::Zero();
  JointVec kp_ = JointVec::Zero(), kd_ = JointVec::Zero();  // used when !inertia_scaling
  JointVec q_reset_ = JointVec::Zero();
  Pose object_reset_ = Pose::Identity();
  // Scratch for M·a (size nv), allocated at construction.
  std::unique_ptr<double[]> acc_, tau_;

  double pressure_ = -1.0, pressure_target_ = -1.0;
  bool valve_closed_ = false;
  double valve_changed_t_ = -1.0;
  bool have_tool_T_object_ = false;
  Pose tool_T_object_prev_ = Pose::Identity();
  double rel_speed_filtered_ = 0.0;
  std::uint64_t table_contact_ticks_ = 0;
  std::uint64_t fatal_errors_ = 0;
  char last_fatal_error_[256] = {};
  bool broken_ = false;  // a fatal error left mjData unusable: step() faults until reset()
  ContactInfo contact_info_;
  hw::SlaveState state_;
};

// Factory for the trial runner, the study and the slave process (`--slave mujoco`).
std::unique_ptr<hw::Slave> make_mujoco_slave(const model::Model& model,
                                             const PhysicsOptions& options = PhysicsOptions{});

// MuJoCo library version string, e.g. "2.2.2".
std::string mujoco_version();

}  // namespace nudge::physics
