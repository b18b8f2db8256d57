#pragma once
// Reading a study folder for the report: stats.json (written by the statistics module) and the
// raw CSVs (trials.csv, likert.csv, preferences.csv) that give per-subject points and counts.
// stats.json of any design (nudge-stats/2, with its "design") and of the paper's 2x2 in the
// earlier format (nudge-stats/1: no design, "anova_2way", "likert") are both read.
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace nudge::report {

/// The four experimental conditions of the paper, in its order on the x axis.
inline const std::array<std::string, 4> kConditions = {"S+PV", "S+VV", "T+PV", "T+VV"};

/// The paper's three performance metrics (columns of trials.csv / keys of stats.json "metrics").
inline const std::array<std::string, 3> kMetrics = {"time", "length", "angle"};

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- the design (stats.json "design"; the paper's when absent)

struct LevelInfo {
  std::string name, label;
};
struct FactorInfo {
  std::string name, label;
  std::vector<LevelInfo> levels;
};
struct ConditionInfo {
  std::string label;
  std::vector<std::string> levels;  // one level name per factor
  std::string colour;
};
struct MeasureInfo {
  std::string name, label, phrase, unit;
  std::string kind = "continuous";  // or "ordinal"
  std::string better = "none";      // "lower", "higher"
  std::string source = "trials";    // or "ratings" (likert.csv)
  std::optional<double> min, max;
};
struct DesignInfo {
  std::string name, origin = "paper", separator = "+", conditions_noun = "feedback conditions";
  std::vector<FactorInfo> factors;
  std::vector<ConditionInfo> conditions;  // every combination of levels, last factor fastest
  std::vector<MeasureInfo> measures;      // trial measures, then ratings

  bool is_paper() const { return origin == "paper"; }
  std::vector<std::string> labels() const;
  /// Effects of the factorial ANOVA as the statistics module orders them (main effects, then
  /// two-way interactions, ...), named by factor names joined with ':'.
  std::vector<std::string> effects() const;
  const MeasureInfo* measure(const std::string& name) const;
  const FactorInfo* factor(const std::string& name) const;
  /// The condition's colour; grey for a label the design does not know.
  std::string colour(const std::string& label) const;
};

/// The paper's 2x2 (the statistics module's paper_design()).
const DesignInfo& paper_design_info();

// ---- results

struct Descriptive {
  double mean{}, sd{}, ci95_lower{}, ci95_upper{};
  int n{};
  double median = kNaN, q1 = kNaN, q3 = kNaN;
};

struct NormalityTest {
  double W{}, p{};
};

/// One effect of a repeated-measures ANOVA (factorial effects and the one-way over the
/// conditions). Sphericity fields are present when the effect has more than 1 df.
struct AnovaEffect {
  double F{}, df1{}, df2{}, p{}, pes{};
  double ges = kNaN;
  std::optional<NormalityTest> mauchly;  // reuses {W, p}
  std::optional<double> gg_epsilon, gg_df1, gg_df2, gg_p, hf_epsilon, hf_df1, hf_df2, hf_p;
  std::string reported_correction = "none";  // "GG" or "none"
  double reported_F{}, reported_df1{}, reported_df2{}, reported_p{};
};
using OneWayAnova = AnovaEffect;

struct PairwiseTest {
  std::string a, b;
  double statistic{};  // t (paired t test) or V (Wilcoxon signed rank)
  double df_or_z{};    // df (t test) or z (Wilcoxon)
  double p{}, p_bonf{};
  // paired t: mean difference a - b with its 95% CI, Cohen's d_z with its 95% CI
  double mean_diff = kNaN, ci95_lower = kNaN, ci95_upper = kNaN, d_z = kNaN, d_z_lower = kNaN, d_z_upper = kNaN;
  // Wilcoxon: effect size r = z / sqrt(N), whether the p is exact
  double r = kNaN;
  std::optional<bool> exact;
};

struct FriedmanTest {
  double chisq{}, df{}, p{};
  std::optional<double> kendall_W;
  int n = 0;
};

struct ArtEffect {
  double F{}, df1{}, df2{}, p{}, pes = kNaN;
};

/// Rank-based tests over the conditions: Friedman, Wilcoxon signed-rank pairs (Bonferroni) and
/// the aligned-rank-transform ANOVA (factorial designs).
struct RankTests {
  std::optional<FriedmanTest> friedman;
  std::vector<PairwiseTest> posthoc;  // statistic = V, df_or_z = z
  std::map<std::string, ArtEffect> art;
};

struct MetricStats {
  std::string kind = "continuous";                  // "ordinal": only descriptives and ranks
  std::map<std::string, Descriptive> descriptives;  // by condition
  std::map<std::string, NormalityTest> shapiro;     // by condition
  std::map<std::string, AnovaEffect> anova;         // factorial effects by name
  std::optional<OneWayAnova> anova_1way;
  std::vector<PairwiseTest> posthoc;                // paired t tests
  std::map<std::string, std::vector<PairwiseTest>> posthoc_factors;  // levels of 3+-level factors
  RankTests ranks;   // ordinal: the analysis; continuous: the non-parametric counterpart
  std::vector<std::string> subjects;  // ratings: the subjects analysed (empty: stats.json "subjects")
  bool constant = false;
};

struct StudyStats {
  DesignInfo design;
  std::map<std::string, MetricStats> metrics;  // by measure name (ratings included: "likert")
  std::vector<std::string> subjects;           // subjects used in the trial analyses (empty: all)
  std::vector<std::string> excluded_subjects;
  std::map<std::string, std::string> units;    // optional "units" of stats.json
  std::map<std::string, int> preferences;      // condition -> count
  int n_subjects = 0;
  std::vector<std::string> warnings;
};

/// Parses stats.json. Throws std::runtime_error naming the file and the JSON path of the
/// problem on a malformed file. JSON null stands for NaN (a statistic that could not be computed).
StudyStats load_stats(const std::filesystem::path& stats_json);

/// One point of a panel: the mean of one subject in one condition.
struct SubjectPoint {
  std::string subject, condition;
  double value{};
};

/// Per-subject means (over repetitions) of `metric` from trials.csv. The condition is the
/// `condition` column, or, without one, the design's factor columns. Rows whose value is
/// empty or not a finite number are skipped and counted in `skipped` (if given); NA (a missing
/// value the statistics module reports itself) is skipped without counting. Throws on a
/// missing file or missing columns.
std::vector<SubjectPoint> load_trial_subject_means(const std::filesystem::path& trials_csv,
                                                   const std::string& metric, int* skipped = nullptr,
                                                   const DesignInfo& design = paper_design_info());

/// Per-subject ratings of `item` (default: likert, 1-9) from likert.csv; out-of-range or
/// non-numeric rows are skipped (and counted), NA is skipped.
std::vector<SubjectPoint> load_likert(const std::filesystem::path& likert_csv, int* skipped = nullptr,
                                      const std::string& item = "likert", double min = 1, double max = 9,
                                      const DesignInfo& design = paper_design_info());

/// Counts of the `preferred` column of preferences.csv, by condition.
std::map<std::string, int> load_preference_counts(const std::filesystem::path& preferences_csv);

/// Reads a CSV file (RFC 4180, via libcsv) into rows of fields. Throws on unreadable input.
std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& file);

}  // namespace nudge::report
