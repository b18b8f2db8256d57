#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <unistd.h>

#include "nudge/report/study_data.hpp"

namespace fs = std::filesystem;
using namespace nudge::report;

namespace {
const fs::path kStudy = fs::path(NUDGE_SOURCE_DIR) / "tests/fixtures/report/study";

fs::path temp_file(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("nudge_report_data_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}
}  // namespace

TEST(ReportData, CsvQuotingFollowsRfc4180) {
  const auto rows = read_csv(temp_file("q.csv", "a,b,c\r\n1,\"x, y\",\"say \"\"hi\"\"\"\n\n2,,3\n"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1][1], "x, y");
  EXPECT_EQ(rows[1][2], "say \"hi\"");
  EXPECT_EQ(rows[2][1], "");
  EXPECT_THROW(read_csv(temp_file("bad.csv", "a,b\n1,\"unterminated\n")), std::runtime_error);
  EXPECT_THROW(read_csv("/nonexistent/trials.csv"), std::runtime_error);
}

// Subject means from trials.csv must reproduce the descriptives that R computed for stats.json
// (tests/fixtures/report/make_fixture.R): an independent computation of the same numbers.
TEST(ReportData, SubjectMeansReproduceRDescriptives) {
  const StudyStats stats = load_stats(kStudy / "stats.json");
  for (const auto& metric : kMetrics) {
    int skipped = -1;
    const auto points = load_trial_subject_means(kStudy / "trials.csv", metric, &skipped);
    EXPECT_EQ(skipped, 0);
    EXPECT_EQ(points.size(), 40u);
    for (const auto& cond : kConditions) {
      double sum = 0, sq = 0;
      int n = 0;
      for (const auto& p : points)
        if (p.condition == cond) sum += p.value, sq += p.value * p.value, ++n;
      const auto& d = stats.metrics.at(metric).descriptives.at(cond);
      ASSERT_EQ(n, d.n);
      const double mean = sum / n;
      EXPECT_NEAR(mean, d.mean, 1e-9 * std::max(1.0, d.mean)) << metric << " " << cond;
      EXPECT_NEAR(std::sqrt((sq - n * mean * mean) / (n - 1)), d.sd, 1e-9 * std::max(1.0, d.sd));
    }
  }
  const auto likert = load_likert(kStudy / "likert.csv");
  EXPECT_EQ(likert.size(), 40u);
  const auto prefs = load_preference_counts(kStudy / "preferences.csv");
  const std::map<std::string, int> expected{{"S+PV", 3}, {"S+VV", 7}};
  EXPECT_EQ(prefs, expected);
  EXPECT_EQ(stats.preferences.at("S+VV"), 7);
  EXPECT_EQ(stats.preferences.at("T+PV"), 0);
}

TEST(ReportData, BadRowsAreSkippedAndCounted) {
  const auto f = temp_file("t.csv", "subject,condition,repetition,time,length,angle,success\n"
                                    "1,S+PV,1,10,1,1,1\n1,S+PV,2,20,nan,1,1\n1,S+PV,3,,1,1,0\n1,S+PV,4,abc,1,1,0\n");
  int skipped = 0;
  const auto pts = load_trial_subject_means(f, "time", &skipped);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_DOUBLE_EQ(pts[0].value, 15.0);
  EXPECT_EQ(skipped, 2);
  load_trial_subject_means(f, "length", &skipped);
  EXPECT_EQ(skipped, 1);
  EXPECT_THROW(load_trial_subject_means(f, "clamps"), std::runtime_error);
}

TEST(ReportData, StatsJsonErrorsNameTheJsonPath) {
  const auto bad_type = temp_file("s1.json", R"({"metrics": {"time": {"descriptives": {"S+PV":
      {"mean": "fast", "sd": 1, "ci95_lower": 0, "ci95_upper": 2, "n": 10}}}}})");
  try {
    load_stats(bad_type);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.time.descriptives.S+PV.mean: expected a number"), std::string::npos)
        << e.what();
  }
  const auto missing = temp_file("s2.json", R"({"metrics": {"time": {"descriptives": {"S+PV": {"mean": 1}}}}})");
  EXPECT_THROW(load_stats(missing), std::runtime_error);
  EXPECT_THROW(load_stats(temp_file("s3.json", "{\"metrics\": ")), std::runtime_error);
  // null = a statistic that could not be computed.
  const auto with_null = temp_file("s4.json", R"({"metrics": {"time": {"descriptives": {"S+PV":
      {"mean": 1, "sd": null, "ci95_lower": 0, "ci95_upper": 2, "n": 1}}}}})");
  EXPECT_TRUE(std::isnan(load_stats(with_null).metrics.at("time").descriptives.at("S+PV").sd));
}
