#pragma once
// Reading a study folder for the report: stats.json (written by the statistics module) and the
// raw CSVs (trials.csv, likert.csv, preferences.csv) that give per-subject points and counts.
#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace nudge::report {

/// The four experimental conditions, in the paper's order on the x axis.
inline const std::array<std::string, 4> kConditions = {"S+PV", "S+VV", "T+PV", "T+VV"};

/// The three performance metrics (columns of trials.csv / keys of stats.json "metrics").
inline const std::array<std::string, 3> kMetrics = {"time", "length", "angle"};

struct Descriptive {
  double mean{}, sd{}, ci95_lower{}, ci95_upper{};
  int n{};
};

struct NormalityTest {
  double W{}, p{};
};

struct AnovaEffect {
  double F{}, df1{}, df2{}, p{}, pes{};
};

struct OneWayAnova {
  double F{}, df1{}, df2{}, p{};
  std::optional<NormalityTest> mauchly;  // reuses {W, p}
  std::optional<double> gg_epsilon, gg_df1, gg_df2, gg_p, hf_epsilon, hf_p;
  std::string reported_correction = "none";  // "GG" or "none"
  double reported_F{}, reported_df1{}, reported_df2{}, reported_p{};
};

struct PairwiseTest {
  std::string a, b;
  double statistic{};  // t (paired t test) or V (Wilcoxon signed rank)
  double df_or_z{};    // df (t test) or z (Wilcoxon)
  double p{}, p_bonf{};
};

struct MetricStats {
  std::map<std::string, Descriptive> descriptives;  // by condition
  std::map<std::string, NormalityTest> shapiro;     // by condition
  std::map<std::string, AnovaEffect> anova_2way;    // involvement, coupling, involvement:coupling
  std::optional<OneWayAnova> anova_1way;
  std::vector<PairwiseTest> posthoc;
};

struct FriedmanTest {
  double chisq{}, df{}, p{};
  std::optional<double> kendall_W;
};

struct LikertStats {
  std::map<std::string, Descriptive> descriptives;
  std::optional<FriedmanTest> friedman;
  std::vector<PairwiseTest> posthoc;  // statistic = V, df_or_z = z
};

struct StudyStats {
  std::map<std::string, MetricStats> metrics;  // by metric name (time, length, angle)
  std::optional<LikertStats> likert;
  std::vector<std::string> subjects;           // subjects used in the trial analyses (empty: all)
  std::vector<std::string> likert_subjects;    // subjects used in the rating analysis (empty: all)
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

/// Per-subject means (over repetitions) of `metric` from trials.csv. Rows whose value is empty or
/// not a finite number are skipped and counted in `skipped` (if given). Throws on a missing file
/// or missing columns.
std::vector<SubjectPoint> load_trial_subject_means(const std::filesystem::path& trials_csv,
                                                   const std::string& metric, int* skipped = nullptr);

/// Per-subject Likert ratings (1-9) from likert.csv; out-of-range or non-numeric rows are skipped.
std::vector<SubjectPoint> load_likert(const std::filesystem::path& likert_csv, int* skipped = nullptr);

/// Counts of the `preferred` column of preferences.csv, by condition.
std::map<std::string, int> load_preference_counts(const std::filesystem::path& preferences_csv);

/// Reads a CSV file (RFC 4180, via libcsv) into rows of fields. Throws on unreadable input.
std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& file);

}  // namespace nudge::report
