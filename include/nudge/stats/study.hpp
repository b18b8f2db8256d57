#pragma once
// The analysis of a within-subject study (the paper's Sect. III-D, generalised to any fully
// crossed within-subject design, nudge/stats/design.hpp). Per continuous measure:
// descriptives, Shapiro-Wilk per condition, the n-way repeated-measures ANOVA (each effect
// against its own error term; Mauchly, Greenhouse-Geisser and Huynh-Feldt where an effect has
// more than 1 df), the one-way ANOVA over the conditions, Bonferroni-adjusted paired t-tests
// with mean differences and Cohen's d_z, and the non-parametric counterpart (Friedman,
// Wilcoxon signed-rank, aligned-rank-transform ANOVA). Per ordinal measure (ratings): the
// rank-based tests only. docs/statistics.md documents every field of to_json().
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "nudge/stats/design.hpp"
#include "nudge/stats/hypothesis.hpp"
#include "nudge/stats/input.hpp"

namespace nudge::stats {

// The paper's measures and effects, and its 6 post hoc pairs (indices into kConditions,
// differences first minus second). Any design: effects(design), pairs(k) below.
inline constexpr std::array<std::string_view, 3> kMetrics{"time", "length", "angle"};
inline constexpr std::array<std::string_view, 3> kEffects{"involvement", "coupling",
                                                          "involvement:coupling"};
inline constexpr std::array<std::array<int, 2>, 6> kPairs{
    {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}};

// Every pair (i, j), i < j, of k items in order: (0,1), (0,2), ..., (k-2,k-1).
std::vector<std::array<int, 2>> pairs(int k);

// One effect of a repeated-measures ANOVA. Values that could not be computed (see
// StudyStats::warnings) are NaN.
struct RmAnova {
  std::string name;               // "involvement:coupling"; "condition" for the one-way
  RmEffectResult uncorrected;
  double ges = 0;                 // generalized eta squared (Olejnik & Algina 2003), as afex
  bool has_sphericity = false;    // df1 > 1: Mauchly's test and the corrections apply
  SphericityResult sphericity;
  double gg_df1 = 0, gg_df2 = 0, gg_p = 0;
  double hf_df1 = 0, hf_df2 = 0, hf_p = 0;  // df scaled by min(1, HF epsilon), as car/afex
  bool gg_reported = false;                 // Mauchly p < .05 -> report the GG correction
  double reported_df1() const { return gg_reported ? gg_df1 : uncorrected.df1; }
  double reported_df2() const { return gg_reported ? gg_df2 : uncorrected.df2; }
  double reported_p() const { return gg_reported ? gg_p : uncorrected.p; }
};
using OneWayAnova = RmAnova;

struct PairTest {
  int a = 0, b = 0;  // cell (or level) indices
  PairedTResult test;
  double p_bonf = 0;
};

// Pairwise comparisons of one factor's levels (subject means over the other factors), for
// factors with 3 or more levels; Bonferroni over that factor's pairs.
struct FactorPosthoc {
  int factor = 0;
  std::vector<PairTest> pairs;
};

struct RankPairTest {
  int a = 0, b = 0;
  SignedRankResult test;
  double p_bonf = 0;
};

struct ArtEffect {
  std::string name;
  ArtResult result;
};

// Rank-based tests over the conditions: Friedman, Wilcoxon signed-rank for every pair
// (Bonferroni), and for designs with 2 or more factors the aligned-rank-transform ANOVA.
struct RankTests {
  FriedmanResult friedman;
  std::vector<RankPairTest> posthoc;
  std::vector<ArtEffect> art;
};

struct MeasureStats {
  std::string name;
  MeasureKind kind = MeasureKind::kContinuous;
  bool rating = false;                        // from likert.csv
  std::vector<std::string> subjects;          // the subjects analysed
  bool constant = false;                      // every value equal: no test (a warning says so)
  std::vector<Descriptives> descriptives;     // per condition (cell)
  // Continuous measures only:
  std::vector<ShapiroWilkResult> shapiro;     // per condition
  bool normality_rejected = false;            // some Shapiro-Wilk p < .05
  std::vector<RmAnova> anova;                 // effects(design) order
  RmAnova anova_1way;                         // over the conditions
  std::vector<PairTest> posthoc;              // pairs(cells) order
  std::vector<FactorPosthoc> posthoc_factors;
  // Both kinds (for a continuous measure: its non-parametric counterpart):
  RankTests ranks;
};
using MetricStats = MeasureStats;

struct StudyStats {
  Design design;
  std::vector<MeasureStats> metrics;               // design.measures, then design.ratings
  std::optional<std::vector<int>> preferences;     // counts per condition
  std::vector<std::string> subjects;    // subjects in the trial analyses (complete)
  std::vector<std::string> excluded;    // subjects left out (lacking a condition or a value)
  std::vector<std::string> warnings;    // every data handling or test that could not be done
  const MeasureStats* find(std::string_view name) const;
};

// Throws InputError when fewer than 3 complete subjects remain, or when likert / preferences
// were read against another design than the trials.
StudyStats analyze(const Trials& trials, const std::optional<Likert>& likert = std::nullopt,
                   const std::optional<Preferences>& preferences = std::nullopt);

nlohmann::json to_json(const StudyStats& stats);

// Number style of the text: the paper's (3 decimals, leading zeros, "p < 0.001") or APA 7
// (2 decimals for statistics, 3 for p, no leading zero where a value cannot exceed 1:
// "p = .036", "p < .001", "η²p = .74").
enum class Style { kPaper, kApa };

std::string format_p(double p, Style style = Style::kPaper);    // "p = 0.015" / "p < 0.001"
std::string format_df(double df, Style style = Style::kPaper);  // "9" / "17.360"
std::string format_F(double F, double df1, double df2, double p, Style style = Style::kPaper);
std::string format_F(const RmEffectResult& r, Style style = Style::kPaper);
std::string format_F(const RmAnova& r, Style style = Style::kPaper);  // the reported result
std::string format_chisq(double chisq, double df, double p, Style style = Style::kPaper);
std::string format_t(const PairedTResult& r, Style style = Style::kPaper);  // "t(9) = 3.210, p = 0.011"
// A short multi-line summary of the whole study.
std::string summary_text(const StudyStats& stats, Style style = Style::kPaper);

}  // namespace nudge::stats
