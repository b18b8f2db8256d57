#pragma once
// Primary tasks: how the gripper's 6 DoF are split between the autonomy and the operator.
//
// A task maps the current gripper/object relation to
//   - an autonomous twist (tool frame) that regulates the task variables, and
//   - a basis N (6 x k, tool frame) of the directions left to the operator,
// so that the gripper twist is  u = primary + N·λ  (eq. 4). Teleoperation is the task with
// no autonomy and N = I (eqs. 12, 15). New tasks (another split of the DoF) implement this
// interface and plug into the Controller without touching the loop.
#include <memory>
#include <string_view>

#include "nudge/math/types.hpp"

namespace nudge::control {

struct TaskInput {
  Pose base_T_tool = Pose::Identity();    // gripper frame F_G from forward kinematics
  Pose base_T_object = Pose::Identity();  // object frame F_O from the exteroceptive sensor
  // TaskOutput::error is for logs and displays only (nothing in the control law reads it);
  // false skips it (an atan2 and more per tick) and leaves it NaN. Every other output is
  // the same, bit for bit.
  bool want_error = true;
};

enum class TaskStatus {
  kOk,
  kNearObject,  // d below d_min: the bearing s is ill-defined, autonomy holds still
  kAntipodal,   // s opposite to s_d: a fixed escape direction is used
};

struct TaskOutput {
  Twist primary = Twist::Zero();  // autonomous twist, tool frame (eq. 2)
  DirBasis basis;                 // operator directions n_i, tool frame (eq. 5), 6 x k
  Vec3 s = Vec3::UnitZ();         // bearing of the object (eq. 1), tool axes, seen from F_V
  double distance_m = 0.0;        // d = ||ⱽP_O||, from F_V (= ||ᴳP_O|| when aim_offset_m = 0)
  double error = 0.0;             // task error norm (angle between s and s_d for bearing tasks, rad);
                                  // NaN when TaskInput::want_error is false
  TaskStatus status = TaskStatus::kOk;
};

class PrimaryTask {
 public:
  virtual ~PrimaryTask() = default;
  virtual std::string_view name() const = 0;
  virtual int operator_dof() const = 0;  // k = columns of the basis
  // Real-time: no allocation, no exceptions.
  virtual void evaluate(const TaskInput& in, TaskOutput& out) const noexcept = 0;
  // After a grasp the autonomy gives way: the primary twist becomes zero and the basis is
  // frozen at the grasp so the operator's mapping does not change while lifting.
  virtual void set_hold(bool hold) noexcept { hold_ = hold; }
  bool hold() const noexcept { return hold_; }

 protected:
  bool hold_ = false;
};

// Full 6-DoF teleoperation: no autonomy, the operator commands the whole twist.
// kTool: λ is the tool-frame twist, as in the paper (eqs. 12, 15). kBase: λ is the twist
// expressed in base axes (often easier for people), converted to the tool frame.
class TeleopTask final : public PrimaryTask {
 public:
  enum class CommandFrame { kTool, kBase };
  explicit TeleopTask(CommandFrame frame = CommandFrame::kTool) : frame_(frame) {}
  std::string_view name() const override { return "teleop"; }
  int operator_dof() const override { return 6; }
  void evaluate(const TaskInput& in, TaskOutput& out) const noexcept override;

 private:
  CommandFrame frame_;
};

struct ApproachParams {
  double k_gain = 1.0;       // k_G (1/s)
  double d_min_m = 0.02;     // below this the bearing is not regulated
  double hold_distance_m = 0.10;  // d used for the frozen basis after a grasp
  // The bearing s is measured from a point this far behind the TCP on the approach axis
  // (F_V = F_G shifted by −aim_offset·Z_G). The approach line is the same, but d no longer
  // goes to 0 as the TCP reaches the object, which keeps L_s, n3, n4 and the cues bounded
  // (their rotational parts scale with 1/d). 0 (the default) gives the paper's eqs. 1-5
  // exactly at F_G, with d_min_m as the guard for d -> 0; 0.10 was nudge's default before.
  double aim_offset_m = 0.0;
};

// The paper's task (eqs. 1-5): the autonomy keeps the approach axis Z_G on the object
// (2 DoF); the operator moves along n1 (towards the object), n2 (roll about s), n3, n4
// (over the sphere around the object).
class ApproachAxisTask final : public PrimaryTask {
 public:
  explicit ApproachAxisTask(ApproachParams p = {}) : p_(p) {}
  std::string_view name() const override { return "approach_axis"; }
  int operator_dof() const override { return 4; }
  void evaluate(const TaskInput& in, TaskOutput& out) const noexcept override;
  const ApproachParams& params() const { return p_; }

 private:
  ApproachParams p_;
};

// A 3-DoF autonomy: the approach axis as above, plus the roll about s so the finger
// closing axis X_G lies across the object's short side (Y_O). The operator keeps n1, n3, n4.
class ApproachAxisRollTask final : public PrimaryTask {
 public:
  explicit ApproachAxisRollTask(ApproachParams p = {}, double k_roll = 1.0) : p_(p), k_roll_(k_roll) {}
  std::string_view name() const override { return "approach_axis_roll"; }
  int operator_dof() const override { return 3; }
  void evaluate(const TaskInput& in, TaskOutput& out) const noexcept override;

 private:
  ApproachParams p_;
  double k_roll_;
};

// Parameters of the autonomy of the 5- and 6-DoF tasks below (`control.autonomy`,
// docs/configuration.md). The roll gain is ControlSettings::roll_gain, as for the 3-DoF task.
struct AutonomyParams {
  double sphere_gain = 1.0;          // 1/s: rate of the motion over the sphere to the top of the object
  double distance_gain = 2.0;        // 1/s: 6 DoF: rate of the approach along the line (and of the lift)
  double pregrasp_height_m = 0.06;   // 6 DoF: the TCP waits this far above the grasp point while the
  double descend_angle_rad = 0.1;    // bearing is more than this off the vertical; down within a quarter of it
  double grasp_depth_m = 0.004;      // TCP this far below the block centre at the grasp
  double lift_height_m = 0.09;       // 6 DoF: after the grasp the autonomy lifts the TCP this far ...
  double lift_speed_m_s = 0.05;      // ... at most this fast
};

// A 5-DoF autonomy: the approach axis and the roll as ApproachAxisRollTask, plus the position
// over the sphere around the object: the gripper is moved (along n3, n4, so the bearing is
// kept) to the vertical line above the block, so that it looks straight down on it. The
// operator keeps one direction, n1: towards or away from the object along that line (and,
// after the grasp, the lift along the frozen n1).
class ApproachLineTask final : public PrimaryTask {
 public:
  ApproachLineTask(ApproachParams p = {}, double k_roll = 1.0, AutonomyParams a = {}) : p_(p), k_roll_(k_roll), a_(a) {}
  std::string_view name() const override { return "approach_line"; }
  int operator_dof() const override { return 1; }
  void evaluate(const TaskInput& in, TaskOutput& out) const noexcept override;

 private:
  ApproachParams p_;
  double k_roll_;
  AutonomyParams a_;
};

// The 6-DoF autonomy: the approach line as above plus the distance along it: the TCP is held
// pregrasp_height_m above the grasp point until the gripper is over the block, then brought
// down to the grasp pose. The operator commands no motion (basis 6 x 0): it supervises, closes
// the gripper when it judges the pose right, and the autonomy lifts the block after the grasp
// (lift_height_m, straight up, orientation held). Needs approach.aim_offset_m >= d_min_m +
// grasp_depth_m (the distance at the grasp must be a regulated one); throws otherwise (the
// default ApproachParams, the paper's aim at F_G, is refused: give e.g. aim_offset_m 0.10).
class AutonomousGraspTask final : public PrimaryTask {
 public:
  explicit AutonomousGraspTask(ApproachParams p, double k_roll = 1.0, AutonomyParams a = {});
  std::string_view name() const override { return "autonomous_grasp"; }
  int operator_dof() const override { return 0; }
  void evaluate(const TaskInput& in, TaskOutput& out) const noexcept override;
  // The lift starts from the height the gripper has when the hold begins.
  void set_hold(bool hold) noexcept override {
    if (hold != hold_) lift_started_ = false;
    hold_ = hold;
  }

 private:
  ApproachParams p_;
  double k_roll_;
  AutonomyParams a_;
  // Latched at the first evaluation in hold (the height the lift starts from): a
  // fixed-size member written inside the tick, no allocation.
  mutable bool lift_started_ = false;
  mutable double lift_z0_m_ = 0.0;
};

// Bearing-task building blocks (eqs. 1, 3, 5), exposed for tests and new tasks.
// All in the tool frame; s must be a unit vector and d > 0.
Eigen::Matrix<double, 3, 6> interaction_matrix(const Vec3& s, double d);            // L_s (eq. 3)
Eigen::Matrix<double, 6, 3> interaction_pseudo_inverse(const Vec3& s, double d);    // L_s⁺ (closed form)
Eigen::Matrix<double, 6, 4> bearing_null_basis(const Vec3& s, double d);           // n1..n4 (eq. 5)

// Autonomous DoF of the shared tasks: kApproachAxis 2, kApproachAxisRoll 3, kApproachLine 5,
// kAutonomousGrasp 6 (teleoperation: 0).
enum class TaskKind { kTeleop, kApproachAxis, kApproachAxisRoll, kApproachLine, kAutonomousGrasp };
std::unique_ptr<PrimaryTask> make_task(TaskKind kind, const ApproachParams& p = {});
std::unique_ptr<PrimaryTask> make_task(TaskKind kind, const ApproachParams& p, double k_roll, const AutonomyParams& a);
// "teleop", "approach_axis", "approach_axis_roll", "approach_line", "autonomous_grasp".
std::string_view task_name(TaskKind kind);
int task_operator_dof(TaskKind kind);  // 6, 4, 3, 1, 0

}  // namespace nudge::control
