#pragma once
// A simulated operator ("virtual subject") for closed-loop trials. The model and the sources
// of its parameter values are described in docs/operator_model.md. In short:
//   - perception of the gripper/object relation with a visuomotor delay and noise that grows
//     with distance (Weber-like) and is larger in depth;
//   - intermittent control: discrete minimum-jerk submovements (Flash & Hogan 1985) whose
//     duration follows Fitts' law and whose amplitude carries signal-dependent noise (Harris &
//     Wolpert 1998); each is planned from the latest percept after the previous one has been
//     seen to end (move-and-wait) and no sooner than a refractory period;
//   - limited concurrent control: each submovement works mainly on translation or on
//     rotation, whichever is further from its tolerance (Masliah & Milgram 2000);
//   - the hand is an impedance around the intended handle position plus a learned
//     feed-forward of the device's dynamics, so cue forces deflect the handle;
//   - PV: a submovement is a hold-and-release pulse of the handle (with timing noise);
//     VV: a displacement of the handle, clutching to re-centre when the comfortable hand
//     workspace would be left;
//   - what each operator direction does is known from training (the task's geometry, eqs.
//     4-5), applied to what the operator sees: it evaluates its own copy of the condition's
//     primary task on its delayed, noisy percept, never the controller's basis; the tool-frame
//     orientation is mentally estimated with an error that grows with the misalignment of the
//     tool frame from the operator's frame;
//   - after a voluntary reaction time it responds to a force it feels on the handle: it
//     complies, or overrides with a feed-forward force the part that opposes the motion it
//     intends (cue_response.hpp);
//   - closes the gripper when the perceived pose is within its acceptance, checks the result,
//     reopens and retries after a failed grasp, and lifts.
// Per-subject parameters are drawn from a population (seeded): population.hpp.
#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>

#include "nudge/config/reader.hpp"
#include "nudge/control/condition.hpp"
#include "nudge/control/master_dynamics.hpp"
#include "nudge/control/task.hpp"
#include "nudge/math/types.hpp"
#include "nudge/sim/cue_response.hpp"
#include "nudge/sim/population.hpp"
#include "nudge/sim/scene.hpp"

namespace nudge::sim {

// What the operator can see and feel this tick (true values: delay and noise are applied
// inside) and what it does. Only what a person at the master has: the scene it looks at (the
// gripper, the object, whether the object is held) and its own hand on the handle. Nothing of
// the controller's state (operator basis, λ, cues, H(q)): the forces of the cues reach the
// operator only through the handle (the master's dynamics). tests/sim/test_operator_interface.cpp
// fails to compile when a member is added here, so that an addition is a decision.
struct OperatorObservation {
  double t_s = 0.0;
  Pose base_T_tool = Pose::Identity();
  Pose base_T_object = Pose::Identity();
  bool object_grasped = false;
  control::MasterState master;  // the handle's pose, rate and clutch: felt by the hand
};

struct OperatorAction {
  Wrench hand_wrench = Wrench::Zero();  // on the master handle, master frame
  bool clutch = false;
  bool close_gripper = false;
};

enum class OperatorPhase { kReact, kAlign, kDescend, kClosing, kRetreat, kLift };
const char* to_string(OperatorPhase p);

class VirtualOperator {
 public:
  VirtualOperator(const Subject& subject, const Scene& scene, const control::ControlSettings& control,
                  const control::Condition& condition, const control::MasterDynamicsParams& master,
                  std::uint64_t trial_seed);

  // Longest visuomotor delay the percept history holds at control period dt_s (0.511 s at
  // 1 kHz); read_population rejects longer ones rather than let perceive() cap them.
  static constexpr double max_visuomotor_delay_s(double dt_s) noexcept { return sim::max_visuomotor_delay_s(dt_s); }

  // Real-time: no allocation, no exceptions.
  void step(const OperatorObservation& obs, OperatorAction& act) noexcept;

  OperatorPhase phase() const noexcept { return phase_; }
  int submovements() const noexcept { return submovements_; }
  int grasp_attempts() const noexcept { return grasp_attempts_; }
  int clutches() const noexcept { return clutches_; }
  // The parameters in use at this trial (the subject's, after practice) and the angle of
  // its internal model's mapping error.
  const SubjectParams& params() const noexcept { return p_; }
  double mapping_error_rad() const noexcept { return Eigen::AngleAxisd(mapping_error_).angle(); }
  const Vec6& intended_handle() const noexcept { return x_int_; }
  // The feed-forward force with which it overrides felt cues, and for how many ticks it did.
  const CueResponse& cue_response() const noexcept { return cue_; }

 private:
  struct Segment {
    enum Kind { kMinJerk, kPulse } kind = kMinJerk;
    double t0 = 0.0, t_end = 0.0;
    double tr = 0.0, th = 0.0;  // pulse: rise/fall and hold times
    Vec6 x0 = Vec6::Zero(), dx = Vec6::Zero();  // start and displacement (or pulse peak)
    bool clutch = false;
  };
  // The rotations are stored as observed and turned into quaternions only when a sample is
  // perceived (perceive(): a few samples per second instead of two conversions per tick).
  struct Sample {
    Vec3 p_tool, p_obj;
    Mat3 r_tool, r_obj;
    bool grasped;
  };
  struct Percept {
    Pose base_T_tool, base_T_object;
    bool grasped;
  };

  Percept perceive(double t) noexcept;
  void decide(const OperatorObservation& obs) noexcept;
  // Plans a submovement towards base pose (p, r) with tolerances; false when already within.
  bool plan_towards(const OperatorObservation& obs, const Percept& pc, const Vec3& p_goal, const Mat3& r_goal,
                    double tol_p, double tol_r) noexcept;
  Mat3 grasp_orientation(const Percept& pc) const noexcept;
  void eval_segments(double t, Vec6& x, Vec6& xd, Vec6& xdd, bool& clutch) const noexcept;
  double gauss() noexcept { return normal_(rng_); }

  // The operator's own model of the condition's task (from training): evaluated on its
  // percept for the directions its handle axes move the gripper in.
  std::unique_ptr<control::PrimaryTask> task_;
  control::TaskOutput believed_;
  SubjectParams p_;                          // at this trial's practice state (practiced())
  Mat3 mapping_error_ = Mat3::Identity();    // the internal model's rotation error
  Scene scene_;
  control::Condition condition_;
  control::CouplingParams coupling_;
  control::AxisMap map_;
  control::MasterDynamicsParams master_;
  bool driven_[6] = {false, false, false, false, false, false};
  Vec6 hand_k_ = Vec6::Zero(), hand_b_ = Vec6::Zero();  // the hand's impedance per axis
  CueResponse cue_;
  CueIntent intent_;  // which way it wants each handle axis to go (from its last plan)
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};

  static constexpr int kHistory = kPerceptHistory;
  std::array<Sample, kHistory> hist_{};
  std::array<double, kHistory> hist_t_{};
  int hist_head_ = -1, hist_count_ = 0;

  std::array<Segment, 4> seg_{};
  int n_seg_ = 0;
  Vec6 x_hold_ = Vec6::Zero();  // handle intent after the last segment
  Vec6 x_int_ = Vec6::Zero();

  OperatorPhase phase_ = OperatorPhase::kReact;
  double next_decision_t_ = 0.0;
  bool close_ = false;
  Vec3 fixed_goal_p_ = Vec3::Zero();  // lift goal
  Mat3 fixed_goal_r_ = Mat3::Identity();
  // After a missed grasp: back off this far above the grasp pose, give up after a while.
  static constexpr double kRetreatHeight_m = 0.03;
  static constexpr double kRetreatGiveUp_s = 5.0;
  double retreat_height_m_ = kRetreatHeight_m;
  double retreat_start_t_ = 0.0;
  int submovements_ = 0, grasp_attempts_ = 0, clutches_ = 0;
};

}  // namespace nudge::sim
