// Integration: the statistics module's stats.json (nudge::stats::to_json) renders without a
// warning, and its sentences carry the numbers R computed for the fixture (make_fixture.R).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <unistd.h>

#include "nudge/report/report.hpp"
#include "nudge/stats/study.hpp"

namespace fs = std::filesystem;

TEST(ReportWithStats, RendersTheStatisticsModuleOutput) {
  const fs::path fixture = fs::path(NUDGE_SOURCE_DIR) / "tests/fixtures/report/study";
  const fs::path dir = fs::temp_directory_path() / ("nudge_report_with_stats_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* f : {"trials.csv", "likert.csv", "preferences.csv", "protocol.json"})
    fs::copy_file(fixture / f, dir / f);
  const auto stats = nudge::stats::analyze(nudge::stats::read_trials(dir / "trials.csv"),
                                           nudge::stats::read_likert(dir / "likert.csv"),
                                           nudge::stats::read_preferences(dir / "preferences.csv"));
  std::ofstream(dir / "stats.json") << nudge::stats::to_json(stats).dump(2);

  nudge::report::ReportOptions o;
  o.render_svg = false;
  const auto r = nudge::report::write_report(dir, o);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  std::ifstream in(r.html);
  std::stringstream b;
  b << in.rdbuf();
  const std::string html = std::regex_replace(b.str(), std::regex("&nbsp;"), " ");
  EXPECT_NE(html.find("teleoperation, F(1, 9) = 179.109, p &lt; 0.001)"), std::string::npos);
  EXPECT_NE(html.find("(F(1, 9) = 7.884, p = 0.020)"), std::string::npos);
  EXPECT_NE(html.find("\u03c7\u00b2(3) = 27.516, p &lt; 0.001, Kendall&#39;s W = 0.917"), std::string::npos);
  EXPECT_NE(html.find("7 of 10 subjects chose S+VV"), std::string::npos);
  if (!HasFailure()) fs::remove_all(dir);
}

// Three subjects, four conditions: sphericity cannot be tested (stats.json has null Mauchly,
// GG and HF, as afex gives NA). The page must say so, not print "nan".
TEST(ReportWithStats, TooFewSubjectsForSphericityShowsNoNaN) {
  const fs::path fixture = fs::path(NUDGE_SOURCE_DIR) / "tests/fixtures/stats/three_subjects";
  const fs::path dir = fs::temp_directory_path() / ("nudge_report_three_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* f : {"trials.csv", "likert.csv"}) fs::copy_file(fixture / f, dir / f);
  const auto stats = nudge::stats::analyze(nudge::stats::read_trials(dir / "trials.csv"),
                                           nudge::stats::read_likert(dir / "likert.csv"));
  std::ofstream(dir / "stats.json") << nudge::stats::to_json(stats).dump(2);
  nudge::report::ReportOptions o;
  o.render_svg = false;
  const auto r = nudge::report::write_report(dir, o);
  std::ifstream in(r.html);
  std::stringstream b;
  b << in.rdbuf();
  const std::string html = b.str();
  EXPECT_EQ(html.find("= nan"), std::string::npos);
  EXPECT_EQ(html.find(">nan<"), std::string::npos);
  EXPECT_EQ(html.find("Greenhouse-Geisser (&epsilon;"), std::string::npos);
  EXPECT_NE(html.find("Mauchly&#39;s test: not available"), std::string::npos);
  EXPECT_NE(html.find("(uncorrected)"), std::string::npos);
  if (!HasFailure()) fs::remove_all(dir);
}
