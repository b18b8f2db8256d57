#include "nudge/sim/operator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include "nudge/math/lie.hpp"

namespace nudge::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRotLength_m = 0.1;  // weights 1 rad like 0.1 m when fitting λ to a pose error
constexpr double kHandMass_kg = 1.5, kHandInertia_kgm2 = 0.01;  // effective hand/arm inertia

// Minimum-jerk position, velocity and acceleration factors at phase u ∈ [0, 1] of duration T.
inline void min_jerk(double u, double T, double& s, double& ds, double& dds) {
  u = std::clamp(u, 0.0, 1.0);
  const double u2 = u * u, u3 = u2 * u;
  s = u3 * (10.0 - 15.0 * u + 6.0 * u2);
  ds = 30.0 * u2 * (1.0 - 2.0 * u + u2) / T;
  dds = 60.0 * u * (1.0 - 3.0 * u + 2.0 * u2) / (T * T);
}

}  // namespace

const char* to_string(OperatorPhase p) {
  switch (p) {
    case OperatorPhase::kReact: return "react";
    case OperatorPhase::kAlign: return "align";
    case OperatorPhase::kDescend: return "descend";
    case OperatorPhase::kClosing: return "closing";
    case OperatorPhase::kRetreat: return "retreat";
    case OperatorPhase::kLift: return "lift";
  }
  return "?";
}

VirtualOperator::VirtualOperator(const Subject& subject, const Scene& scene, const control::ControlSettings& control,
                                 const control::Condition& condition, const control::MasterDynamicsParams& master,
                                 std::uint64_t trial_seed)
    : task_(control::task_for(control, condition)),
      p_(practiced(subject.params, subject.practice)),
      scene_(scene),
      condition_(condition),
      coupling_(control.coupling(condition)),
      map_(control::axis_map_for(control, condition)),
      master_(master),
      cue_(cue_response_params(p_), control.common.dt_s),
      rng_(trial_seed * 0xD1B54A32D192ED03ULL + subject.seed * 0x9E3779B97F4A7C15ULL + 1) {
  for (int i = 0; i < map_.dof; ++i) driven_[map_.axis[i]] = true;
  // The hand's impedance per axis (constant for the trial): stiffness, and the damping that
  // gives it the subject's damping ratio with the device's and the hand's own inertia.
  for (int j = 0; j < 6; ++j) {
    const bool rot = j >= 3;
    hand_k_[j] = rot ? p_.hand_stiffness_Nm_per_rad : p_.hand_stiffness_N_per_m;
    const double mass = master_.mass[j] + (rot ? kHandInertia_kgm2 : kHandMass_kg);
    hand_b_[j] = 2.0 * p_.hand_damping_ratio * std::sqrt(hand_k_[j] * mass);
  }
  next_decision_t_ = p_.reaction_time_s;
  // The learned internal model of this condition's mapping errs by a rotation about an axis of
  // the subject's own (fixed per subject and condition, so the error is systematic, like an
  // incompletely adapted visuomotor rotation) whose angle shrinks with practice (practiced()).
  // Its own generator: the per-trial draws of rng_ are the same with and without it.
  if (p_.mapping_error_rad > 0.0) {
    const std::uint64_t cond = static_cast<std::uint64_t>(condition.involvement) * 2u + static_cast<std::uint64_t>(condition.coupling);
    std::mt19937_64 g(subject.seed * 0xA24BAED4963EE407ULL + cond * 0x9FB21C651E98DF25ULL + 7u);
    std::normal_distribution<double> n01(0.0, 1.0);
    Vec3 axis(n01(g), n01(g), n01(g));
    if (axis.norm() < 1e-9) axis = Vec3::UnitZ();
    mapping_error_ = exp_so3(p_.mapping_error_rad * axis.normalized());
  }
}

VirtualOperator::Percept VirtualOperator::perceive(double t) noexcept {
  // The sample closest to t − delay (the oldest one if the history is shorter).
  const int delay_ticks_max = hist_count_ - 1;
  int back = 0;
  if (hist_count_ > 1) {
    const double dt = hist_t_[hist_head_] - hist_t_[(hist_head_ + kHistory - 1) % kHistory];
    back = dt > 0 ? static_cast<int>(std::lround(p_.visuomotor_delay_s / dt)) : 0;
    back = std::clamp(back, 0, std::min(delay_ticks_max, kHistory - 1));
  }
  (void)t;
  const Sample& s = hist_[(hist_head_ - back + kHistory) % kHistory];
  Percept pc;
  pc.grasped = s.grasped;
  pc.base_T_object = Pose::Identity();
  // Through a unit quaternion, as a person's percept of an orientation is a rotation (this
  // also keeps the percepts' bits as when the history stored quaternions).
  pc.base_T_object.linear() = Eigen::Quaterniond(s.r_obj).toRotationMatrix();
  pc.base_T_object.translation() = s.p_obj;
  // Noise on the relative pose: SD grows with the gripper-object distance; depth (along
  // the viewing direction X_B, the operator looks over the robot) is less precise.
  const double dist = (s.p_tool - s.p_obj).norm();
  const double sd = p_.percept_position_m + p_.percept_weber * dist;
  const Vec3 n(p_.percept_depth_factor * sd * gauss(), sd * gauss(), sd * gauss());
  const Vec3 w(gauss(), gauss(), gauss());
  pc.base_T_tool = Pose::Identity();
  pc.base_T_tool.linear() = exp_so3(p_.percept_angle_rad * w) * Eigen::Quaterniond(s.r_tool).toRotationMatrix();
  pc.base_T_tool.translation() = s.p_tool + n;
  return pc;
}

Mat3 VirtualOperator::grasp_orientation(const Percept& pc) const noexcept {
  // Top grasp: Z_G = −Z_O, X_G = ±Y_O (both finger assignments hold the block); the nearer one.
  const Mat3& ro = pc.base_T_object.linear();
  Mat3 a;
  a.col(0) = ro.col(1);
  a.col(1) = ro.col(0);
  a.col(2) = -ro.col(2);
  Mat3 b = a;
  b.col(0) = -a.col(0);
  b.col(1) = -a.col(1);
  const Mat3& rt = pc.base_T_tool.linear();
  const double ta = Eigen::AngleAxisd(a * rt.transpose()).angle();
  const double tb = Eigen::AngleAxisd(b * rt.transpose()).angle();
  return ta <= tb ? a : b;
}

bool VirtualOperator::plan_towards(const OperatorObservation& obs, const Percept& pc, const Vec3& p_goal,
                                   const Mat3& r_goal, double tol_p, double tol_r) noexcept {
  const Mat3& r_t = pc.base_T_tool.linear();
  const Vec3 dp = p_goal - pc.base_T_tool.translation();  // base frame
  const Vec3 dth = log_so3(r_goal * r_t.transpose());      // base frame
  // The directions as the operator believes them: the task's geometry on what it sees.
  task_->set_hold(pc.grasped);
  task_->evaluate(control::TaskInput{pc.base_T_tool, pc.base_T_object}, believed_);
  if (believed_.basis.cols() != map_.dof || !believed_.basis.allFinite()) return false;
  const DirBasis& n = believed_.basis;
  const int k = map_.dof;

  // The operator's frame is the base frame (it looks along X_B); its estimate of the tool
  // frame errs more the more the tool is turned away from it (mental rotation).
  const double misalign = Eigen::AngleAxisd(r_t).angle();
  const Vec3 e(gauss(), gauss(), gauss());
  const Mat3 r_est = exp_so3(p_.mental_rotation_noise_rad * (misalign / kPi) * e) * r_t;
  Twist du;
  du << r_est.transpose() * dp, r_est.transpose() * dth;
  // A novice's internal model of the mapping: the motion it commands is turned by its error.
  if (p_.mapping_error_rad > 0.0) {
    du.head<3>() = mapping_error_ * du.head<3>().eval();
    du.tail<3>() = mapping_error_ * du.tail<3>().eval();
  }

  // An operator left with fewer than three directions (approach_line, autonomous_grasp) cannot
  // correct the pose by itself: it judges the whole pose error, acts where its directions
  // help, and otherwise waits for the autonomy (docs/operator_model.md, "Few operator DoF").
  if (k < 3) {
    DirVec lam0 = DirVec::Zero(k);
    if (k > 0) {
      Vec6 w0;
      w0 << 1, 1, 1, kRotLength_m * kRotLength_m, kRotLength_m * kRotLength_m, kRotLength_m * kRotLength_m;
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> a0 = n.transpose() * w0.asDiagonal() * n;
      a0.diagonal().array() += 1e-9;
      lam0 = a0.ldlt().solve(DirVec(n.transpose() * w0.asDiagonal() * du));
    }
    if (dp.norm() < tol_p && dth.norm() < tol_r) return false;
    const Twist reach = n * lam0;  // what its own directions can do about the error
    if (reach.head<3>().norm() < tol_p && reach.tail<3>().norm() < tol_r) {
      next_decision_t_ = obs.t_s + p_.refractory_s;  // watch, decide again
      return true;
    }
  }

  // λ-displacement that best produces du (weighted least squares in the operator basis).
  Vec6 wts;
  wts << 1, 1, 1, kRotLength_m * kRotLength_m, kRotLength_m * kRotLength_m, kRotLength_m * kRotLength_m;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> a = n.transpose() * wts.asDiagonal() * n;
  DirVec rhs = n.transpose() * wts.asDiagonal() * du;
  a.diagonal().array() += 1e-9;
  DirVec lam = a.ldlt().solve(rhs);

  // Translation group: directions that move the TCP; rotation group: pure rotations.
  Vec3 rot_part = Vec3::Zero();
  bool is_trans[6] = {false, false, false, false, false, false};
  for (int i = 0; i < k; ++i) {
    is_trans[i] = n.col(i).head<3>().norm() > 1e-6;
    if (!is_trans[i]) rot_part += lam[i] * n.col(i).tail<3>();
  }
  const double e_t = dp.norm() / tol_p, e_r = (k < 3 ? dth.norm() : rot_part.norm()) / tol_r;
  if (e_t < 1.0 && e_r < 1.0) return false;
  const bool trans_first = e_t >= e_r;
  for (int i = 0; i < k; ++i)
    if (is_trans[i] != trans_first) lam[i] *= p_.concurrency;
  const double id_bits = std::log2(1.0 + std::max(e_t, e_r));
  double T = p_.fitts_a_s + p_.fitts_b_s * id_bits;
  const double plan_latency = p_.mental_rotation_time_s * misalign / kPi;

  // Executed amplitude: signal-dependent noise on each direction.
  for (int i = 0; i < k; ++i) lam[i] *= 1.0 + p_.motor_noise * gauss();

  // Handle displacement per master axis that produces λ.
  Vec6 dx = Vec6::Zero();
  for (int i = 0; i < k; ++i) {
    const double kl = coupling_.k_lambda[i];
    if (kl > 0.0) dx[map_.axis[i]] = map_.sign[i] * lam[i] / kl;
  }
  // The way it now wants each handle axis to go: what a felt force is judged against.
  intent_.hold_still = false;
  for (int j = 0; j < 6; ++j) intent_.sign[j] = static_cast<signed char>(dx[j] > 0.0 ? 1 : (dx[j] < 0.0 ? -1 : 0));
  const double t0 = obs.t_s + plan_latency;
  n_seg_ = 0;
  const Vec6 x_now = x_hold_;
  if (condition_.coupling == control::CouplingMode::kVelocityVelocity) {
    // The handle must travel dx; keep the movement inside the comfortable workspace, clutching
    // to re-centre it first when needed.
    double scale = 1.0;
    const double span_t = dx.head<3>().norm();
    if (span_t > 2.0 * p_.comfort_radius_m) scale = std::min(scale, 2.0 * p_.comfort_radius_m / span_t);
    for (int j = 3; j < 6; ++j)
      if (std::abs(dx[j]) > 2.0 * p_.comfort_rotation_rad) scale = std::min(scale, 2.0 * p_.comfort_rotation_rad / std::abs(dx[j]));
    dx *= scale;
    const Vec6 x_end = x_now + dx;
    bool out = x_end.head<3>().norm() > p_.comfort_radius_m;
    for (int j = 3; j < 6; ++j) out = out || std::abs(x_end[j]) > p_.comfort_rotation_rad;
    double t = t0;
    Vec6 x_start = x_now;
    if (out) {
      // Clutch, move the handle so the coming movement is centred, release.
      Vec6 x_c = -0.5 * dx;
      for (int j = 0; j < 6; ++j)
        if (!driven_[j]) x_c[j] = 0.0;
      const double dist = (x_c - x_now).head<3>().norm() + kRotLength_m * (x_c - x_now).tail<3>().norm();
      const double t_rep = p_.fitts_a_s + p_.fitts_b_s * std::log2(1.0 + dist / 0.02);
      Segment s;
      s.kind = Segment::kMinJerk;
      s.clutch = true;
      s.t0 = t;
      s.x0 = x_now;
      s.dx = Vec6::Zero();
      s.t_end = t + p_.clutch_press_s;  // press
      seg_[n_seg_++] = s;
      s.t0 = s.t_end;
      s.dx = x_c - x_now;
      s.t_end = s.t0 + t_rep;
      seg_[n_seg_++] = s;
      s.t0 = s.t_end;
      s.x0 = x_c;
      s.dx = Vec6::Zero();
      s.t_end = s.t0 + p_.clutch_press_s;  // release
      seg_[n_seg_++] = s;
      t = s.t_end;
      x_start = x_c;
      ++clutches_;
    }
    Segment m;
    m.kind = Segment::kMinJerk;
    m.t0 = t;
    m.x0 = x_start;
    m.dx = dx;
    m.t_end = t + T;
    seg_[n_seg_++] = m;
    x_hold_ = x_start + dx;
  } else {
    // PV: deflect the handle, hold, release; ∫x dt = peak·(tr + th).
    double tr = std::min(p_.pv_rise_s, T / 3.0);
    double th = std::max(0.0, T - 2.0 * tr);
    Vec6 peak = dx / (tr + th);
    double over = peak.head<3>().norm() / p_.pv_max_displacement_m;
    for (int j = 3; j < 6; ++j) over = std::max(over, std::abs(peak[j]) / p_.pv_max_rotation_rad);
    if (over > 1.0) {
      // Too fast for a comfortable deflection: hold longer instead.
      th = (tr + th) * over - tr;
      peak /= over;
    }
    const double th_exec = std::max(0.0, th * (1.0 + p_.timing_cv * gauss()));
    Segment m;
    m.kind = Segment::kPulse;
    m.t0 = t0;
    m.tr = tr;
    m.th = th_exec;
    m.x0 = Vec6::Zero();
    m.dx = peak;
    m.t_end = t0 + 2.0 * tr + th_exec;
    seg_[n_seg_++] = m;
    x_hold_ = Vec6::Zero();
    T = 2.0 * tr + th_exec;
  }
  ++submovements_;
  // Move and wait: the next plan uses a percept of the state after this movement ended.
  const double end = seg_[n_seg_ - 1].t_end;
  next_decision_t_ = std::max(end + p_.visuomotor_delay_s, t0 + p_.refractory_s);
  return true;
}

void VirtualOperator::decide(const OperatorObservation& obs) noexcept {
  const Percept pc = perceive(obs.t_s);
  const Vec3 o_p = pc.base_T_object.translation();
  const Vec3 o_z = pc.base_T_object.linear().col(2);
  // The TCP aims slightly below the block centre so the fingertips overlap its sides.
  const Vec3 grasp_p = o_p - 0.004 * o_z;
  switch (phase_) {
    case OperatorPhase::kReact:
      phase_ = OperatorPhase::kAlign;
      [[fallthrough]];
    case OperatorPhase::kAlign: {
      // With no direction of its own (autonomous_grasp) the operator has no approach to plan:
      // it only judges the grasp pose the autonomy brings the gripper to.
      if (map_.dof > 0) {
        const Mat3 r = grasp_orientation(pc);
        const Vec3 pre = grasp_p + p_.pregrasp_height_m * o_z;
        if (plan_towards(obs, pc, pre, r, 2.0 * p_.accept_position_m, 1.5 * p_.accept_angle_rad)) return;
      }
      phase_ = OperatorPhase::kDescend;
      [[fallthrough]];
    }
    case OperatorPhase::kDescend: {
      const Mat3 r = grasp_orientation(pc);
      if (plan_towards(obs, pc, grasp_p, r, p_.accept_position_m, p_.accept_angle_rad)) return;
      // Judged in place: let the handle rest and close; any push away is now unwanted.
      close_ = true;
      intent_.hold_still = true;
      ++grasp_attempts_;
      phase_ = OperatorPhase::kClosing;
      next_decision_t_ = obs.t_s + scene_.gripper.close_time_s + p_.visuomotor_delay_s + p_.refractory_s;
      return;
    }
    case OperatorPhase::kClosing: {
      if (pc.grasped) {
        phase_ = OperatorPhase::kLift;
        fixed_goal_p_ = pc.base_T_tool.translation() + Vec3(0, 0, scene_.lift_height_m + 0.04);
        fixed_goal_r_ = pc.base_T_tool.linear();
        plan_towards(obs, pc, fixed_goal_p_, fixed_goal_r_, 0.01, 0.2);
        return;
      }
      // Missed: reopen, back off upwards, correct, try again.
      close_ = false;
      phase_ = OperatorPhase::kRetreat;
      retreat_height_m_ = kRetreatHeight_m;
      retreat_start_t_ = obs.t_s;
      next_decision_t_ = obs.t_s + scene_.gripper.open_time_s + p_.refractory_s;
      return;
    }
    case OperatorPhase::kRetreat: {
      // Back off above the block *as now perceived*: a failed close may have pushed it
      // aside, and a goal fixed to the old TCP position is then out of reach in shared
      // control (the autonomy keeps the approach axis on the block, so only poses that
      // look at it are reachable). A person who cannot get there starts over.
      if (map_.dof == 0) {  // nothing to back off with: judge the pose again once open
        phase_ = OperatorPhase::kDescend;
        next_decision_t_ = obs.t_s + p_.refractory_s;
        return;
      }
      if (obs.t_s - retreat_start_t_ > kRetreatGiveUp_s) {
        phase_ = OperatorPhase::kAlign;
        next_decision_t_ = obs.t_s + p_.refractory_s;
        return;
      }
      if (plan_towards(obs, pc, grasp_p + retreat_height_m_ * o_z, grasp_orientation(pc), 2.0 * p_.accept_position_m,
                       1.5 * p_.accept_angle_rad))
        return;
      phase_ = OperatorPhase::kDescend;
      next_decision_t_ = obs.t_s + p_.refractory_s;
      return;
    }
    case OperatorPhase::kLift: {
      if (!pc.grasped) {  // dropped: start over from above
        close_ = false;
        phase_ = OperatorPhase::kRetreat;
        retreat_height_m_ = p_.pregrasp_height_m;
        retreat_start_t_ = obs.t_s;
        next_decision_t_ = obs.t_s + scene_.gripper.open_time_s + p_.refractory_s;
        return;
      }
      if (!plan_towards(obs, pc, fixed_goal_p_, fixed_goal_r_, 0.01, 0.2)) {
        fixed_goal_p_ += Vec3(0, 0, 0.03);  // keep lifting until the trial ends
        next_decision_t_ = obs.t_s + p_.refractory_s;
      }
      return;
    }
  }
}

void VirtualOperator::eval_segments(double t, Vec6& x, Vec6& xd, Vec6& xdd, bool& clutch) const noexcept {
  xd.setZero();
  xdd.setZero();
  clutch = false;
  for (int i = 0; i < n_seg_; ++i) {
    const Segment& s = seg_[i];
    if (t < s.t0) {  // not started yet: hold where the previous one left the handle
      x = s.x0;
      clutch = i > 0 && seg_[i - 1].clutch && s.clutch;
      return;
    }
    if (t >= s.t_end) continue;
    clutch = s.clutch;
    double f, df, ddf;
    if (s.kind == Segment::kMinJerk) {
      min_jerk((t - s.t0) / (s.t_end - s.t0), s.t_end - s.t0, f, df, ddf);
      x = s.x0 + f * s.dx;
      xd = df * s.dx;
      xdd = ddf * s.dx;
    } else {
      const double u = t - s.t0;
      if (u < s.tr) {
        min_jerk(u / s.tr, s.tr, f, df, ddf);
      } else if (u < s.tr + s.th) {
        f = 1.0, df = 0.0, ddf = 0.0;
      } else {
        min_jerk((u - s.tr - s.th) / s.tr, s.tr, f, df, ddf);
        f = 1.0 - f, df = -df, ddf = -ddf;
      }
      x = s.x0 + f * s.dx;
      xd = df * s.dx;
      xdd = ddf * s.dx;
    }
    return;
  }
  x = x_hold_;
}

void VirtualOperator::step(const OperatorObservation& obs, OperatorAction& act) noexcept {
  hist_head_ = (hist_head_ + 1) % kHistory;
  Sample& s = hist_[hist_head_];
  s.p_tool = obs.base_T_tool.translation();
  s.r_tool = obs.base_T_tool.linear();
  s.p_obj = obs.base_T_object.translation();
  s.r_obj = obs.base_T_object.linear();
  s.grasped = obs.object_grasped;
  hist_t_[hist_head_] = obs.t_s;
  hist_count_ = std::min(hist_count_ + 1, kHistory);

  if (obs.t_s >= next_decision_t_) decide(obs);

  Vec6 x, xd, xdd;
  bool clutch;
  eval_segments(obs.t_s, x, xd, xdd, clutch);
  for (int j = 0; j < 6; ++j)
    if (!driven_[j]) x[j] = xd[j] = xdd[j] = 0.0;
  x_int_ = x;

  // Hand: learned feed-forward of the device (mass, friction, damping, centring spring) plus
  // an impedance around the intended handle motion.
  // What it feels beyond its own feed-forward is the impedance's stiffness term: the push it
  // takes to keep the handle where it intends (zero when no cue acts); its deliberate
  // response to that is a feed-forward force of its own (cue_response.hpp).
  const bool pv = condition_.coupling == control::CouplingMode::kPositionVelocity;
  const control::MasterState& m = obs.master;
  const Wrench& comp = cue_.compensation();
  Wrench felt, own;
  for (int j = 0; j < 6; ++j) {
    double ff = master_.mass[j] * xdd[j] + master_.viscous[j] * xd[j];
    if (driven_[j]) {
      ff += coupling_.b_damping[j] * xd[j];
      if (pv && !clutch) ff += coupling_.k_spring[j] * x[j];
    }
    felt[j] = hand_k_[j] * (x[j] - m.x[j]);
    own[j] = ff + comp[j];
    act.hand_wrench[j] = own[j] + felt[j] + hand_b_[j] * (xd[j] - m.xd[j]);
  }
  cue_.step(felt, own, driven_, intent_);
  act.clutch = clutch;
  act.close_gripper = close_;
}

}  // namespace nudge::sim
