// Cost of the study analysis (not real-time code; run once per study).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "nudge/stats/study.hpp"

namespace {

namespace st = nudge::stats;
const std::filesystem::path kFixture =
    std::filesystem::path(NUDGE_SOURCE_DIR) / "tests" / "fixtures" / "stats" / "paper_like";

// Reading the three CSV files of a 10-subject study (120 trials) and the whole analysis.
void BM_StatsReadAndAnalyze(benchmark::State& state) {
  for (auto _ : state) {
    const st::StudyStats s = st::analyze(st::read_trials(kFixture / "trials.csv"),
                                         st::read_likert(kFixture / "likert.csv"),
                                         st::read_preferences(kFixture / "preferences.csv"));
    benchmark::DoNotOptimize(st::to_json(s).dump());
  }
}
BENCHMARK(BM_StatsReadAndAnalyze)->Unit(benchmark::kMicrosecond);

// The analysis alone, data already in memory.
void BM_StatsAnalyze(benchmark::State& state) {
  const st::Trials t = st::read_trials(kFixture / "trials.csv");
  const st::Likert l = st::read_likert(kFixture / "likert.csv");
  for (auto _ : state) benchmark::DoNotOptimize(st::analyze(t, l));
}
BENCHMARK(BM_StatsAnalyze)->Unit(benchmark::kMicrosecond);

// A 3 x 3 design (9 cells, 10 complete subjects, 3 measures + ratings): the n-way ANOVA with
// sphericity for every effect, 36 post hoc pairs per measure, ART over 3 effects.
void BM_StatsAnalyze3x3(benchmark::State& state) {
  const auto dir = kFixture.parent_path() / "three_by_three";
  const st::Design d = st::load_design(dir / "design.yaml");
  const st::Trials t = st::read_trials(dir / "trials.csv", d);
  const st::Likert l = st::read_likert(dir / "likert.csv", d);
  for (auto _ : state) benchmark::DoNotOptimize(st::analyze(t, l));
}
BENCHMARK(BM_StatsAnalyze3x3)->Unit(benchmark::kMicrosecond);

void BM_ShapiroWilk(benchmark::State& state) {
  std::mt19937 rng(1);
  std::normal_distribution<double> normal;
  std::vector<double> x(static_cast<size_t>(state.range(0)));
  for (auto& v : x) v = normal(rng);
  for (auto _ : state) benchmark::DoNotOptimize(st::shapiro_wilk(x));
}
BENCHMARK(BM_ShapiroWilk)->Arg(10)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace
