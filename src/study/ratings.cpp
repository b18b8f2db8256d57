#include "nudge/study/ratings.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace nudge::study {

double trial_effort(const RatingModel& m, const sim::TrialResult& r) {
  return r.submovements + m.k_clutch * r.clutch_count + m.k_retry * std::max(0, r.grasp_attempts - 1) +
         m.k_cue * r.cue_active_time_s;
}

Answers answer_questionnaire(const RatingModel& m, const std::array<ConditionExperience, 4>& exp,
                             std::uint64_t subject_seed) {
  // z-scores across the subject's own conditions: ratings are relative judgements.
  auto zscores = [](const std::array<double, 4>& v) {
    double mean = 0.0;
    for (double x : v) mean += x / 4.0;
    double var = 0.0;
    for (double x : v) var += (x - mean) * (x - mean) / 3.0;
    const double sd = std::sqrt(var);
    std::array<double, 4> z{};
    for (int i = 0; i < 4; ++i) z[i] = sd > 1e-12 ? (v[i] - mean) / sd : 0.0;
    return z;
  };
  std::array<double, 4> t{}, e{};
  for (int i = 0; i < 4; ++i) {
    t[i] = exp[i].mean_log_time;
    e[i] = exp[i].mean_effort;
  }
  const auto zt = zscores(t), ze = zscores(e);
  std::mt19937_64 rng(subject_seed ^ 0x5EED0F11CEull);
  std::normal_distribution<double> bias(0.0, m.bias_sd), noise(0.0, m.noise_sd);
  const double b = bias(rng);
  Answers a;
  std::array<double, 4> raw{};
  for (int i = 0; i < 4; ++i) {
    raw[i] = 5.0 + b - m.weight_time * zt[i] - m.weight_effort * ze[i] + noise(rng);
    a.ratings[i] = static_cast<int>(std::clamp(std::lround(raw[i]), 1l, 9l));
  }
  a.preferred = 0;
  for (int i = 1; i < 4; ++i) {
    const bool better = raw[i] > raw[a.preferred] ||
                        (raw[i] == raw[a.preferred] && exp[i].mean_log_time < exp[a.preferred].mean_log_time);
    if (better) a.preferred = i;
  }
  return a;
}

}  // namespace nudge::study
