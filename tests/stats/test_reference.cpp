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
                                           "extreme"));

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

}  // namespace
}  // namespace nudge::stats
