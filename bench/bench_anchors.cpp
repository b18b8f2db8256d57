// Anchors: the same shared-control tick (FK + tool Jacobian + inverse + eq. 4 law + cues +
// coupling + guard) with its kinematics and inverse taken from Orocos KDL
// (ChainFkSolverPos_recursive, ChainJntToJacSolver, a 6x6 LU inverse) and from ViSP
// (vpViper850 get_fMe/get_eJe, vpMatrix pseudo-inverse or LU inverse), next to nudge's own
// (model::forward_kinematics + model::damped_inverse_local). Everything after the inverse
// (task, coupling, speed caps, CommandGuard, cost gradient, cues, master wrench) is the same
// nudge code in all variants, so the ratios measure what the kinematics layer costs.
// BM_SharedControlTick/* (bench_control.cpp) is the real Controller::step for reference.
//
// Each reference backend is checked against nudge at setup (same pose and inverse at the
// benchmark's configuration) and the benchmark is skipped with an error if they differ.
// bench/anchors.sh runs these and prints medians and ratios.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>

#include "nudge/control/command_guard.hpp"
#include "nudge/control/condition.hpp"
#include "nudge/control/cost.hpp"
#include "nudge/model/inverse.hpp"
#include "nudge/model/robots.hpp"

#if defined(NUDGE_BENCH_ANCHOR_KDL)
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#endif
#if defined(NUDGE_BENCH_ANCHOR_VISP)
#include "anchors_visp.hpp"
#endif

using namespace nudge;
using namespace nudge::control;

namespace {

constexpr double kToolZ = 0.16;  // flange -> tool, as bench_control.cpp

model::Model anchor_viper() {
  Pose tool = Pose::Identity();
  tool.translate(Vec3(0, 0, kToolZ));
  return model::viper850(tool);
}

JointVec anchor_q() {
  JointVec q = JointVec::Zero();
  q << 0.2, -1.2, 2.6, 0.3, 1.9, -0.4, 0.0;  // as BM_SharedControlTick: wrist in the cue band
  return q;
}

// Everything of Controller::step after the kinematics, written out over a given
// base_T_tool and inverse (same order and the same nudge functions as controller.cpp).
struct LawAfterKinematics {
  ControlSettings s = default_control_settings();
  ApproachAxisTask task{s.approach};
  AxisMap map = s.shared_map;
  CouplingParams cp = s.shared_pv;
  JointLimitCost cost;
  CommandGuard guard;
  ControlInput in;
  TaskOutput task_out;
  DirVec lambda, cues;
  Wrench tau = Wrench::Zero();
  JointVec qd = JointVec::Zero();

  explicit LawAfterKinematics(const model::Model& m) {
    cost = JointLimitCost{m.q_min, m.q_max, s.common.cost};
    GuardLimits lim{m.q_min, m.q_max, m.qd_max * s.common.velocity_scale, m.qdd_max, s.common.dt_s};
    guard = CommandGuard(lim);
    in.q = anchor_q();
    in.base_T_object.translation() << 0.6, 0.1, 0.0;
    in.master.x << 0.03, 0.01, -0.02, 0.1, 0.0, 0.0;
    in.master.xd << 0.05, 0.0, 0.01, 0.0, 0.0, 0.0;
    lambda.setZero(map.dof);
    cues.setZero(map.dof);
  }

  void run(const Pose& base_T_tool, const JointInverse& j_inv) noexcept {
    TaskInput ti;
    ti.base_T_tool = base_T_tool;
    ti.base_T_object = in.base_T_object;
    task.evaluate(ti, task_out);
    operator_commands(cp, map, in.master, lambda);
    Twist u = task_out.primary + task_out.basis * lambda;
    const double v = u.head<3>().norm(), w = u.tail<3>().norm();
    const double scale = std::max({1.0, v / s.common.max_tool_speed_m_s, w / s.common.max_tool_rate_rad_s});
    u /= scale;
    const JointVec request = j_inv * u;
    guard.filter(in.q, request, qd);
    const Vec6 y = j_inv.transpose() * cost.gradient(in.q);
    cues.noalias() = -(task_out.basis.transpose() * y);
    bool sat = false;
    master_feedback(cp, map, in.master, cues, tau, sat);
    benchmark::DoNotOptimize(cost.value(in.q));
  }
};

void nudge_kinematics(const model::Model& m, const JointVec& q, model::Data& d, JointInverse& j_inv) {
  model::InverseInfo info;
  model::forward_kinematics(m, q, d);
  model::damped_inverse_local(m, d, model::Frame::kTool, model::DampingParams{}, j_inv, info);
}

void BM_AnchorTick_nudge(benchmark::State& state) {
  const model::Model m = anchor_viper();
  LawAfterKinematics law(m);
  model::Data d;
  JointInverse j_inv;
  for (auto _ : state) {
    law.in.q[0] += 1e-9;
    nudge_kinematics(m, law.in.q, d, j_inv);
    law.run(d.base_T_tool, j_inv);
    benchmark::DoNotOptimize(law.qd);
  }
}
BENCHMARK(BM_AnchorTick_nudge);

void BM_AnchorKinematics_nudge(benchmark::State& state) {  // FK + local tool Jacobian
  const model::Model m = anchor_viper();
  model::Data d;
  Jacobian j;
  JointVec q = anchor_q();
  for (auto _ : state) {
    q[0] += 1e-9;
    model::forward_kinematics(m, q, d);
    model::jacobian_local(m, d, model::Frame::kTool, j);
    benchmark::DoNotOptimize(j);
  }
}
BENCHMARK(BM_AnchorKinematics_nudge);

#if defined(NUDGE_BENCH_ANCHOR_KDL)
// The Viper S850 as a KDL chain from the same standard DH table as model::viper850, then
// the flange (Tz 0.1816) and the tool (Tz 0.16) as one fixed segment.
KDL::Chain kdl_viper() {
  const double pi = 3.14159265358979323846;
  const double dh[6][4] = {{0.075, 0.335, -pi / 2, 0.0}, {0.365, 0.0, 0.0, 0.0}, {0.090, 0.0, -pi / 2, -pi},
                           {0.0, 0.405, pi / 2, 0.0},    {0.0, 0.0, -pi / 2, 0.0}, {0.0, 0.0, 0.0, -pi}};
  KDL::Chain c;
  for (const auto& r : dh)
    // The θ offset goes into the constant DH frame: Rz(q)·Rz(θ₀)·... = Rz(q + θ₀)·...
    // (KDL's Joint offset parameter has the opposite sign convention).
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(r[0], r[2], r[1], r[3])));
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), KDL::Frame(KDL::Vector(0, 0, 0.1816 + kToolZ))));
  return c;
}

struct KdlKinematics {
  KDL::Chain chain = kdl_viper();
  KDL::ChainFkSolverPos_recursive fk{chain};
  KDL::ChainJntToJacSolver jac{chain};
  KDL::JntArray q{6};
  KDL::Frame f;
  KDL::Jacobian j{6};

  // base_T_tool and the inverse of the tool Jacobian in the tool frame (6x6 LU).
  void run(const JointVec& qv, Pose& base_T_tool, JointInverse& j_inv) {
    for (int i = 0; i < 6; ++i) q(i) = qv[i];
    fk.JntToCart(q, f);
    jac.JntToJac(q, j);
    Mat3 r;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) r(a, b) = f.M(a, b);
    base_T_tool.linear() = r;
    base_T_tool.translation() << f.p.x(), f.p.y(), f.p.z();
    Mat6 jl;
    const Eigen::Matrix<double, 6, 6> jb = j.data;
    jl.topRows<3>().noalias() = r.transpose() * jb.topRows<3>();
    jl.bottomRows<3>().noalias() = r.transpose() * jb.bottomRows<3>();
    j_inv.setZero();
    j_inv.topRows<6>() = jl.partialPivLu().inverse();
  }
};

bool kdl_matches_nudge(benchmark::State& state) {
  const model::Model m = anchor_viper();
  model::Data d;
  JointInverse ji_n, ji_k;
  nudge_kinematics(m, anchor_q(), d, ji_n);
  KdlKinematics k;
  Pose t;
  k.run(anchor_q(), t, ji_k);
  const double dp = (t.matrix() - d.base_T_tool.matrix()).norm(), dj = (ji_k - ji_n).norm() / ji_n.norm();
  if (dp > 1e-9 || dj > 1e-6) {
    std::fprintf(stderr, "KDL vs nudge: pose %g inverse %g\n", dp, dj);
    state.SkipWithError("KDL chain differs from model::viper850 (pose or inverse)");
    return false;
  }
  return true;
}

void BM_AnchorTick_KDL(benchmark::State& state) {
  if (!kdl_matches_nudge(state)) return;
  const model::Model m = anchor_viper();
  LawAfterKinematics law(m);
  KdlKinematics k;
  Pose t = Pose::Identity();
  JointInverse j_inv;
  for (auto _ : state) {
    law.in.q[0] += 1e-9;
    k.run(law.in.q, t, j_inv);
    law.run(t, j_inv);
    benchmark::DoNotOptimize(law.qd);
  }
}
BENCHMARK(BM_AnchorTick_KDL);

void BM_AnchorKinematics_KDL(benchmark::State& state) {
  KdlKinematics k;
  JointVec q = anchor_q();
  for (auto _ : state) {
    q[0] += 1e-9;
    for (int i = 0; i < 6; ++i) k.q(i) = q[i];
    k.fk.JntToCart(k.q, k.f);
    k.jac.JntToJac(k.q, k.j);
    benchmark::DoNotOptimize(k.j.data);
  }
}
BENCHMARK(BM_AnchorKinematics_KDL);
#endif

#if defined(NUDGE_BENCH_ANCHOR_VISP)
void visp_run(const JointVec& q, bool pinv, Pose& t, JointInverse& j_inv) {
  Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m;
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> ji;
  nudge_bench::visp_tool_kinematics(q.data(), kToolZ, pinv, m.data(), ji.data());
  t.matrix() = m;
  j_inv.setZero();
  j_inv.topRows<6>() = ji;
}

bool visp_matches_nudge(benchmark::State& state, bool pinv) {
  const model::Model m = anchor_viper();
  model::Data d;
  JointInverse ji_n, ji_v;
  nudge_kinematics(m, anchor_q(), d, ji_n);
  Pose t;
  visp_run(anchor_q(), pinv, t, ji_v);
  const double dp = (t.matrix() - d.base_T_tool.matrix()).norm(), dj = (ji_v - ji_n).norm() / ji_n.norm();
  if (dp > 1e-6 || dj > 1e-6) {
    state.SkipWithError("ViSP vpViper850 differs from model::viper850 (pose or inverse)");
    return false;
  }
  return true;
}

void BM_AnchorTick_ViSP(benchmark::State& state, bool pinv) {
  if (!visp_matches_nudge(state, pinv)) return;
  const model::Model m = anchor_viper();
  LawAfterKinematics law(m);
  Pose t = Pose::Identity();
  JointInverse j_inv;
  for (auto _ : state) {
    law.in.q[0] += 1e-9;
    visp_run(law.in.q, pinv, t, j_inv);
    law.run(t, j_inv);
    benchmark::DoNotOptimize(law.qd);
  }
}
BENCHMARK_CAPTURE(BM_AnchorTick_ViSP, pinv, true);
BENCHMARK_CAPTURE(BM_AnchorTick_ViSP, lu, false);

void BM_AnchorKinematics_ViSP(benchmark::State& state) {
  JointVec q = anchor_q();
  double fMe[16], eJe[36];
  for (auto _ : state) {
    q[0] += 1e-9;
    nudge_bench::visp_fk_jacobian(q.data(), fMe, eJe);
    benchmark::DoNotOptimize(eJe);
  }
}
BENCHMARK(BM_AnchorKinematics_ViSP);
#endif

}  // namespace
