#include "nudge/control/controller.hpp"

#include "nudge/math/lie.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace nudge::control {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("controller configuration: " + what);
}

void validate(const ControllerConfig& c, const AxisMap& map, const PrimaryTask* task) {
  require(task != nullptr, "no primary task");
  require(map.valid(), "axis map has repeated or out-of-range axes, or signs other than ±1");
  require(map.dof == task->operator_dof(), "axis map has " + std::to_string(map.dof) + " directions but task '" +
                                               std::string(task->name()) + "' leaves " +
                                               std::to_string(task->operator_dof()) + " to the operator");
  require(std::isfinite(c.dt_s) && c.dt_s > 0.0 && c.dt_s <= 0.1, "dt_s must be in (0, 0.1]");
  require(c.velocity_scale > 0.0 && c.velocity_scale <= 1.0, "velocity_scale must be in (0, 1]");
  require(c.max_tool_speed_m_s > 0.0 && c.max_tool_rate_rad_s > 0.0, "tool speed caps must be positive");
  require(std::isfinite(c.stop_time_s) && c.stop_time_s > 0.0 && c.stop_time_s <= 1.0,
          "stop_time_s must be in (0, 1]");
  require(c.cost.k_h >= 0.0 && c.cost.q_threshold_rad >= 0.0, "joint-limit cost k_h and q_threshold must be >= 0");
  const auto& p = c.coupling;
  for (int i = 0; i < map.dof; ++i) require(std::isfinite(p.k_lambda[i]) && p.k_lambda[i] >= 0.0, "k_lambda must be >= 0");
  require(p.k_spring.allFinite() && (p.k_spring.array() >= 0).all(), "k_spring must be >= 0");
  require(p.b_damping.allFinite() && (p.b_damping.array() >= 0).all(), "b_damping must be >= 0");
  require(p.max_force_N > 0.0 && p.max_torque_Nm > 0.0, "force/torque limits must be positive");
  const auto& d = c.damping;
  require(d.sigma_arm_threshold_m > 0.0 && d.sigma_wrist_threshold > 0.0 && d.mu_arm_max_m > 0.0 &&
              d.mu_wrist_max > 0.0,
          "damping thresholds and maxima must be positive");
  const auto& r = c.redundancy;
  require(std::isfinite(r.k_limits) && r.k_limits >= 0.0 && std::isfinite(r.k_center) && r.k_center >= 0.0,
          "redundancy gains k_limits and k_center must be >= 0");
}

}  // namespace

Controller::Controller(const model::Model& model, const ControllerConfig& config, std::unique_ptr<PrimaryTask> task,
                       const AxisMap& map)
    : model_(model), config_(config), task_(std::move(task)), map_(map) {
  validate(config_, map_, task_.get());
  gains_ = feedback_gains(config_.coupling, map_);
  cost_.q_min = model_.q_min;
  cost_.q_max = model_.q_max;
  cost_.params = config_.cost;
  GuardLimits lim;
  lim.q_min = model_.q_min;
  lim.q_max = model_.q_max;
  lim.qd_max = model_.qd_max * config_.velocity_scale;
  lim.qdd_max = model_.qdd_max;
  lim.dt_s = config_.dt_s;
  lim.stop_time_s = config_.stop_time_s;
  guard_ = CommandGuard(lim);
  for (int i = 0; i < model_.nq; ++i) {
    q_center_[i] = 0.5 * (model_.q_max[i] + model_.q_min[i]);
    inv_half_range_[i] = 2.0 / (model_.q_max[i] - model_.q_min[i]);
  }
}

void Controller::reset(const JointVec&) noexcept {
  guard_.reset();
  task_->set_hold(false);
}

const char* to_string(StepResult r) noexcept {
  switch (r) {
    case StepResult::kOk: return "ok";
    case StepResult::kLimited: return "limited";
    case StepResult::kStopped: return "stopped";
    case StepResult::kErrorInvalidInput: return "error_invalid_input";
  }
  return "unknown";
}

StepResult Controller::step(const ControlInput& in, ControlOutput& out) noexcept {
  const int k = map_.dof;
  out.lambda.setZero(k);
  out.cues.setZero(k);
  out.master_wrench.setZero();
  out.force_saturated = false;

  if (in.stop) {
    out.guard_flags = guard_.stop(out.qd_command);
    out.tool_twist.setZero();
    out.primary_twist.setZero();
    return StepResult::kStopped;
  }

  // The padding entries (from nq on) must be zero: anything else is not this arm's state.
  const bool q_ok = in.q.allFinite() && (model_.nq == kMaxDof || in.q.tail<kMaxDof - 6>().isZero(0.0));
  const bool master_ok = in.master.x.allFinite() && in.master.xd.allFinite();
  const bool object_ok = !in.object_valid || all_finite(in.base_T_object);
  if (!q_ok || !master_ok || !object_ok) {
    // Invalid input: bring the arm to rest within its limits and render no cue.
    JointVec nan = JointVec::Constant(std::numeric_limits<double>::quiet_NaN());
    out.guard_flags = guard_.filter(q_ok ? in.q : JointVec(JointVec::Constant(std::numeric_limits<double>::quiet_NaN())),
                                    nan, out.qd_command);
    out.tool_twist.setZero();
    out.primary_twist.setZero();
    return StepResult::kErrorInvalidInput;
  }

  // The kinematics, the damped inverse and the joint-limit cost depend on q alone: when q is
  // bit for bit the last tick's (the arm at rest: before the first motion, while the gripper
  // closes, a VV clutch; about one tick in nine of a study), their results are the last ones.
  const bool redundant = model_.nq > 6;
  if (!kin_valid_ || std::memcmp(q_kin_.data(), in.q.data(), sizeof(double) * kMaxDof) != 0) {
    if (in.kinematics)
      data_ = *in.kinematics;
    else
      model::forward_kinematics(model_, in.q, data_);
    model::damped_inverse_local(model_, data_, model::Frame::kTool, config_.damping, j_inv_, inverse_,
                                redundant ? &null_ : nullptr);
    cost_h_ = cost_.value_and_gradient(in.q, cost_grad_);
    q_kin_ = in.q;
    kin_valid_ = true;
  }
  out.inverse = inverse_;
  out.base_T_tool = data_.base_T_tool;

  TaskInput task_in;
  task_in.base_T_tool = data_.base_T_tool;
  task_in.base_T_object = in.base_T_object;
  task_in.want_error = in.want_task_error;
  task_->evaluate(task_in, out.task);
  if (!in.object_valid) out.task.primary.setZero();  // no fresh object pose: autonomy holds still
  // VV clutch: the slave holds still while the handle is repositioned (Sect. II-C), so the
  // autonomy pauses too; λ is zeroed below and the guard brings the arm to rest.
  if (in.master.clutch && config_.coupling.mode == CouplingMode::kVelocityVelocity) out.task.primary.setZero();

  operator_commands(config_.coupling, map_, in.master, out.lambda);
  out.primary_twist = out.task.primary;
  // Column by column: k ≤ 6 fixed-size axpys, cheaper than Eigen's product for a matrix
  // whose column count is known only at run time.
  // (The task's column count is the map's k, checked at setup; bounded by it either way.)
  const int n_dirs = std::min(k, static_cast<int>(out.task.basis.cols()));
  Twist operator_twist = Twist::Zero();
  for (int i = 0; i < n_dirs; ++i) operator_twist.noalias() += out.lambda[i] * out.task.basis.col(i).head<6>();
  out.tool_twist = out.task.primary + operator_twist;

  // Cap the gripper's speed, keeping the twist's direction. The norms and the ratios are
  // needed only near or over a cap: below (1 − 1e-12)·cap², the rounded norm is below the cap
  // and its rounded ratio at most 1, so the scale would be 1 (the same result without two
  // square roots and two divisions on the common tick). Tiny caps (squares in the subnormal
  // range, where that margin does not hold) always take the exact path.
  const double v2 = out.tool_twist.head<3>().squaredNorm(), w2 = out.tool_twist.tail<3>().squaredNorm();
  const double v_cap = config_.max_tool_speed_m_s, w_cap = config_.max_tool_rate_rad_s;
  const double v_below2 = v_cap > 1e-100 ? v_cap * v_cap * (1.0 - 1e-12) : 0.0;
  const double w_below2 = w_cap > 1e-100 ? w_cap * w_cap * (1.0 - 1e-12) : 0.0;
  bool limited = false;
  if (!(v2 < v_below2 && w2 < w_below2)) {
    const double v = std::sqrt(v2), w = std::sqrt(w2);
    const double scale = std::max({1.0, v / v_cap, w / w_cap});
    limited = scale > 1.0;
    if (limited) out.tool_twist /= scale;
  }

  // Force cues (eqs. 9, 14): f_i = −∇Hᵀ J_G⁻¹ n_i = −(J_G⁻ᵀ ∇H)·n_i; ∇H also drives the
  // secondary motion of a redundant arm.
  JointVec grad = cost_grad_;
  out.cost = cost_h_;

  JointVec qd_request = j_inv_ * out.tool_twist;
  if (redundant) {
    JointVec qd0 = -config_.redundancy.k_limits * grad;
    qd0.array() -= config_.redundancy.k_center * (in.q - q_center_).array() * inv_half_range_.array();
    qd_request.noalias() += null_ * qd0;
  }
  out.guard_flags = guard_.filter(in.q, qd_request, out.qd_command);

  if (in.extra_cost != nullptr) {
    JointVec g_extra;
    const double h_extra = in.extra_cost->evaluate(in.q, g_extra);
    if (std::isfinite(h_extra) && g_extra.allFinite()) {  // a faulty term is ignored, never rendered
      out.cost += h_extra;
      grad += g_extra;
    }
  }
  const Vec6 y = j_inv_.transpose() * grad;
  for (int i = 0; i < n_dirs; ++i) out.cues[i] = -out.task.basis.col(i).head<6>().dot(y);
  master_feedback(config_.coupling, gains_, map_, in.master, out.cues, out.master_wrench, out.force_saturated);

  limited = limited || out.guard_flags != kGuardNone || out.inverse.damped || out.force_saturated;
  return limited ? StepResult::kLimited : StepResult::kOk;
}

}  // namespace nudge::control
