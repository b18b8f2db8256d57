#include <cmath>
#include <random>
#include <string>

#include <boost/math/distributions/non_central_t.hpp>
#include <boost/math/distributions/students_t.hpp>

#include "nudge/stats/study.hpp"
#include "nudge/sweep/power.hpp"

namespace nudge::sweep {

double paired_t_power(double dz, int n, double alpha) {
  const double df = n - 1;
  const double t_crit = boost::math::quantile(boost::math::students_t(df), 1.0 - alpha / 2.0);
  if (dz == 0.0) return alpha;
  const boost::math::non_central_t nct(df, dz * std::sqrt(static_cast<double>(n)));
  return boost::math::cdf(boost::math::complement(nct, t_crit)) + boost::math::cdf(nct, -t_crit);
}

Interval wilson95(long k, long n) {
  if (n <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054, p = static_cast<double>(k) / n, z2n = z * z / n;
  const double centre = (p + z2n / 2) / (1 + z2n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2n / (4.0 * n)) / (1 + z2n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

nlohmann::json synthetic_stats(const std::map<std::string, double>& dz, int subjects, std::uint64_t seed) {
  // Cells in the stats module's order S+PV, S+VV, T+PV, T+VV; orthonormal contrasts.
  constexpr double w[3][4] = {{0.5, 0.5, -0.5, -0.5}, {0.5, -0.5, 0.5, -0.5}, {0.5, -0.5, -0.5, 0.5}};
  const char* metrics[3] = {"time", "length", "angle"};
  const char* effects[3] = {"involvement", "coupling", "interaction"};
  std::mt19937_64 rng(seed ^ 0x5157e7a1c0ffeeULL);
  std::normal_distribution<double> normal(0.0, 1.0);
  stats::Trials trials;
  trials.source = "synthetic";
  trials.design = stats::paper_design();
  // Subject by subject, all three metrics' cells: one stream of normals in a fixed order.
  std::vector<std::array<std::array<double, 4>, 3>> y(subjects);
  for (int i = 0; i < subjects; ++i)
    for (int m = 0; m < 3; ++m) {
      const double u = normal(rng);
      for (int c = 0; c < 4; ++c) {
        double v = 100.0 + u + normal(rng);
        for (int e = 0; e < 3; ++e) {
          const auto it = dz.find(std::string(metrics[m]) + "." + effects[e]);
          if (it != dz.end()) v += it->second * w[e][c];
        }
        y[i][m][c] = v;
      }
    }
  for (int i = 0; i < subjects; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "S%02d", i + 1);
    for (int c = 0; c < 4; ++c) {
      stats::TrialRow r;
      r.subject = id;
      r.condition = c;
      r.repetition = 1;
      r.values = {y[i][0][c], y[i][1][c], y[i][2][c]};  // paper_design()'s measures: time, length, angle
      r.line = 2 + 4 * i + c;
      trials.rows.push_back(r);
    }
  }
  return stats::to_json(stats::analyze(trials));
}

}  // namespace nudge::sweep
