#pragma once
// How a simulated subject answers the 9-point effectiveness question after each condition
// and names a preferred condition at the end (documented in docs/study.md).
//
// People rate a condition by what they experienced in it, relative to the other conditions
// they tried: how long the task took them (performance) and how much deliberate effort it
// demanded (workload: corrective submovements, clutch presses, failed grasps, time spent
// being pushed by cues). The rating is
//   r_c = 5 + b − w_t·z(log T_c) − w_e·z(E_c) + ε,   rounded and clipped to 1..9,
// where z(·) standardises across the subject's own four conditions (relative judgement),
// b is the subject's response bias and ε the response noise (both seeded per subject).
#include <array>
#include <cstdint>
#include <vector>

#include "nudge/sim/trial.hpp"

namespace nudge::study {

struct RatingModel {
  double weight_time = 1.4;    // w_t: rating points per SD of log completion time
  double weight_effort = 1.0;  // w_e: rating points per SD of effort
  double bias_sd = 0.6;        // SD of the subject's response bias b
  double noise_sd = 0.5;       // SD of the response noise ε
  // Effort E per trial = submovements + k_clutch·clutches + k_retry·(grasp attempts − 1)
  //                      + k_cue·(s inside the cue band).
  double k_clutch = 0.5, k_retry = 3.0, k_cue = 0.5;
};

struct ConditionExperience {
  double mean_log_time = 0.0;
  double mean_effort = 0.0;
  int trials = 0;
};

double trial_effort(const RatingModel& m, const sim::TrialResult& r);

// ratings[c] in 1..9 for the 4 paper conditions (kPaperConditions order); preferred = the
// best-rated condition (ties broken by the shorter mean time).
struct Answers {
  std::array<int, 4> ratings{};
  int preferred = 0;
};
Answers answer_questionnaire(const RatingModel& m, const std::array<ConditionExperience, 4>& exp,
                             std::uint64_t subject_seed);

}  // namespace nudge::study
