// Whole-study analysis against R (afex/car and stats), datasets from make_fixtures.R.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>

#include "nudge/stats/study.hpp"
#include "reference.hpp"

namespace nudge::stats {
namespace {

using testing::compare_json;
using testing::fixtures;
using testing::load_json;

// A dataset as `nudge analyze DIR` reads it: design.yaml when present, else the design the
// condition labels imply.
nlohmann::json run(const std::string& name, StudyStats* out = nullptr) {
  const auto dir = fixtures() / name;
  std::optional<Design> design;
  if (std::filesystem::exists(dir / "design.yaml")) design = load_design(dir / "design.yaml");
  const Trials trials = read_trials(dir / "trials.csv", design);
  std::optional<Preferences> prefs;
  if (std::filesystem::exists(dir / "preferences.csv"))
    prefs = read_preferences(dir / "preferences.csv", trials.design);
  StudyStats s = analyze(trials, read_likert(dir / "likert.csv", trials.design), prefs);
  if (out) *out = s;
  return to_json(s);
}

class AgainstR : public ::testing::TestWithParam<std::string> {};

TEST_P(AgainstR, EveryNumberMatches) {
  const nlohmann::json expected = load_json(fixtures() / GetParam() / "expected.json");
  const nlohmann::json actual = run(GetParam());
  double max_rel = 0;
  const int compared = compare_json(expected, actual, GetParam(), &max_rel);
  // The smallest dataset (the paper's 2x2) holds per continuous metric 4x8 descriptives, 4x2
  // Shapiro-Wilk, 3x8 + 20 ANOVA values, 6x11 post hoc, 5 + 6x8 + 3x5 non-parametric; make
  // sure the walk saw them all.
  EXPECT_GE(compared, 3 * (32 + 8 + 24 + 20 + 66 + 5 + 48 + 15)) << GetParam();
  std::printf("%s: %d values compared with R, largest relative deviation %.2g\n", GetParam().c_str(), compared,
              max_rel);
}

INSTANTIATE_TEST_SUITE_P(Datasets, AgainstR,
                         ::testing::Values("paper_like", "sphericity", "ties_odd", "missing",
                                           "extreme", "three_subjects", "one_factor5", "three_by_two",
                                           "two_by_two_by_two", "three_by_three"));

// One factor of 5 levels named only by the data: factor `condition`, levels L1..L5 (the
// expected design is compared above); every effect with 4 df has its sphericity test.
TEST(AgainstR, OneFactorDesignFromTheData) {
  StudyStats s;
  const nlohmann::json j = run("one_factor5", &s);
  EXPECT_EQ(s.design.origin, "data");
  ASSERT_EQ(s.design.factors.size(), 1u);
  EXPECT_EQ(j["metrics"]["time"]["anova"]["condition"]["df1"], 4);
  EXPECT_TRUE(j["metrics"]["time"]["anova"]["condition"]["mauchly"]["p"].is_number());
  EXPECT_FALSE(j["metrics"]["time"]["nonparametric"].contains("art")) << "ART is for factorial designs";
  EXPECT_EQ(j["metrics"]["time"]["posthoc"].size(), 10u);
}

// The 3 x 2 design file: trials named by factor columns, an ordinal trial measure, two rating
// items; the colour given for one condition, the default pairs for the others.
TEST(AgainstR, ThreeByTwoFromADesignFile) {
  StudyStats s;
  const nlohmann::json j = run("three_by_two", &s);
  EXPECT_EQ(s.design.cells.size(), 6u);
  EXPECT_EQ(s.design.cells[5].label, "auto+VV");
  EXPECT_EQ(s.design.cells[5].colour, "#222222");
  EXPECT_EQ(s.design.cells[0].colour, "#2166ac");
  EXPECT_EQ(j["metrics"]["difficulty"]["kind"], "ordinal");
  EXPECT_FALSE(j["metrics"]["difficulty"].contains("anova"));
  EXPECT_TRUE(j["metrics"]["difficulty"]["art"]["autonomy:coupling"]["F"].is_number());
  EXPECT_EQ(j["metrics"]["trust"]["source"], "ratings");
  EXPECT_EQ(j["metrics"]["time"]["posthoc_factors"]["autonomy"].size(), 3u);
  EXPECT_FALSE(j.contains("likert")) << "no rating named likert";
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
}

// Bad data with an explicit treatment, each reported: a missing repetition and an NA value
// (mean of the rest), an all-NA cell and a missing condition (listwise deletion).
TEST(AgainstR, ListwiseDeletionAndNaAreReported) {
  StudyStats s;
  const nlohmann::json j = run("three_by_three", &s);
  EXPECT_EQ(j["n_subjects"], 10);
  EXPECT_THAT(s.excluded, ::testing::UnorderedElementsAre("P09", "P12"));
  using ::testing::HasSubstr;
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("P12"), HasSubstr("no trials in B3+C1"),
                                                    HasSubstr("excluded from all trial analyses"))));
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("P09"), HasSubstr("no value (NA) of length in B1+C2"),
                                                    HasSubstr("excluded"))));
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("P07"), HasSubstr("time is NA in repetition 1"),
                                                    HasSubstr("mean of the remaining 1"))));
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("P05"), HasSubstr("B2+C3"),
                                                    HasSubstr("repetition 2 missing"))));
  EXPECT_EQ(j["metrics"]["time"]["anova"]["B:C"]["df1"], 4);
}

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
    EXPECT_TRUE(j["metrics"][m]["anova"]["involvement"]["p"].is_number());
  }
  // No other warnings: nothing else is undefined here (Friedman, Wilcoxon, Shapiro n = 3).
  EXPECT_EQ(s.warnings.size(), 6u) << ::testing::PrintToString(s.warnings);
  EXPECT_TRUE(j["likert"]["friedman"]["p"].is_number());
  EXPECT_THAT(summary_text(s), ::testing::HasSubstr("Mauchly's test not computed"));
}

}  // namespace
}  // namespace nudge::stats
