// Whole simulated trials (virtual subject + master + controller + kinematic slave).
// Counters: sim_s = simulated seconds per trial, x_realtime = simulated / wall time.
//   BM_Trial_<cond>        no time-series log (the study's use)
//   BM_Trial_<cond>_Log    with the 1 kHz log buffered in memory (no file I/O)
//   BM_Study80             the paper's 80 trials (10 drawn subjects x 4 conditions x 2), no log
#include <benchmark/benchmark.h>

#include "nudge/sim/kinematic_slave.hpp"
#include "nudge/sim/trial.hpp"

namespace {

using namespace nudge;

void run(benchmark::State& state, int cond_index, bool with_log) {
  sim::TrialConfig cfg = sim::default_trial_config();
  cfg.trial.log_enabled = with_log;
  sim::KinematicSlave slave(cfg.scene);
  sim::TrialLog log;
  const control::Condition cond = control::kPaperConditions[static_cast<std::size_t>(cond_index)];
  const sim::Subject subj = sim::default_subject();
  double sim_s = 0.0;
  std::int64_t n = 0;
  for (auto _ : state) {
    const sim::TrialResult r = sim::run_trial(cfg, cond, subj, slave, with_log ? &log : nullptr, 1);
    benchmark::DoNotOptimize(r.completion_time_s);
    sim_s += r.sim_time_s;
    ++n;
  }
  state.counters["sim_s"] = sim_s / static_cast<double>(n);
  state.counters["x_realtime"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
}

void BM_Trial_S_PV(benchmark::State& s) { run(s, 0, false); }
void BM_Trial_S_VV(benchmark::State& s) { run(s, 1, false); }
void BM_Trial_T_PV(benchmark::State& s) { run(s, 2, false); }
void BM_Trial_T_VV(benchmark::State& s) { run(s, 3, false); }
void BM_Trial_S_VV_Log(benchmark::State& s) { run(s, 1, true); }
void BM_Trial_T_VV_Log(benchmark::State& s) { run(s, 3, true); }
BENCHMARK(BM_Trial_S_PV)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Trial_S_VV)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Trial_T_PV)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Trial_T_VV)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Trial_S_VV_Log)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Trial_T_VV_Log)->Unit(benchmark::kMillisecond);

void BM_Study80(benchmark::State& state) {
  sim::TrialConfig cfg = sim::default_trial_config();
  cfg.trial.log_enabled = false;
  sim::KinematicSlave slave(cfg.scene);
  double sim_s = 0.0;
  for (auto _ : state) {
    for (std::uint64_t subj = 1; subj <= 10; ++subj) {
      const sim::Subject s = sim::draw_subject(cfg.population, subj);
      for (const auto& c : control::kPaperConditions)
        for (std::uint64_t rep = 0; rep < 2; ++rep) sim_s += sim::run_trial(cfg, c, s, slave, nullptr, rep).sim_time_s;
    }
  }
  state.counters["x_realtime"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Study80)->Unit(benchmark::kMillisecond)->Iterations(2);

// One closed-loop tick's parts, for the profile: the controller alone.
void BM_SimControllerTick(benchmark::State& state) {
  const sim::TrialConfig cfg = sim::default_trial_config();
  const model::Model robot = sim::scene_robot(cfg.scene);
  control::Controller ctl = control::make_controller(robot, cfg.control, control::kPaperConditions[0]);
  control::ControlInput in;
  in.q = cfg.scene.q_home;
  in.base_T_object = sim::object_rest_pose(cfg.scene);
  in.master.x[0] = 0.02;
  control::ControlOutput out;
  for (auto _ : state) {
    ctl.step(in, out);
    benchmark::DoNotOptimize(out.qd_command);
  }
}
BENCHMARK(BM_SimControllerTick);

}  // namespace
