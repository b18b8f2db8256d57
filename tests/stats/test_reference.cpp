// Whole-study analysis against R (afex/car and stats), datasets from make_fixtures.R.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "nudge/stats/study.hpp"
#include "reference.hpp"

namespace nudge::stats {
namespace {

using testing::compare_json;
using testing::fixtures;
using testing::load_json;

nlohmann::json run(const std::string& name, StudyStats* out = nullptr) {
  const auto dir = fixtures() / name;
  std::optional<Preferences> prefs;
  if (std::filesystem::exists(dir / "preferences.csv")) prefs = read_preferences(dir / "preferences.csv");
  StudyStats s = analyze(read_trials(dir / "trials.csv"), read_likert(dir / "likert.csv"), prefs);
  if (out) *out = s;
  return to_json(s);
}

class AgainstR : public ::testing::TestWithParam<std::string> {};

TEST_P(AgainstR, EveryNumberMatches) {
  const nlohmann::json expected = load_json(fixtures() / GetParam() / "expected.json");
  const nlohmann::json actual = run(GetParam());
  const int compared = compare_json(expected, actual, GetParam());
  // 3 metrics x (4x5 descriptives + 4x2 Shapiro + 3x5 two-way + 5 + 2 + 4 + 4 + 4 one-way +
  // 6x4 post hoc) + likert (4x6 + 5 + 6x5) + n_subjects: make sure the walk saw them all.
  EXPECT_GE(compared, 3 * (20 + 8 + 15 + 19 + 24) + 24 + 5 + 30 + 1);
}

INSTANTIATE_TEST_SUITE_P(Datasets, AgainstR,
                         ::testing::Values("paper_like", "sphericity", "ties_odd", "missing",
                                           "extreme", "three_subjects"));

TEST(AgainstR, SphericityViolationReportsGreenhouseGeisser) {
  const nlohmann::json j = run("sphericity");
  for (const char* m : {"time", "length", "angle"}) {
    const auto& a = j["metrics"][m]["anova_1way"];
    EXPECT_LT(a["mauchly"]["p"].get<double>(), 0.05);
    EXPECT_EQ(a["reported"]["correction"], "GG");
    EXPECT_LT(a["reported"]["df1"].get<double>(), 3.0);
    EXPECT_DOUBLE_EQ(a["reported"]["p"].get<double>(), a["gg"]["p"].get<double>());
  }
  const nlohmann::json paper = run("paper_like");
  const auto& a = paper["metrics"]["time"]["anova_1way"];
  EXPECT_EQ(a["reported"]["correction"], "none");
  EXPECT_EQ(a["reported"]["df1"].get<double>(), 3.0);
}

TEST(AgainstR, MissingDataIsReported) {
  StudyStats s;
  const nlohmann::json j = run("missing", &s);
  EXPECT_EQ(j["n_subjects"], 10);
  EXPECT_THAT(s.excluded, ::testing::ElementsAre("P11"));
  using ::testing::HasSubstr;
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("P11"), HasSubstr("T+VV"),
                                                    HasSubstr("trials.csv"), HasSubstr("excluded"))));
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("P04"), HasSubstr("T+PV"),
                                                    HasSubstr("repetition 2 missing"))));
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("likert.csv"), HasSubstr("P11"))));
  EXPECT_EQ(j["warnings"].size(), s.warnings.size());
}

TEST(AgainstR, CleanDataHasNoWarnings) {
  StudyStats s;
  run("paper_like", &s);
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
}

TEST(AgainstR, TinyPValuesKeepTheirPrecision) {
  const nlohmann::json j = run("extreme");
  const nlohmann::json r = load_json(fixtures() / "extreme" / "expected.json");
  const double p = j["metrics"]["time"]["anova_1way"]["p"].get<double>();
  EXPECT_LT(p, 1e-12);
  EXPECT_GT(p, 0.0);
  EXPECT_NEAR(p / r["metrics"]["time"]["anova_1way"]["p"].get<double>(), 1.0, 1e-6);
}

// 3 subjects, 4 conditions: the one-way ANOVA's 3x3 error matrix has rank 2. R's
// mauchly.test returns noise (W ~ 1e-16, p ~ 0.002) and afex NA epsilons with the uncorrected
// F; nudge must report nulls, the uncorrected test, and say why, not a "GG corrected" result.
TEST(AgainstR, TooFewSubjectsForSphericityReportUncorrected) {
  StudyStats s;
  const nlohmann::json j = run("three_subjects", &s);
  const nlohmann::json r = load_json(fixtures() / "three_subjects" / "expected.json");
  EXPECT_EQ(j["n_subjects"], 3);
  for (const char* m : {"time", "length", "angle"}) {
    const auto& a = j["metrics"][m]["anova_1way"];
    EXPECT_TRUE(a["mauchly"]["W"].is_null()) << m;
    EXPECT_TRUE(a["mauchly"]["p"].is_null()) << m;
    for (const char* c : {"gg", "hf"})
      for (const char* f : {"epsilon", "df1", "df2", "p"}) EXPECT_TRUE(a[c][f].is_null()) << m;
    EXPECT_EQ(a["reported"]["correction"], "none") << m;
    EXPECT_EQ(a["reported"]["df1"].get<double>(), 3.0);
    EXPECT_EQ(a["reported"]["df2"].get<double>(), 6.0);
    EXPECT_TRUE(testing::close(r["metrics"][m]["anova_1way"]["p"].get<double>(),
                               a["reported"]["p"].get<double>()));
    EXPECT_EQ(a["reported"]["text"].get<std::string>().rfind("F(3, 6) = ", 0), 0u);
    using ::testing::HasSubstr;
    EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr(std::string(m) + " one-way"),
                                                      HasSubstr("Mauchly"),
                                                      HasSubstr("with 3 subjects"),
                                                      HasSubstr("rank 2 < 3"))));
    EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr(std::string(m) + " one-way"),
                                                      HasSubstr("uncorrected"))));
    // The two-way effects have 1 df each: defined with 3 subjects and checked against R above.
    EXPECT_TRUE(j["metrics"][m]["anova_2way"]["involvement"]["p"].is_number());
  }
  // No other warnings: nothing else is undefined here (Friedman, Wilcoxon, Shapiro n = 3).
  EXPECT_EQ(s.warnings.size(), 6u) << ::testing::PrintToString(s.warnings);
  EXPECT_TRUE(j["likert"]["friedman"]["p"].is_number());
  EXPECT_THAT(summary_text(s), ::testing::HasSubstr("Mauchly's test not computed"));
}

}  // namespace
}  // namespace nudge::stats
