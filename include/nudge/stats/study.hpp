#pragma once
// The paper's analysis (Sect. III-D) of a 2x2 within-subject study: per metric descriptives,
// Shapiro-Wilk, two-way and one-way repeated-measures ANOVA with sphericity corrections,
// Bonferroni-adjusted paired t-tests; Friedman and Wilcoxon tests of the Likert ratings.
// docs/statistics.md documents every field of to_json().
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nudge/stats/hypothesis.hpp"
#include "nudge/stats/input.hpp"

namespace nudge::stats {

inline constexpr std::array<std::string_view, 3> kMetrics{"time", "length", "angle"};
inline constexpr std::array<std::string_view, 3> kEffects{"involvement", "coupling",
                                                          "involvement:coupling"};
// The 6 post-hoc pairs (indices into kConditions), differences first minus second.
inline constexpr std::array<std::array<int, 2>, 6> kPairs{
    {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}};

// Values that could not be computed (see StudyStats::warnings) are NaN.
struct OneWayAnova {
  RmEffectResult uncorrected;
  SphericityResult sphericity;
  double gg_df1 = 0, gg_df2 = 0, gg_p = 0;
  double hf_df1 = 0, hf_df2 = 0, hf_p = 0;  // df scaled by min(1, HF epsilon), as car/afex
  bool gg_reported = false;                 // Mauchly p < .05 -> report the GG correction
  double reported_df1() const { return gg_reported ? gg_df1 : uncorrected.df1; }
  double reported_df2() const { return gg_reported ? gg_df2 : uncorrected.df2; }
  double reported_p() const { return gg_reported ? gg_p : uncorrected.p; }
};

struct PairTest {
  int a = 0, b = 0;  // condition indices
  PairedTResult test;
  double p_bonf = 0;
};

struct MetricStats {
  std::array<Descriptives, 4> descriptives;
  std::array<ShapiroWilkResult, 4> shapiro;
  std::array<RmEffectResult, 3> anova_2way;  // kEffects order
  OneWayAnova anova_1way;
  std::array<PairTest, 6> posthoc;           // kPairs order
};

struct RankPairTest {
  int a = 0, b = 0;
  SignedRankResult test;
  double p_bonf = 0;
};

struct LikertStats {
  std::array<Descriptives, 4> descriptives;
  std::array<double, 4> median{};
  FriedmanResult friedman;
  std::array<RankPairTest, 6> posthoc;
  std::vector<std::string> subjects;  // complete subjects used
};

struct StudyStats {
  std::array<MetricStats, 3> metrics;   // kMetrics order
  std::optional<LikertStats> likert;
  std::optional<std::array<int, 4>> preferences;  // counts per condition
  std::vector<std::string> subjects;    // subjects used in the trial analyses (complete)
  std::vector<std::string> excluded;    // subjects left out (lacking a condition)
  std::vector<std::string> warnings;    // every data handling or test that could not be done
};

// Throws InputError when too few complete subjects remain (fewer than 3).
StudyStats analyze(const Trials& trials, const std::optional<Likert>& likert = std::nullopt,
                   const std::optional<Preferences>& preferences = std::nullopt);

nlohmann::json to_json(const StudyStats& stats);

// Paper-style text: 3 decimals; df printed as integers when whole; "p < 0.001" below 0.001.
std::string format_p(double p);                  // "p = 0.015" / "p < 0.001"
std::string format_df(double df);                // "9" / "17.360"
std::string format_F(double F, double df1, double df2, double p);  // "F(1, 9) = 25.852, p = 0.001"
std::string format_F(const RmEffectResult& r);
std::string format_F(const OneWayAnova& r);      // the reported (GG-corrected or not) result
std::string format_chisq(double chisq, double df, double p);       // "χ²(3) = 26.753, p < 0.001"
std::string format_t(const PairedTResult& r);    // "t(9) = 3.210, p = 0.011"
// A short multi-line summary of the whole study in the paper's style.
std::string summary_text(const StudyStats& stats);

}  // namespace nudge::stats
