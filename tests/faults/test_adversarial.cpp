// Adversarial simulated operator: seeded trials in which the hand wrench on the simulated
// master (eq. 6) pushes the arm towards its joint limits and singularities, through the real
// Controller + MasterDynamics + KinematicSlave, and counts every violated bound.
//
// Strategies (switched at random every 0.1-0.6 s within a trial):
//   limits       push the driven master axes along −f, the λ direction that increases the
//                joint-limit cost H(q) fastest (dH/dλ = ∇Hᵀ J_G# N = −fᵀ); when no joint is
//                in its cue band, push towards the nearest limit instead: λ along
//                −Nᵀ J_G#ᵀ (q_mid − q), i.e. dq ∝ J# N λ moving away from the mid-range;
//   singular     push along the λ direction that decreases |det J| fastest (finite
//                differences of log|det J| over q, mapped through J_G# N);
//   random       large random pushes (up to 3× the device's force limit) on all axes;
//   clutch       random pushes with the clutch toggled every 10-60 ms;
//   nan          bursts (5-50 ticks) of NaN/Inf in the master state or the object pose
//                reaching the controller, between random pushes.
// Starts are random, a third of them at a joint limit, a third at a singular pose.
//
// Trials: NUDGE_ADVERSARIAL_TRIALS (default 60; ctest's `slow` test runs 2000), each
// NUDGE_ADVERSARIAL_SECONDS simulated seconds (default 2.5). The counts are printed and
// must all be zero.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "fault_util.hpp"
#include "nudge/control/master_dynamics.hpp"

inline constexpr int kViperDof = 6;  // the 6-joint Viper S850 these tests drive

using namespace nudge;
using namespace nudge::faults;

namespace {

int env_int(const char* name, int def) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : def;
}
double env_double(const char* name, double def) {
  const char* v = std::getenv(name);
  return v && *v ? std::atof(v) : def;
}

double log_abs_det(const model::Model& m, const JointVec& q, model::Data& d) {
  model::forward_kinematics(m, q, d);
  Jacobian j;
  model::jacobian_base(m, d, model::Frame::kTool, j);
  return std::log(std::abs(j.determinant()) + 1e-300);
}

struct Totals {
  Violations v;
  std::uint64_t slave_clamps = 0, stopped_ticks = 0, damped_ticks = 0, cue_ticks = 0, saturated_ticks = 0;
  std::uint64_t trials = 0;
  double min_sigma_arm = 1e9, min_sigma_wrist = 1e9, min_margin_rad = 1e9, max_cue_N = 0;
};

enum Strategy { kLimits, kSingular, kRandom, kClutch, kNanBurst, kNumStrategies };

void run_trial(std::uint64_t seed, double seconds, Totals& tot) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double a, double b) { return a + (b - a) * u01(rng); };

  const sim::Scene scene = sim::default_scene();
  const model::Model robot = sim::scene_robot(scene);
  const control::ControlSettings settings = control::default_control_settings();
  const control::Condition cond = control::kPaperConditions[rng() % 4];
  control::Controller ctrl = control::make_controller(robot, settings, cond);
  const control::CouplingParams& cp = settings.coupling(cond);
  const control::AxisMap& map = ctrl.axis_map();
  const double dt = ctrl.config().dt_s;

  // Start: random inside the limits; a third at a joint limit; a third singular.
  JointVec q0 = JointVec::Zero();
  for (int j = 0; j < kViperDof; ++j) q0[j] = uni(robot.q_min[j] * 0.8, robot.q_max[j] * 0.8);
  const int start_kind = static_cast<int>(rng() % 3);
  if (start_kind == 1) {
    const int j = static_cast<int>(rng() % kViperDof);
    q0[j] = rng() % 2 ? robot.q_max[j] : robot.q_min[j];
  } else if (start_kind == 2) {
    const int s = static_cast<int>(rng() % 3);
    if (s == 0) q0[4] = 0.0;
    if (s == 1) q0[2] = 1.78947;
    if (s == 2) {
      JointVec qs = JointVec::Zero();
      if (shoulder_singular_pose(robot, uni(0.5, 3.0), qs)) q0 = qs;
    }
  }
  Pose object = object_ahead(robot, q0, uni(0.1, 0.5));
  object.translation() += Vec3(uni(-0.2, 0.2), uni(-0.2, 0.2), uni(-0.1, 0.1));

  sim::KinematicSlave slave(scene);
  slave.reset(q0, object);
  control::MasterDynamics master;
  master.reset();
  BoundsChecker bounds(robot, ctrl.config());
  control::ControlInput in;
  control::ControlOutput out;
  model::Data d;
  JointInverse j_inv;
  model::InverseInfo info;

  Strategy strat = kRandom;
  int ticks_left_in_strategy = 0, burst_left = 0, next_clutch_toggle = 0;
  bool clutch = false;
  Vec6 push = Vec6::Zero();  // hand wrench direction/magnitude on the master (N, N·m)
  const double f_max = cp.max_force_N, t_max = cp.max_torque_Nm;
  const int n = static_cast<int>(seconds / dt);
  std::uint64_t clamps0 = 0;
  for (int k = 0; k < n; ++k) {
    const JointVec q = slave.state().q;
    if (ticks_left_in_strategy-- <= 0) {
      strat = static_cast<Strategy>(rng() % kNumStrategies);
      ticks_left_in_strategy = static_cast<int>(uni(0.1, 0.6) / dt);
      burst_left = 0;
    }
    // Re-plan the push direction at 50 Hz (a fast, strong operator).
    if (k % 20 == 0) {
      Eigen::Matrix<double, 6, 1> dl = Eigen::Matrix<double, 6, 1>::Zero();  // desired λ direction (k used)
      const int kd = map.dof;
      if (strat == kLimits || strat == kSingular) {
        model::forward_kinematics(robot, q, d);
        model::damped_inverse_local(robot, d, model::Frame::kTool, ctrl.config().damping, j_inv, info);
        // dq/dλ = J# N (N = the operator basis of the last tick)
        Eigen::Matrix<double, kMaxDof, Eigen::Dynamic, 0, kMaxDof, 6> dq_dl = j_inv * out.task.basis;
        JointVec g = JointVec::Zero();
        if (strat == kLimits) {
          g = ctrl.cost().gradient(q);
          if (g.norm() < 1e-9) g = q - 0.5 * (robot.q_min + robot.q_max);  // towards the nearest limits
        } else {
          const double l0 = log_abs_det(robot, q, d);
          for (int j = 0; j < kViperDof; ++j) {
            JointVec qp = q;
            qp[j] += 1e-6;
            g[j] = -(log_abs_det(robot, qp, d) - l0) / 1e-6;  // descend |det J|
          }
        }
        if (dq_dl.cols() == kd) dl.head(kd) = dq_dl.transpose() * g;
      } else {
        for (int i = 0; i < kd; ++i) dl[i] = uni(-1, 1);
      }
      push.setZero();
      const double norm = dl.head(kd).norm();
      if (norm > 1e-12 && std::isfinite(norm)) {
        const double gain = strat == kRandom ? uni(0.5, 3.0) : uni(1.0, 2.0);
        for (int i = 0; i < kd; ++i) {
          const int ax = map.axis[i];
          push[ax] = map.sign[i] * dl[i] / norm * gain * (ax < 3 ? f_max : t_max);
        }
      }
      if (strat == kRandom || strat == kClutch)
        for (int ax = 0; ax < 6; ++ax) push[ax] += uni(-1, 1) * (ax < 3 ? f_max : t_max);
    }
    if (strat == kClutch && k >= next_clutch_toggle) {
      clutch = !clutch;
      next_clutch_toggle = k + static_cast<int>(uni(10, 60));
    } else if (strat != kClutch) {
      clutch = false;
    }
    master.set_clutch(clutch);

    in.q = q;
    in.master = master.state();
    in.base_T_object = object;
    in.object_valid = true;
    if (strat == kNanBurst) {
      if (burst_left <= 0 && u01(rng) < 0.01) burst_left = static_cast<int>(uni(5, 50));
      if (burst_left > 0) {
        --burst_left;
        const double bad = u01(rng) < 0.5 ? kNaN : (u01(rng) < 0.5 ? kInf : -kInf);
        const int which = static_cast<int>(rng() % 3);
        if (which == 0) in.master.x[rng() % 6] = bad;
        if (which == 1) in.master.xd[rng() % 6] = bad;
        if (which == 2) in.base_T_object.translation()[rng() % 3] = bad;
      }
    }
    const control::StepResult r = ctrl.step(in, out);
    hw::SlaveCommand sc;
    sc.qd = out.qd_command;
    slave.step(sc, dt);
    Wrench tau_h = push;
    master.step(out.master_wrench, tau_h, dt);

    bounds.check(out, slave.state().q, tot.v);
    if (control::is_stop(r)) ++tot.stopped_ticks;
    if (out.inverse.damped) ++tot.damped_ticks;
    if (out.cost > 0) ++tot.cue_ticks;
    if (out.force_saturated) ++tot.saturated_ticks;
    if (!control::is_stop(r)) {
      tot.min_sigma_arm = std::min(tot.min_sigma_arm, out.inverse.sigma_min_arm);
      tot.min_sigma_wrist = std::min(tot.min_sigma_wrist, out.inverse.sigma_min_wrist);
    }
    const JointVec& qa = slave.state().q;
    for (int j = 0; j < kViperDof; ++j)
      tot.min_margin_rad = std::min({tot.min_margin_rad, qa[j] - robot.q_min[j], robot.q_max[j] - qa[j]});
    if (out.cues.size() > 0 && out.cues.allFinite()) tot.max_cue_N = std::max(tot.max_cue_N, out.cues.cwiseAbs().maxCoeff());
  }
  tot.slave_clamps += slave.state().joint_limit_clamps - clamps0;
  ++tot.trials;
}

}  // namespace

TEST(Adversarial, OperatorCannotDriveTheArmOutOfBounds) {
  const int trials = env_int("NUDGE_ADVERSARIAL_TRIALS", 60);
  const double seconds = env_double("NUDGE_ADVERSARIAL_SECONDS", 2.5);
  Totals tot;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < trials; ++i) run_trial(0x5eed0000ULL + static_cast<std::uint64_t>(i), seconds, tot);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "adversarial: %llu trials x %.1f s (%llu ticks) in %.1f s wall\n"
      "  joint-limit violations %llu (slave clamps %llu), non-finite %llu, velocity > limit %llu, "
      "acceleration > limit %llu\n"
      "  info: stopped ticks %llu, damped ticks %llu, ticks in the cue band %llu, saturated wrench ticks %llu,\n"
      "        min sigma arm %.2e m, min sigma wrist %.2e, closest joint approach %.2e rad, largest cue %.1f\n",
      static_cast<unsigned long long>(tot.trials), seconds, static_cast<unsigned long long>(tot.v.ticks), wall,
      static_cast<unsigned long long>(tot.v.joint_limit), static_cast<unsigned long long>(tot.slave_clamps),
      static_cast<unsigned long long>(tot.v.non_finite), static_cast<unsigned long long>(tot.v.velocity),
      static_cast<unsigned long long>(tot.v.acceleration), static_cast<unsigned long long>(tot.stopped_ticks),
      static_cast<unsigned long long>(tot.damped_ticks), static_cast<unsigned long long>(tot.cue_ticks),
      static_cast<unsigned long long>(tot.saturated_ticks), tot.min_sigma_arm, tot.min_sigma_wrist,
      tot.min_margin_rad, tot.max_cue_N);
  // The adversary must actually reach the dangerous regions, or the test proves nothing.
  EXPECT_GT(tot.cue_ticks, 0u);
  EXPECT_GT(tot.damped_ticks, 0u);
  EXPECT_GT(tot.stopped_ticks, 0u);
  EXPECT_EQ(tot.v.joint_limit, 0u);
  EXPECT_EQ(tot.slave_clamps, 0u);
  EXPECT_EQ(tot.v.non_finite, 0u);
  EXPECT_EQ(tot.v.velocity, 0u);
  EXPECT_EQ(tot.v.acceleration, 0u);
}
