#pragma once
// A kinematic Viper S850 at the control rate: joint velocity commands are followed within
// the robot's velocity and acceleration limits, joints stop at their position limits (each
// tick with a clamp is counted), the pneumatic gripper opens and closes at a constant rate,
// and a geometric grasp model decides whether closing fingers hold the block (see
// check_grasp in scene.hpp); a held block moves rigidly with the gripper and a released one
// drops flat onto the table. No contact dynamics: the physics slave (module physics) has them.
#include "nudge/model/model.hpp"
#include "nudge/sim/scene.hpp"
#include "nudge/sim/slave.hpp"

namespace nudge::sim {

class KinematicSlave final : public Slave {
 public:
  explicit KinematicSlave(const Scene& scene);
  std::string_view name() const override { return "kinematic"; }
  void reset(const JointVec& q0, const Pose& base_T_object) override;
  SlaveStatus step(const SlaveCommand& cmd, double dt_s) noexcept override;
  const SlaveState& state() const noexcept override { return state_; }

  const model::Model& robot() const noexcept { return model_; }
  // Gripper pose of the last step (forward kinematics of state().q).
  const Pose& base_T_tool() const noexcept { return data_.base_T_tool; }
  // The grasp check made when the fingers last met the block's width.
  const GraspCheck& last_grasp_check() const noexcept { return last_check_; }

 private:
  Scene scene_;
  model::Model model_;
  model::Data data_;
  SlaveState state_;
  Pose tool_T_object_ = Pose::Identity();
  double opening_at_close_start_ = 0.0;
  bool closing_ = false;
  GraspCheck last_check_;
};

}  // namespace nudge::sim
