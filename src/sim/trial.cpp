// One trial of the experiment: run_trial's loop, its metrics and events.
#include "nudge/sim/trial.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "nudge/control/controller.hpp"
#include "nudge/math/lie.hpp"
#include "nudge/sim/camera.hpp"
#include "nudge/sim/kinematic_slave.hpp"

namespace nudge::sim {
namespace {

// Angle of the rotation R = aᵀb from the rotation matrices, θ = atan2(sin θ, cos θ) with
// sin θ = ½‖vee(R − Rᵀ)‖ and cos θ = ½(tr R − 1): accurate at every angle, and no
// quaternion conversion per tick. Steps between ticks are small (≤ ~1e-3 rad), where
// atan(x) = x − x³/3 + x⁵/5 − x⁷/7 + x⁹/9 is exact to double precision for x < 0.01
// (the next term is below 1e-21 of x); libm's atan2 otherwise.
inline double rotation_angle(const Mat3& a, const Mat3& b) {
  const double cos_t = 0.5 * (a.cwiseProduct(b).sum() - 1.0);  // tr(aᵀb) = Σ a∘b
  // (aᵀb)_ij = a.col(i)·b.col(j)
  const Vec3 vee(a.col(2).dot(b.col(1)) - a.col(1).dot(b.col(2)), a.col(0).dot(b.col(2)) - a.col(2).dot(b.col(0)),
                 a.col(1).dot(b.col(0)) - a.col(0).dot(b.col(1)));
  const double sin_t = 0.5 * vee.norm();
  if (cos_t > 0.0 && sin_t < 0.01 * cos_t) {
    const double x = sin_t / cos_t, x2 = x * x;
    return x * (1.0 + x2 * (-1.0 / 3 + x2 * (1.0 / 5 + x2 * (-1.0 / 7 + x2 * (1.0 / 9)))));
  }
  return std::atan2(sin_t, cos_t);
}

}  // namespace

void PathMetrics::add(const Pose& base_T_tool, bool accumulate, double* dp, double* da) noexcept {
  const Vec3 p = base_T_tool.translation();
  const Mat3 r = base_T_tool.linear();
  double l = 0.0, a = 0.0;
  if (have_prev_) {
    l = (p - p_prev_).norm();
    a = rotation_angle(r_prev_, r);
  }
  if (accumulate) {
    length_m += l;
    angle_rad += a;
  }
  if (dp) *dp = l;
  if (da) *da = a;
  p_prev_ = p;
  r_prev_ = r;
  have_prev_ = true;
}

const char* event_name(std::int32_t ev) {
  switch (ev) {
    case kEvNone: return "";
    case kEvFirstMotion: return "first_motion";
    case kEvClose: return "close";
    case kEvOpen: return "open";
    case kEvGrasp: return "grasp";
    case kEvRelease: return "release";
    case kEvClutchOn: return "clutch_on";
    case kEvClutchOff: return "clutch_off";
    case kEvLift: return "lift";
    case kEvHeld: return "held";
    case kEvTimeout: return "timeout";
    case kEvSlaveFault: return "slave_fault";
  }
  return "?";
}

TrialResult run_trial(const TrialConfig& cfg, const control::Condition& condition, const Subject& subject,
                      hw::Slave& slave, TrialLog* log, std::uint64_t trial_seed, const control::CostTerm* extra_cost,
                      TrialObserver* observer) {
  const double dt = cfg.control.common.dt_s;
  if (!(cfg.trial.time_limit_s > 0.0)) throw std::invalid_argument("trial.time_limit_s must be > 0");
  const model::Model robot = scene_robot(cfg.scene);
  control::Controller ctl = control::make_controller(robot, cfg.control, condition);
  control::MasterDynamics master(cfg.master);
  VirtualOperator op(subject, cfg.scene, cfg.control, condition, cfg.master, trial_seed);
  const Pose rest = object_rest_pose(cfg.scene);
  slave.reset(cfg.scene.q_home, rest);
  ctl.reset(cfg.scene.q_home);
  master.reset();

  // The camera of the real-time loop (per-trial bias, per-sample noise, zero-order hold),
  // on the trial's clock.
  SimulatedCamera camera(cfg.scene.sensor, trial_seed, subject.seed);
  const std::int64_t dt_ns = std::llround(dt * 1e9);
  Pose sensed = rest;

  const long max_ticks = static_cast<long>(std::ceil(cfg.trial.time_limit_s / dt));
  const bool logging = log != nullptr && cfg.trial.log_enabled;
  if (logging) {
    log->rows.clear();
    log->nq = robot.nq;
    log->rows.reserve(static_cast<std::size_t>(max_ticks / cfg.trial.log_decimation + 2));
  }

  TrialResult res;
  res.condition = control::to_string(condition);
  res.subject_seed = subject.seed;
  res.trial_seed = trial_seed;
  res.slave = std::string(slave.name());

  control::ControlInput in;
  in.extra_cost = extra_cost;
  in.want_task_error = logging;  // read by the log rows only
  control::ControlOutput out;
  OperatorObservation obs;
  OperatorAction act;
  bool held = false, moved = false, prev_clutch = false, prev_close = false, prev_grasped = false;
  PathMetrics path, path_at_lift;
  LiftDetector lift(cfg.scene);
  std::size_t lift_row = 0;
  double t = 0.0;
  long tick = 0;
  // Per trial, not per tick: the condition's coupling, the axis map, the joint ranges.
  const control::CouplingParams& coupling = cfg.control.coupling(condition);
  const control::AxisMap& cue_map = ctl.axis_map();
  JointVec q_range = JointVec::Ones();
  for (int i = 0; i < robot.nq; ++i) q_range[i] = robot.q_max[i] - robot.q_min[i];
  // A kinematic slave with the controller's chain has, while it carries the block, the
  // forward kinematics of the q the controller gets next: handed over, computed once.
  const auto* kinematic_slave = dynamic_cast<const KinematicSlave*>(&slave);
  if (kinematic_slave && !model::same_kinematics(kinematic_slave->robot(), ctl.model())) kinematic_slave = nullptr;
  if (observer) observer->on_tick(0.0, slave);  // setup done: from here on nothing allocates
  for (; tick < max_ticks; ++tick) {
    const hw::SlaveState& ss = slave.state();
    t = tick * dt;
    std::int32_t event = kEvNone;
    in.q = ss.q;
    in.kinematics = kinematic_slave ? kinematic_slave->current_kinematics() : nullptr;
    for (int i = 0; i < robot.nq; ++i) {
      // The division only when the margin might be a new minimum: m > b + |b|·1e-12 with
      // b = min·range (range > 0; 1e-300 covers b's rounding where it underflows) means
      // m/range > min, whose rounding is then ≥ min.
      const double m = std::min(ss.q[i] - robot.q_min[i], robot.q_max[i] - ss.q[i]);
      const double b = res.limit_margin * q_range[i];
      if (!(m > b + std::abs(b) * 1e-12 + 1e-300)) res.limit_margin = std::min(res.limit_margin, m / q_range[i]);
    }
    in.object_valid = camera.sense_pose(ss.base_T_object, tick * dt_ns, sensed);
    in.base_T_object = sensed;
    if (observer && in.object_valid) observer->on_camera(t, sensed);
    in.master = master.state();
    const control::StepResult sr = ctl.step(in, out);
    if (sr == control::StepResult::kLimited) ++res.limited_ticks;
    if (control::is_stop(sr)) ++res.stopped_ticks;

    obs.t_s = t;
    obs.base_T_tool = out.base_T_tool;
    obs.base_T_object = ss.base_T_object;
    obs.object_grasped = ss.object_grasped;
    obs.master = master.state();
    op.step(obs, act);

    // Metrics on the gripper pose of this tick.
    const Vec3 p = out.base_T_tool.translation();
    {
      double dp = 0.0, da = 0.0;
      path.add(out.base_T_tool, moved, &dp, &da);
      if (!moved && tick > 0 && (dp / dt > cfg.trial.motion_threshold_m_s || da / dt > cfg.trial.motion_threshold_rad_s)) {
        moved = true;
        res.t_first_motion_s = t - dt;
        event = kEvFirstMotion;
        path.length_m += dp;  // the step that revealed the motion counts
        path.angle_rad += da;
      }
    }
    if (out.cost > 0.0) res.cue_active_time_s += dt;
    double cue_f2 = 0.0;
    for (int i = 0; i < cue_map.dof; ++i)
      if (cue_map.axis[i] < 3) cue_f2 += std::pow(coupling.cue_gain * out.cues[i], 2);
    // As rendered: the device cannot exceed its force limit.
    res.peak_cue_force_N = std::max(res.peak_cue_force_N, std::min(std::sqrt(cue_f2), coupling.max_force_N));

    if (act.clutch != prev_clutch) event = act.clutch ? kEvClutchOn : kEvClutchOff;
    if (act.close_gripper != prev_close) event = act.close_gripper ? kEvClose : kEvOpen;
    prev_clutch = act.clutch;
    prev_close = act.close_gripper;

    if (logging && tick % cfg.trial.log_decimation == 0) {
      LogRow& r = log->rows.emplace_back();
      r.t = t;
      r.phase = static_cast<std::int32_t>(op.phase());
      r.event = event;
      const control::MasterState& m = master.state();
      for (int j = 0; j < 6; ++j) {
        r.x_m[j] = m.x[j];
        r.xd_m[j] = m.xd[j];
        r.lambda[j] = j < out.lambda.size() ? out.lambda[j] : 0.0;
        r.cues[j] = j < out.cues.size() ? out.cues[j] : 0.0;
        r.tau_master[j] = out.master_wrench[j];
        r.tau_hand[j] = act.hand_wrench[j];
      }
      for (int j = 0; j < kMaxDof; ++j) {
        r.q[j] = ss.q[j];
        r.qd_cmd[j] = out.qd_command[j];
      }
      r.clutch = m.clutch;
      r.close_cmd = act.close_gripper;
      r.grasped = ss.object_grasped;
      for (int j = 0; j < 3; ++j) r.tool_p[j] = p[j], r.obj_p[j] = ss.base_T_object.translation()[j];
      const Eigen::Quaterniond qt(out.base_T_tool.linear());
      r.tool_quat[0] = qt.w(), r.tool_quat[1] = qt.x(), r.tool_quat[2] = qt.y(), r.tool_quat[3] = qt.z();
      r.cost_h = out.cost;
      r.opening_m = ss.gripper_opening_m;
      r.task_error_rad = out.task.error;
      r.distance_m = out.task.distance_m;
    }

    master.set_clutch(act.clutch);
    master.step(out.master_wrench, act.hand_wrench, dt);
    hw::SlaveCommand cmd;
    cmd.qd = out.qd_command;
    cmd.close_gripper = act.close_gripper;
    if (slave.step(cmd, dt) == hw::SlaveStatus::kFault) {
      res.slave_fault = true;
      if (logging && !log->rows.empty()) log->rows.back().event = kEvSlaveFault;
      ++tick;
      break;
    }
    if (observer) observer->on_tick(static_cast<double>(tick + 1) * dt, slave);
    const hw::SlaveState& s2 = slave.state();
    if (s2.table_contact) ++res.table_contact_ticks;
    if (s2.object_grasped != prev_grasped && logging && !log->rows.empty())
      log->rows.back().event = s2.object_grasped ? kEvGrasp : kEvRelease;
    prev_grasped = s2.object_grasped;
    // After the grasp the approach-axis task gives way (basis frozen, primary twist zero).
    if (s2.object_grasped != held) {
      held = s2.object_grasped;
      ctl.set_hold(held);
    }
    // The block's state at the end of this tick, time (tick + 1)·dt.
    const LiftDetector::State before = lift.state();
    const LiftDetector::State now = lift.update(static_cast<double>(tick + 1) * dt, s2.object_grasped,
                                                s2.base_T_object.translation().z());
    if (now != LiftDetector::State::kDown && before == LiftDetector::State::kDown) {  // lift-off
      path_at_lift = path;
      lift_row = logging && !log->rows.empty() ? log->rows.size() - 1 : 0;
    }
    if (now == LiftDetector::State::kHeld) {
      res.success = true;
      if (logging && !log->rows.empty()) {
        log->rows[lift_row].event = kEvLift;
        if (log->rows.size() - 1 != lift_row) log->rows.back().event = kEvHeld;
      }
      ++tick;
      break;
    }
  }
  res.sim_time_s = tick * dt;
  if (!res.success && logging && !log->rows.empty() && !res.slave_fault) log->rows.back().event = kEvTimeout;
  const double t0 = moved ? res.t_first_motion_s : 0.0;
  if (res.success) path = path_at_lift;  // the metrics end at lift-off, not after the hold
  res.completion_time_s = (res.success ? lift.t_lift_s() : res.sim_time_s) - t0;
  res.trajectory_length_m = path.length_m;
  res.angular_motion_rad = path.angle_rad;
  res.clutch_count = op.clutches();
  res.grasp_attempts = op.grasp_attempts();
  res.submovements = op.submovements();
  res.joint_limit_clamps = slave.state().joint_limit_clamps;
  return res;
}

}  // namespace nudge::sim
