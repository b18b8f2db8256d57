#include <benchmark/benchmark.h>

#include "nudge/model/inverse.hpp"
#include "nudge/model/robots.hpp"

using namespace nudge;

namespace {

JointVec home_q() {
  JointVec q;
  q << 0.1, -0.6, 2.3, 0.2, 0.9, -0.3;
  return q;
}

void BM_Viper850_ForwardKinematics(benchmark::State& state) {
  const model::Model m = model::viper850();
  model::Data d;
  JointVec q = home_q();
  for (auto _ : state) {
    q[0] += 1e-9;
    model::forward_kinematics(m, q, d);
    benchmark::DoNotOptimize(d.base_T_tool);
  }
}
BENCHMARK(BM_Viper850_ForwardKinematics);

void BM_Viper850_FkAndJacobian(benchmark::State& state) {
  const model::Model m = model::viper850();
  model::Data d;
  Jacobian j;
  JointVec q = home_q();
  for (auto _ : state) {
    q[0] += 1e-9;
    model::forward_kinematics(m, q, d);
    model::jacobian_local(m, d, model::Frame::kTool, j);
    benchmark::DoNotOptimize(j);
  }
}
BENCHMARK(BM_Viper850_FkAndJacobian);

void BM_Viper850_DampedInverse(benchmark::State& state) {
  const model::Model m = model::viper850();
  model::Data d;
  model::forward_kinematics(m, home_q(), d);
  Mat6 j_inv;
  model::InverseInfo info;
  for (auto _ : state) {
    model::damped_inverse_local(m, d, model::Frame::kTool, model::DampingParams{}, j_inv, info);
    benchmark::DoNotOptimize(j_inv);
  }
}
BENCHMARK(BM_Viper850_DampedInverse);

}  // namespace
