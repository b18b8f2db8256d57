#pragma once
// One 1 kHz shared-control tick (Sect. II), as one input struct -> one output struct ->
// one result (the ruckig pattern):
//
//   q, master state, object pose
//     -> forward kinematics, damped inverse J_G#          (model)
//     -> task: primary twist, operator basis N             (eqs. 1-5 or teleop)
//     -> coupling: λ from x_M or ẋ_M (clutch)              (eqs. 7, 10, 12, 15)
//     -> u = primary + N λ ;  q̇ = J_G# u                   (eq. 4)
//     -> command guard: finite, velocity/acceleration/position limits
//     -> cues f_i = −∇H(q)ᵀ J_G# n_i, master wrench τ      (eqs. 8, 9, 11, 13, 14, 16)
//
// The Controller owns a constant Model copy, the task and preallocated scratch; step() does
// no allocation, no I/O, throws nothing and has bounded work. Construction validates the
// configuration and throws std::invalid_argument.
#include <cstdint>
#include <memory>

#include "nudge/control/command_guard.hpp"
#include "nudge/control/cost.hpp"
#include "nudge/control/coupling.hpp"
#include "nudge/control/task.hpp"
#include "nudge/model/inverse.hpp"
#include "nudge/model/model.hpp"

namespace nudge::control {

// 7-DoF (redundant) arms: the joint velocity is q̇ = J# u + P q̇₀ (J# the damped
// pseudo-inverse, P = I − J#J its null-space projector, model/inverse.hpp), so the secondary
// motion q̇₀ never moves the gripper. q̇₀ = −k_limits ∇H(q) − k_center ∇H_c(q): the gradient
// of the joint-limit cost H of the cues (eqs. 9, 14: the arm moves its redundant joint away
// from a limit before the operator has to), and joint-range centring (Liégeois 1977):
// −k_center (q_i − q̄_i)/(½ range_i), the negative gradient of H_c = ½ Σ ((q_i − q̄_i)/h_i)²
// (h_i = ½ range_i) scaled by h_i so that k_center is the speed at the end of a range; it
// keeps the self-motion from drifting while no limit is near. Unused for 6-DoF arms.
struct RedundancyParams {
  double k_limits = 0.05;  // rad²/s per unit of H (0.2 rad/s 0.1 rad into the 0.35 rad band)
  double k_center = 0.1;   // rad/s at the end of a joint's range (assumption: weak, a posture tie)
};

struct ControllerConfig {
  double dt_s = 1e-3;
  double velocity_scale = 0.5;  // fraction of the model's joint velocity limits allowed
  double max_tool_speed_m_s = 0.25;    // translational speed cap of the gripper twist
  double max_tool_rate_rad_s = 1.0;    // rotational speed cap of the gripper twist
  double stop_time_s = 0.003;          // a stop request reaches rest within this (GuardLimits)
  model::DampingParams damping;
  JointLimitCostParams cost;
  CouplingParams coupling;
  RedundancyParams redundancy;
};

struct ControlInput {
  JointVec q = JointVec::Zero();          // measured slave joints (rad)
  Pose base_T_object = Pose::Identity();  // object pose from the exteroceptive sensor
  bool object_valid = true;               // false: no fresh object pose -> autonomy holds still
  MasterState master;                     // handle x, ẋ, clutch
  const CostTerm* extra_cost = nullptr;    // optional further constraint cost (e.g. the table)
  bool stop = false;  // lost link / stale master: ramp to rest within stop_time_s, no law, no cue
  // Optional: forward kinematics of this controller's model() at exactly in.q, when the
  // caller has them already (a simulated slave that evaluated its new pose); step() then
  // skips its own. Same model, same q bit for bit: the caller's promise (sim::run_trial
  // checks the models once per trial), so the results are the same bits either way.
  const model::Data* kinematics = nullptr;
  // false: ControlOutput::task.error is not computed (NaN); for callers that neither log nor
  // show it (a study's trials without logs). See TaskInput::want_error.
  bool want_task_error = true;
};

// What one tick did (ruckig's convention: >= 0 the law ran or a stop was requested, < 0 the
// input was unusable). Every result leaves a checked command in ControlOutput::qd_command.
enum class StepResult : int {
  kOk = 0,
  kLimited = 1,  // command altered by a limit (velocity, acceleration, position, damping)
  kStopped = 2,  // ControlInput::stop: the guard's stop ramp to rest within stop_time_s, cues zero
  // Non-finite joints, master state or object pose: the command decelerates to rest at the
  // acceleration limits (or holds the last one at zero when q is unknown), cues zero.
  kErrorInvalidInput = -1,
};
inline constexpr bool is_error(StepResult r) noexcept { return static_cast<int>(r) < 0; }
// kStopped or an error: the law did not run this tick.
inline constexpr bool is_stop(StepResult r) noexcept { return r == StepResult::kStopped || is_error(r); }
const char* to_string(StepResult r) noexcept;

struct ControlOutput {
  JointVec qd_command = JointVec::Zero();  // to the slave (rad/s), after the guard
  Twist tool_twist = Twist::Zero();        // requested gripper twist u (tool frame)
  Twist primary_twist = Twist::Zero();     // autonomous part
  DirVec lambda;                           // operator commands (k)
  DirVec cues;                             // f (k)
  Wrench master_wrench = Wrench::Zero();   // τ for the master (master frame, saturated)
  double cost = 0.0;                       // H(q) (+ the extra cost term, if any)
  TaskOutput task;                         // s, d, basis, status
  model::InverseInfo inverse;
  Pose base_T_tool = Pose::Identity();
  std::uint32_t guard_flags = 0;
  bool force_saturated = false;
};

class Controller {
 public:
  Controller(const model::Model& model, const ControllerConfig& config, std::unique_ptr<PrimaryTask> task,
             const AxisMap& map);

  // Real-time tick.
  StepResult step(const ControlInput& in, ControlOutput& out) noexcept;

  // Non-real-time: restart from rest at joints q (clears the guard's memory).
  void reset(const JointVec& q_unused = JointVec::Zero()) noexcept;
  void set_hold(bool hold) noexcept { task_->set_hold(hold); }

  const model::Model& model() const noexcept { return model_; }
  const ControllerConfig& config() const noexcept { return config_; }
  const PrimaryTask& task() const noexcept { return *task_; }
  const AxisMap& axis_map() const noexcept { return map_; }
  const JointLimitCost& cost() const noexcept { return cost_; }

 private:
  model::Model model_;
  ControllerConfig config_;
  std::unique_ptr<PrimaryTask> task_;
  AxisMap map_;
  FeedbackGains gains_;  // feedback_gains(config_.coupling, map_)
  JointLimitCost cost_;
  CommandGuard guard_;
  model::Data data_;
  JointInverse j_inv_ = JointInverse::Zero();
  JointMat null_ = JointMat::Zero();      // null-space projector (7-DoF)
  JointVec q_center_ = JointVec::Zero();  // joint-range centres and 1/(½ range) (7-DoF)
  JointVec inv_half_range_ = JointVec::Zero();
  // step()'s q-only results for q_kin_ (valid once a tick has computed them): data_,
  // j_inv_, null_, the inverse's info and the joint-limit cost H(q) with its gradient.
  JointVec q_kin_ = JointVec::Zero();
  bool kin_valid_ = false;
  model::InverseInfo inverse_;
  double cost_h_ = 0.0;
  JointVec cost_grad_ = JointVec::Zero();
};

}  // namespace nudge::control
