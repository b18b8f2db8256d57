// `nudge analyze` end to end: the files it writes and its exit codes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "reference.hpp"

namespace {

namespace fs = std::filesystem;
using nudge::stats::testing::fixtures;
using nudge::stats::testing::load_json;

struct Result {
  int code;
  std::string output;
};

Result run(const std::string& args) {
  const fs::path log = fs::temp_directory_path() / ("nudge_analyze_" + std::to_string(::getpid()) + ".log");
  const std::string cmd = std::string(NUDGE_EXE) + " analyze " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(log);
  return {WEXITSTATUS(status), ss.str()};
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("nudge_stats_cli_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(AnalyzeCli, StudyFolderWritesStatsJsonMatchingR) {
  const fs::path d = scratch("paper_like");
  for (const char* f : {"trials.csv", "likert.csv", "preferences.csv"})
    fs::copy_file(fixtures() / "paper_like" / f, d / f);
  const Result r = run(d.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr("one-way ANOVA: F(3, 27) = "));
  EXPECT_THAT(r.output, ::testing::HasSubstr("Friedman χ²(3) = "));
  const auto j = load_json(d / "stats.json");
  nudge::stats::testing::compare_json(load_json(fixtures() / "paper_like" / "expected.json"), j, "cli");
}

TEST(AnalyzeCli, ExplicitFilesLikertOptional) {
  const fs::path d = scratch("explicit");
  const Result r = run("--trials " + (fixtures() / "sphericity" / "trials.csv").string() + " --json " +
                       (d / "out.json").string() + " -q");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = load_json(d / "out.json");
  EXPECT_FALSE(j.contains("likert"));
  EXPECT_EQ(j["metrics"]["length"]["anova_1way"]["reported"]["correction"], "GG");
}

// A folder with design.yaml: the design file is read, the numbers are R's; --style apa.
TEST(AnalyzeCli, DesignFileInTheFolderAndApaSummary) {
  const fs::path d = scratch("three_by_two");
  for (const char* f : {"trials.csv", "likert.csv", "design.yaml"})
    fs::copy_file(fixtures() / "three_by_two" / f, d / f);
  const Result r = run(d.string() + " --style apa");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr("design: autonomy x coupling"));
  EXPECT_THAT(r.output, ::testing::HasSubstr("two-way ANOVA: autonomy F(2, 18) = "));
  EXPECT_THAT(r.output, ::testing::HasSubstr("p < .001"));
  EXPECT_THAT(r.output, ::testing::Not(::testing::HasSubstr("p < 0.001")));
  nudge::stats::testing::compare_json(load_json(fixtures() / "three_by_two" / "expected.json"),
                                      load_json(d / "stats.json"), "cli");
  // --design elsewhere; a bad design file is an error naming it and the key.
  std::ofstream(d / "bad.yaml") << "factors:\n  - {name: autonomy, levels: [manual]}\n";
  const Result bad = run(d.string() + " --design " + (d / "bad.yaml").string());
  EXPECT_NE(bad.code, 0);
  EXPECT_THAT(bad.output, ::testing::HasSubstr("bad.yaml"));
  EXPECT_THAT(bad.output, ::testing::HasSubstr("at least 2 levels"));
  // Without likert.csv the ratings are skipped with a warning, not an error.
  fs::remove(d / "likert.csv");
  const Result no_likert = run(d.string() + " -q");
  EXPECT_EQ(no_likert.code, 0) << no_likert.output;
  EXPECT_THAT(load_json(d / "stats.json")["warnings"].dump(), ::testing::HasSubstr("ratings were not analysed"));
}

TEST(AnalyzeCli, BadInputFailsWithFileAndLine) {
  const fs::path d = scratch("bad");
  fs::copy_file(fixtures() / "paper_like" / "likert.csv", d / "likert.csv");
  std::ofstream(d / "trials.csv") << "subject,condition,repetition,time,length,angle\n"
                                     "P01,S+PV,1,12.5,0.4,0.3\nP01,S+PV,2,oops,0.4,0.3\n";
  const Result r = run(d.string());
  EXPECT_NE(r.code, 0);
  EXPECT_THAT(r.output, ::testing::HasSubstr("trials.csv:3: 'time' is not a number"));
  EXPECT_FALSE(fs::exists(d / "stats.json"));
}

}  // namespace
