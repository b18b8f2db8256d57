#pragma once
// A kinematic arm at the control rate: joint velocity commands are followed within
// the robot's velocity and acceleration limits, joints stop at their position limits (each
// tick with a clamp is counted), the pneumatic gripper opens and closes at a constant rate,
// and a geometric grasp model decides whether closing fingers hold the block (see
// check_grasp in scene.hpp); a held block moves rigidly with the gripper and a released one
// drops flat onto the table. No contact dynamics: the physics slave (module physics) has them.
#include "nudge/hw/slave.hpp"
#include "nudge/model/model.hpp"
#include "nudge/sim/scene.hpp"

namespace nudge::sim {

class KinematicSlave final : public hw::Slave {
 public:
  // `robot` carries the scene's gripper (its flange_T_tool); the slave starts at the scene's
  // home pose with the block at rest. Throws std::invalid_argument when the home pose is
  // outside the robot's limits.
  KinematicSlave(const model::Model& robot, const Scene& scene);
  // The scene's own robot (sim::scene_robot).
  explicit KinematicSlave(const Scene& scene) : KinematicSlave(scene_robot(scene), scene) {}
  std::string_view name() const override { return "kinematic"; }
  void reset(const JointVec& q0, const Pose& base_T_object) override;
  hw::SlaveStatus step(const hw::SlaveCommand& cmd, double dt_s) noexcept override;
  const hw::SlaveState& state() const noexcept override { return state_; }

  const model::Model& robot() const noexcept { return model_; }
  // Gripper pose of the last step (forward kinematics of state().q).
  const Pose& base_T_tool() const noexcept { return kinematics().base_T_tool; }
  // Forward kinematics of state().q when they are at hand (a step evaluates them while a
  // block is held, to carry it), else nullptr. For the controller's next tick at the same q
  // (control::ControlInput::kinematics): the same bits, computed once.
  const model::Data* current_kinematics() const noexcept;
  // The grasp check made when the fingers last met the block's width.
  const GraspCheck& last_grasp_check() const noexcept { return last_check_; }

 private:
  // Forward kinematics of state().q, computed when first asked for after q changed. A step
  // needs the gripper pose only to grasp, to carry the block and to test table contact;
  // the contact test skips it while a bound on the motion since the last evaluation
  // proves the TCP is still above the table (sweeps run millions of ticks).
  const model::Data& kinematics() const noexcept;

  Scene scene_;
  model::Model model_;
  JointVec lever_m_ = JointVec::Zero();  // model::tool_lever_bound_m(model_)
  mutable model::Data data_;
  mutable JointVec q_data_ = JointVec::Zero();  // the joints data_ was computed at
  hw::SlaveState state_;
  Pose tool_T_object_ = Pose::Identity();
  double opening_at_close_start_ = 0.0;
  bool closing_ = false;
  GraspCheck last_check_;
};

}  // namespace nudge::sim
