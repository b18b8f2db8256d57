// Sweep throughput (docs/performance.md, section "sweep"):
//   BM_SweepStudy80          one point of a sweep: the paper's study (10 subjects x 4 conditions
//                            x 2 repetitions = 80 trials, kinematic slave, no logs) run in memory
//                            on one thread (study::run_study, in_memory) and made into its
//                            studies.csv row: the per-core unit of every sweep (studies/s)
//   BM_SweepSyntheticStudy   the same for a synthetic study (10 subjects): the sweep's own cost
//                            per study without trials (analysis, row)
#include <benchmark/benchmark.h>

#include <filesystem>

#include "nudge/study/runner.hpp"
#include "nudge/sweep/power.hpp"
#include "nudge/sweep/spec.hpp"
#include "nudge/sweep/table.hpp"

namespace {

using namespace nudge;

void BM_SweepStudy80(benchmark::State& state) {
  const sweep::SweepPlan plan = sweep::make_plan(
      sweep::parse_spec("study: {subjects: 10, repetitions: 2}\nreplicates: 1000\n", "bench", "."));
  long s = 0;
  for (auto _ : state) {
    study::StudyOptions o;
    o.subjects = 10;
    o.repetitions = 2;
    o.seed = plan.seed_of(s);
    o.threads = 1;
    o.in_memory = true;
    o.report = false;
    const study::StudySummary sum = study::run_study(o);
    const std::string row = sweep::row_line(plan, s, sum.stats_json, sum.trials_csv);
    benchmark::DoNotOptimize(row.data());
    ++s;
  }
  state.SetItemsProcessed(s);
  state.counters["trials_per_study"] = 80;
}
// The study runs on a worker thread of its own: count the CPU time of every thread.
BENCHMARK(BM_SweepStudy80)->Unit(benchmark::kMillisecond)->Iterations(6)->MeasureProcessCPUTime();

void BM_SweepSyntheticStudy(benchmark::State& state) {
  const sweep::SweepPlan plan = sweep::make_plan(
      sweep::parse_spec("kind: synthetic\nstudy: {subjects: 10}\nreplicates: 100000\n", "bench", "."));
  long s = 0;
  for (auto _ : state) {
    const nlohmann::json st = sweep::synthetic_stats({{"time.involvement", 0.8}}, 10, plan.seed_of(s % 100000));
    const std::string row = sweep::row_line(plan, s % 100000, st, "");
    benchmark::DoNotOptimize(row.data());
    ++s;
  }
  state.SetItemsProcessed(s);
}
BENCHMARK(BM_SweepSyntheticStudy)->Unit(benchmark::kMicrosecond);

}  // namespace
