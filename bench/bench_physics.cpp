// MuJoCo slave: cost of one 1 ms physics tick (slave.step(cmd, 1e-3)) while the arm holds
// the block lifted off the table (the most contacts), while it moves free with the block
// resting on the table, and the table-proximity cost gradient.
//   nudge_benchmarks --benchmark_filter='Mujoco|TableCost'
#if defined(NUDGE_HAVE_PHYSICS)
#include <benchmark/benchmark.h>

#include <cmath>
#include <stdexcept>

#include "nudge/math/lie.hpp"
#include "nudge/model/robots.hpp"
#include "nudge/physics/mujoco_slave.hpp"
#include "nudge/physics/table_cost.hpp"
#include "nudge/sim/scene.hpp"
#include "nudge/slaves/physics_scene.hpp"

namespace {

using namespace nudge;

// The benchmark executable links every module, so the sim module's scene helpers are here.
using sim::object_rest_pose;
using sim::scene_robot;

// Top grasp pose at TCP height z, solved by Newton from q (in place).
void ik_top_grasp(const model::Model& m, const Pose& obj, double z, JointVec& q) {
  Mat3 r;
  r.col(2) = Vec3(0, 0, -1);
  r.col(0) = obj.linear().col(1);
  r.col(1) = r.col(2).cross(r.col(0));
  Vec3 p = obj.translation();
  p.z() = z;
  const Pose goal = make_pose(r, p);
  model::Data d;
  Jacobian j;
  for (int it = 0; it < 200; ++it) {
    model::forward_kinematics(m, q, d);
    Vec6 e;
    e.head<3>() = goal.translation() - d.base_T_tool.translation();
    e.tail<3>() = log_so3(goal.linear() * d.base_T_tool.linear().transpose());
    if (e.norm() < 1e-10) return;
    model::jacobian_base(m, d, model::Frame::kTool, j);
    Vec6 dq = j.leftCols<6>().partialPivLu().solve(e);  // the 6-joint Viper
    if (dq.norm() > 0.2) dq *= 0.2 / dq.norm();
    q.head<6>() += dq;
  }
  throw std::runtime_error("bench_physics: IK did not converge");
}

void move(physics::MujocoSlave& slave, const JointVec& goal, double seconds, bool close) {
  const JointVec start = slave.state().q;
  const int n = static_cast<int>(std::lround(seconds / 1e-3));
  for (int k = 1; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    const JointVec q_des = start + s * s * (3 - 2 * s) * (goal - start);
    hw::SlaveCommand cmd;
    cmd.qd = 6.0 * s * (1 - s) / seconds * (goal - start) + 5.0 * (q_des - slave.state().q);
    cmd.close_gripper = close;
    slave.step(cmd, 1e-3);
  }
}

void BM_Mujoco_Step(benchmark::State& state) {
  const sim::Scene s{};
  const model::Model m = scene_robot(s);
  physics::MujocoSlave slave(m, slaves::physics_options(s));
  const Pose obj = object_rest_pose(s);
  slave.reset(s.q_home, obj);
  JointVec q_pre = s.q_home, q_grasp, q_lift;
  ik_top_grasp(m, obj, 0.108, q_pre);
  q_grasp = q_pre;
  ik_top_grasp(m, obj, 0.008, q_grasp);
  q_lift = q_grasp;
  ik_top_grasp(m, obj, 0.108, q_lift);
  move(slave, q_pre, 1.5, false);
  move(slave, q_grasp, 1.0, false);
  move(slave, q_grasp, 0.5, true);
  move(slave, q_lift, 1.0, true);
  if (!slave.state().object_grasped) state.SkipWithError("the block is not held");
  hw::SlaveCommand cmd;
  cmd.close_gripper = true;
  double t = 0.0;
  for (auto _ : state) {
    // Slow wrist sway keeps the held block dynamic.
    cmd.qd[5] = 0.2 * std::sin(t);
    t += 1e-3;
    benchmark::DoNotOptimize(slave.step(cmd, 1e-3));
  }
  state.counters["contacts"] = slave.contacts().contacts;
  state.counters["held"] = slave.state().object_grasped ? 1 : 0;
}
BENCHMARK(BM_Mujoco_Step)->Unit(benchmark::kMicrosecond);

void BM_Mujoco_Step_FreeArm(benchmark::State& state) {
  const sim::Scene s{};
  physics::MujocoSlave slave(scene_robot(s), slaves::physics_options(s));
  slave.reset(s.q_home, object_rest_pose(s));
  hw::SlaveCommand cmd;
  double t = 0.0;
  for (auto _ : state) {
    cmd.qd.setConstant(0.2 * std::sin(t));
    t += 1e-3;
    benchmark::DoNotOptimize(slave.step(cmd, 1e-3));
  }
  state.counters["contacts"] = slave.contacts().contacts;
}
BENCHMARK(BM_Mujoco_Step_FreeArm)->Unit(benchmark::kMicrosecond);

void BM_TableCost_Gradient(benchmark::State& state) {
  const sim::Scene s{};
  const model::Model m = scene_robot(s);
  const physics::PhysicsOptions o = slaves::physics_options(s);
  const physics::TableCost cost(m, o.scene, o.gripper);
  JointVec q = s.q_home;
  ik_top_grasp(m, object_rest_pose(s), 0.01, q);  // tips 1 cm above the table: cost active
  for (auto _ : state) benchmark::DoNotOptimize(cost.gradient(q));
}
BENCHMARK(BM_TableCost_Gradient)->Unit(benchmark::kMicrosecond);

}  // namespace
#endif
