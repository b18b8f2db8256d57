// Power: the closed form against R, and the Monte Carlo power of a sweep of synthetic studies
// (known effect sizes, analysed by the stats module) against that closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "nudge/sweep/power.hpp"
#include "nudge/sweep/run.hpp"

namespace fs = std::filesystem;
using namespace nudge::sweep;

TEST(SweepPower, PairedTPowerMatchesR) {
  // R 4.2: power.t.test(n, delta, sd = 1, sig.level, type = "paired", strict = TRUE)$power
  struct Case {
    int n;
    double dz, alpha, r;
  };
  const Case cases[] = {
      {6, 0.5, 0.05, 0.170707079649475},  {6, 0.8, 0.05, 0.356173767158503},  {6, 1.2, 0.05, 0.655043302701256},
      {10, 0.5, 0.05, 0.293175606514385}, {10, 0.8, 0.05, 0.616232763475035}, {10, 1.2, 0.05, 0.920333385589917},
      {16, 0.5, 0.05, 0.464869955635864}, {16, 0.8, 0.05, 0.848421810264014}, {16, 1.2, 0.05, 0.994043387121637},
      {30, 0.5, 0.05, 0.753964715743852}, {30, 0.8, 0.05, 0.988475240089106}, {30, 1.2, 0.05, 0.999994167781974},
      {8, 0.3, 0.01, 0.029016089980172},
  };
  for (const Case& c : cases) {
    EXPECT_NEAR(paired_t_power(c.dz, c.n, c.alpha), c.r, 1e-9 * c.r) << c.n << " " << c.dz;
    EXPECT_NEAR(paired_t_power(-c.dz, c.n, c.alpha), c.r, 1e-9 * c.r);  // two-sided
  }
  EXPECT_DOUBLE_EQ(paired_t_power(0.0, 10, 0.05), 0.05);
}

TEST(SweepPower, WilsonIntervalMatchesR) {
  // R: prop.test(k, n, correct = FALSE)$conf.int
  const Interval a = wilson95(8, 10);
  EXPECT_NEAR(a.lo, 0.490162471536642, 1e-9);
  EXPECT_NEAR(a.hi, 0.943317848545625, 1e-9);
  const Interval b = wilson95(0, 40);
  EXPECT_NEAR(b.lo, 0.0, 1e-12);
  EXPECT_NEAR(b.hi, 0.0876216011972866, 1e-9);
}

// 3 numbers of subjects x 400 synthetic studies, the completion-time involvement effect at
// dz = -0.8 (the paper's direction: shared faster), every other effect 0.
TEST(SweepPower, MonteCarloPowerOfSyntheticStudiesMatchesThePairedTTest) {
  const fs::path d = fs::temp_directory_path() / ("nudge_sweep_test_power_" + std::to_string(::getpid()));
  fs::remove_all(d);
  const int reps = 400;
  const std::string yaml = "kind: synthetic\nsynthetic: {dz: {time.involvement: -0.8}}\nfactors:\n  subjects: [6, 10, 16]\n"
                           "replicates: " + std::to_string(reps) + "\nseed: 2018\n";
  const Spec spec = parse_spec(yaml, "power.yaml", fs::current_path());
  prepare_folder(make_plan(spec), spec, d, false, 0);
  const Folder f = open_folder(d);
  RunOptions o;
  o.jobs = 2;
  run_local(f, o);
  merge(f);
  const Analysis a = analyze_folder(d);
  int checked = 0;
  for (const PowerRow& r : a.power) {
    if (r.effect == "likert.friedman") {
      EXPECT_EQ(r.n, 0);  // a synthetic study has no ratings
      continue;
    }
    ASSERT_EQ(r.n, reps) << r.effect;
    const int n = std::stoi(r.labels[0]);
    const double expected = paired_t_power(r.effect == "time.involvement" ? -0.8 : 0.0, n, 0.05);
    EXPECT_NEAR(r.analytic, expected, 1e-12);
    // Monte Carlo error of a proportion of `reps` studies; 4 standard errors.
    const double se = std::sqrt(expected * (1 - expected) / reps);
    EXPECT_NEAR(r.power, expected, 4 * se) << r.effect << " n=" << n;
    EXPECT_GE(r.ci.hi, r.power);
    EXPECT_LE(r.ci.lo, r.power);
    if (r.effect == "time.involvement") {
      // Nearly every significant study has the sign of the effect.
      EXPECT_GE(r.directional, r.significant - 2);
      // The estimate dz = t/√n has the non-central t's mean and variance (df = n − 1, δ = dz√n):
      // E t = δ √(df/2) Γ((df−1)/2) / Γ(df/2), Var t = df (1 + δ²)/(df − 2) − (E t)².
      const double df = n - 1, delta = -0.8 * std::sqrt(static_cast<double>(n));
      const double mean_t = delta * std::sqrt(df / 2) * std::exp(std::lgamma((df - 1) / 2) - std::lgamma(df / 2));
      const double var_t = df * (1 + delta * delta) / (df - 2) - mean_t * mean_t;
      EXPECT_NEAR(r.mean_es, mean_t / std::sqrt(static_cast<double>(n)), 4 * std::sqrt(var_t / n / reps)) << n;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 15);
  std::ifstream power_csv(d / "power.csv");
  std::string header;
  std::getline(power_csv, header);
  EXPECT_EQ(header.rfind("point,subjects,effect,replicates,significant,power,", 0), 0u) << header;
  fs::remove_all(d);
}
