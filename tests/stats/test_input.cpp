// Every kind of bad input gives an InputError naming file and line (or a reported handling).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "nudge/stats/study.hpp"
#include "reference.hpp"

namespace nudge::stats {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

const char* kHeader = "subject,condition,repetition,time,length,angle\n";

// A complete, valid trials file for 3 subjects x 4 conditions x 2 repetitions.
std::string valid_trials(const std::string& header = kHeader, const std::string& extra = "") {
  std::string s = header;
  int k = 0;
  for (const char* subj : {"A", "B", "C"})
    for (auto cond : kConditions)
      for (int rep = 1; rep <= 2; ++rep, ++k)
        s += std::string(subj) + "," + std::string(cond) + "," + std::to_string(rep) + "," +
             std::to_string(10 + (k * 7) % 5) + "," + std::to_string(1 + (k * 3) % 4) + "," +
             std::to_string(2 + (k * 5) % 3) + extra + "\n";
  return s;
}

// The InputError message of `run`, or "no error".
template <typename F>
std::string error_of(F&& run) {
  try {
    run();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string trials_error(const std::string& text) {
  return error_of([&] {
    std::istringstream in(text);
    read_trials(in, "trials.csv");
  });
}

std::string likert_error(const std::string& text) {
  return error_of([&] {
    std::istringstream in(text), tin(valid_trials());
    analyze(read_trials(tin, "trials.csv"), read_likert(in, "likert.csv"));
  });
}

// Replaces the n-th data line (1-based, after the header) of a file.
std::string with_line(std::string text, int data_line, const std::string& replacement) {
  size_t pos = text.find('\n') + 1;
  for (int i = 1; i < data_line; ++i) pos = text.find('\n', pos) + 1;
  const size_t end = text.find('\n', pos);
  return text.replace(pos, end - pos, replacement);
}

TEST(TrialsInput, ValidFileAndExtraColumnsAreAccepted) {
  std::istringstream a(valid_trials());
  EXPECT_EQ(read_trials(a, "t").rows.size(), 24u);
  std::istringstream b(valid_trials("subject,condition,repetition,time,length,angle,success,clutches\n",
                                    ",1,3"));
  const Trials t = read_trials(b, "t");
  ASSERT_EQ(t.rows.size(), 24u);
  EXPECT_EQ(t.rows[0].line, 2);
  EXPECT_EQ(t.rows[0].subject, "A");
}

TEST(TrialsInput, CrLfQuotesBlankLinesAndBom) {
  std::string s = "\xEF\xBB\xBF" + valid_trials();
  std::string crlf;
  for (char c : s) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  crlf += "\r\n\r\n";
  std::istringstream in(crlf);
  EXPECT_EQ(read_trials(in, "t").rows.size(), 24u);
  std::istringstream q(with_line(valid_trials(), 1, "\"A\",\"S+PV\",1,10,1,2"));
  EXPECT_EQ(read_trials(q, "t").rows.size(), 24u);
}

TEST(TrialsInput, BadCellsNameFileLineAndColumn) {
  const std::string v = valid_trials();
  EXPECT_THAT(trials_error(with_line(v, 3, "A,S+PV,3,abc,1,2")),
              AllOf(HasSubstr("trials.csv:4:"), HasSubstr("'time'"), HasSubstr("not a number")));
  EXPECT_THAT(trials_error(with_line(v, 3, "A,S+PV,3,10,,2")),
              AllOf(HasSubstr("trials.csv:4:"), HasSubstr("missing value for 'length'")));
  EXPECT_THAT(trials_error(with_line(v, 5, "A,S+XX,1,10,1,2")),
              AllOf(HasSubstr("trials.csv:6:"), HasSubstr("not a known condition"), HasSubstr("--design")));
  EXPECT_THAT(trials_error(with_line(v, 2, "A,S+PV,3,nan,1,2")),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr("finite")));
  EXPECT_THAT(trials_error(with_line(v, 2, "A,S+PV,3,10,inf,2")),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr("finite")));
  EXPECT_THAT(trials_error(with_line(v, 2, "A,S+PV,3,10,1,1e999")),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr("'angle'")));
  EXPECT_THAT(trials_error(with_line(v, 2, "A,S+PV,3,-1,1,2")),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr(">= 0")));
  EXPECT_THAT(trials_error(with_line(v, 2, "A,S+PV,1.5,10,1,2")),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr("'repetition'"), HasSubstr("integer")));
  EXPECT_THAT(trials_error(with_line(v, 2, "A,S+PV,0,10,1,2")),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr("'repetition'")));
  EXPECT_THAT(trials_error(with_line(v, 2, "A,S+PV,10,1,2")),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr("expected 6 fields")));
  EXPECT_THAT(trials_error(with_line(v, 2, "A,S+PV,3,10,1,2,7")),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr("expected 6 fields")));
  EXPECT_THAT(trials_error(with_line(v, 2, "A,S+PV,99999999999999999999,10,1,2")),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr("'repetition' must be in")));
  EXPECT_THAT(trials_error(with_line(v, 2, std::string("A\x01,S+PV,3,10,1,2"))),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr("control character")));
  EXPECT_THAT(trials_error(with_line(v, 2, "A,S+PV,3," + std::string(400, '9') + ",1,2")),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr("out of range"), HasSubstr("...")));
  EXPECT_THAT(trials_error(with_line(v, 2, ",S+PV,3,10,1,2")),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr("'subject'")));
}

// A quote left open reports the line where its field began, not the end of the file, and a
// record whose quoted field spans lines is reported at the line it starts on.
TEST(TrialsInput, UnterminatedQuoteNamesTheLineItOpened) {
  const std::string v = valid_trials();  // 24 data rows: the file ends on line 25
  EXPECT_THAT(trials_error(with_line(v, 2, "A,S+PV,2,\"10,1,2")),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr("opened on line 3 is never closed")));
  EXPECT_THAT(trials_error(with_line(v, 2, "\"A,S+PV,2,10,1,2")),
              Not(HasSubstr("trials.csv:25:")));
  // Closed again on line 6 by a stray quote: libcsv fails there; the message names both.
  EXPECT_THAT(trials_error(with_line(with_line(v, 2, "A,S+PV,2,\"10,1,2"), 5, "A,S\"x,1,1,1,1")),
              AllOf(HasSubstr("trials.csv:6:"), HasSubstr("opened on line 3")));
  // Properly closed on the next line: one record, starting on line 3.
  const std::string two_lines = with_line(v, 2, "\"A\nB\",S+PV,2,10,1,2");
  EXPECT_THAT(trials_error(two_lines), HasSubstr("trials.csv:3:"));
  // Doubled quotes inside a quoted field do not open or close anything.
  EXPECT_THAT(trials_error(with_line(v, 2, "\"A\"\"B\",S+PV,2,10,1,x")),
              AllOf(HasSubstr("trials.csv:3:"), Not(HasSubstr("malformed CSV"))));
}

TEST(TrialsInput, MalformedCsvAndHeader) {
  const std::string v = valid_trials();
  EXPECT_THAT(trials_error(with_line(v, 4, "A,\"S+PV,3,10,1,2")),
              AllOf(HasSubstr("trials.csv:5:"), HasSubstr("malformed CSV"),
                    HasSubstr("quoted field opened on line 5 is never closed")));
  EXPECT_THAT(trials_error(with_line(v, 4, "A,S+\"PV\",3,10,1,2")),
              AllOf(HasSubstr("trials.csv:5:"), HasSubstr("malformed CSV")));
  EXPECT_THAT(trials_error(""), HasSubstr("trials.csv:1: empty file"));
  EXPECT_THAT(trials_error(kHeader), HasSubstr("trials.csv:2: no data rows"));
  EXPECT_THAT(trials_error("subject,condition,repetition,time,length\nA,S+PV,1,2,3\n"),
              AllOf(HasSubstr("trials.csv:1:"), HasSubstr("missing column 'angle'")));
  EXPECT_THAT(trials_error("subject,condition,repetition,time,time,length,angle\n"),
              AllOf(HasSubstr("trials.csv:1:"), HasSubstr("duplicate column 'time'")));
}

TEST(TrialsInput, DuplicateRowsNameBothLines) {
  const std::string v = valid_trials();
  EXPECT_THAT(trials_error(with_line(v, 2, "A,S+PV,1,10,1,2")),
              AllOf(HasSubstr("trials.csv:3:"), HasSubstr("duplicate trial"), HasSubstr("line 2")));
}

TEST(TrialsInput, MissingFileNamesThePath) {
  EXPECT_THAT(error_of([] { read_trials("/nonexistent/trials.csv"); }),
              HasSubstr("/nonexistent/trials.csv: cannot open"));
}

TEST(TrialsAnalysis, SubjectLackingAConditionIsExcludedWithWarning) {
  std::string v = valid_trials();
  v += "D,S+PV,1,10,1,2\nD,S+VV,1,11,2,3\n";
  std::istringstream in(v);
  const StudyStats s = analyze(read_trials(in, "trials.csv"));
  EXPECT_EQ(s.subjects.size(), 3u);
  ASSERT_EQ(s.excluded.size(), 1u);
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("subject D"), HasSubstr("T+PV, T+VV"),
                                                    HasSubstr("excluded"))));
  EXPECT_EQ(to_json(s)["warnings"].size(), s.warnings.size());
}

TEST(TrialsAnalysis, TooFewCompleteSubjectsIsAnError) {
  std::istringstream in(std::string(kHeader) + "A,S+PV,1,10,1,2\nA,S+VV,1,10,1,2\n"
                        "A,T+PV,1,10,1,2\nA,T+VV,1,10,1,2\nB,S+PV,1,10,1,2\n");
  const Trials t = read_trials(in, "trials.csv");
  EXPECT_THAT(error_of([&] { analyze(t); }), HasSubstr("trials.csv: fewer than 3 subjects"));
}

TEST(TrialsAnalysis, ConstantMeasureGivesNullAndOneWarning) {
  // All subjects identical in every cell: nothing to test; the tests report null, not junk,
  // and one warning per measure says why.
  std::string v = kHeader;
  for (const char* subj : {"A", "B", "C"})
    for (auto cond : kConditions) v += std::string(subj) + "," + std::string(cond) + ",1,5,1,1\n";
  std::istringstream in(v);
  const StudyStats s = analyze(read_trials(in, "trials.csv"));
  const nlohmann::json j = to_json(s);
  EXPECT_TRUE(j["metrics"]["time"]["anova_1way"]["F"].is_null());
  EXPECT_TRUE(j["metrics"]["time"]["anova"]["involvement"]["p"].is_null());
  EXPECT_TRUE(j["metrics"]["time"]["shapiro"]["S+PV"]["W"].is_null());
  EXPECT_TRUE(j["metrics"]["time"]["posthoc"][0]["p_bonf"].is_null());
  EXPECT_TRUE(j["metrics"]["time"]["nonparametric"]["friedman"]["p"].is_null());
  EXPECT_EQ(j["metrics"]["time"]["descriptives"]["S+PV"]["mean"], 5.0);
  EXPECT_EQ(j["metrics"]["time"]["constant"], true);
  ASSERT_EQ(s.warnings.size(), 3u) << ::testing::PrintToString(s.warnings);
  EXPECT_THAT(s.warnings[0], AllOf(HasSubstr("time"), HasSubstr("constant"), HasSubstr("no test computed")));
  EXPECT_EQ(j.dump().find("nan"), std::string::npos);
}

TEST(TrialsAnalysis, UndefinedTestsGiveNullAndWarning) {
  // Constant within each condition but not overall: Shapiro-Wilk is undefined per condition
  // and the ANOVA has no error variance: null and a warning each.
  std::string v = kHeader;
  for (const char* subj : {"A", "B", "C"}) {
    int c = 0;
    for (auto cond : kConditions) v += std::string(subj) + "," + std::string(cond) + ",1," + std::to_string(5 + c++) + ",1,1\n";
  }
  std::istringstream in(v);
  const StudyStats s = analyze(read_trials(in, "trials.csv"));
  const nlohmann::json j = to_json(s);
  EXPECT_TRUE(j["metrics"]["time"]["anova_1way"]["F"].is_null());
  EXPECT_TRUE(j["metrics"]["time"]["shapiro"]["S+PV"]["W"].is_null());
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("time S+PV Shapiro-Wilk"), HasSubstr("not computed"))));
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("time one-way ANOVA"), HasSubstr("not computed"))));
  EXPECT_EQ(j.dump().find("nan"), std::string::npos);
}

const char* kLikertHeader = "subject,condition,likert\n";
std::string valid_likert() {
  std::string s = kLikertHeader;
  int k = 0;
  for (const char* subj : {"A", "B", "C"})
    for (auto cond : kConditions) s += std::string(subj) + "," + std::string(cond) + "," +
                                       std::to_string(1 + (k++ * 5) % 9) + "\n";
  return s;
}

TEST(LikertInput, BadRatings) {
  const std::string v = valid_likert();
  EXPECT_EQ(likert_error(v), "no error");
  EXPECT_THAT(likert_error(with_line(v, 2, "A,S+VV,10")),
              AllOf(HasSubstr("likert.csv:3:"), HasSubstr("1..9")));
  EXPECT_THAT(likert_error(with_line(v, 2, "A,S+VV,0")),
              AllOf(HasSubstr("likert.csv:3:"), HasSubstr("1..9")));
  EXPECT_THAT(likert_error(with_line(v, 2, "A,S+VV,6.5")),
              AllOf(HasSubstr("likert.csv:3:"), HasSubstr("integer")));
  EXPECT_THAT(likert_error(with_line(v, 2, "A,S+VV,")),
              AllOf(HasSubstr("likert.csv:3:"), HasSubstr("missing value")));
  EXPECT_THAT(likert_error(with_line(v, 2, "A,S+PV,4")),
              AllOf(HasSubstr("likert.csv:3:"), HasSubstr("duplicate rating"), HasSubstr("line 2")));
  EXPECT_THAT(likert_error(with_line(v, 2, "A,X,4")),
              AllOf(HasSubstr("likert.csv:3:"), HasSubstr("condition")));
}

TEST(LikertAnalysis, SubjectLackingAConditionIsExcluded) {
  std::istringstream in(valid_likert() + "D,S+PV,3\n");
  std::istringstream tin(valid_trials());
  const StudyStats s = analyze(read_trials(tin, "trials.csv"), read_likert(in, "likert.csv"));
  ASSERT_TRUE(s.find("likert"));
  EXPECT_EQ(s.find("likert")->subjects.size(), 3u);
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("likert.csv"), HasSubstr("subject D"),
                                                    HasSubstr("excluded"))));
}

// Cells must be UTF-8: subject names reach stats.json and the report.
TEST(TrialsInput, InvalidUtf8IsRejectedAndValidIsKept) {
  const std::string v = valid_trials();
  for (const std::string bad : {"\xA4", "A\xC3", "\xC0\xAF", "\xED\xA0\x80", "\xF4\x90\x80\x80", "\xE2\x82"}) {
    const std::string e = trials_error(with_line(v, 2, bad + ",S+PV,3,10,1,2"));
    EXPECT_THAT(e, AllOf(HasSubstr("trials.csv:3:"), HasSubstr("not valid UTF-8"))) << e;
    EXPECT_NO_THROW((void)nlohmann::json(e).dump());
  }
  // "Zoë" and "李" (2- and 3-byte sequences) and a 4-byte emoji are fine.
  for (const char* name : {"Zo\xC3\xAB", "\xE6\x9D\x8E", "\xF0\x9F\x98\x80"}) {
    std::istringstream in(with_line(valid_trials(), 1, std::string(name) + ",S+PV,1,10,1,2"));
    EXPECT_EQ(read_trials(in, "t").rows.at(0).subject, name);
  }
}

// A lone CR ends a line (old Mac files): rows after it keep their own line numbers.
TEST(PreferencesInput, LoneCarriageReturnEndsALine) {
  std::istringstream in("subject,preferred\rA,S+VV\r\nB,T+PV\rC,bad\n");
  EXPECT_THAT(error_of([&] { read_preferences(in, "preferences.csv"); }),
              HasSubstr("preferences.csv:4:"));
  std::istringstream ok("subject,preferred\rA,S+VV\rB,T+PV\r");
  const Preferences p = read_preferences(ok, "preferences.csv");
  ASSERT_EQ(p.rows.size(), 2u);
  EXPECT_EQ(p.rows[0].line, 2);
  EXPECT_EQ(p.rows[1].line, 3);
}

TEST(PreferencesInput, CountsAndErrors) {
  std::istringstream ok("subject,preferred\nA,S+VV\nB,S+VV\nC,T+PV\nZ,S+PV\n");
  std::istringstream tin(valid_trials());
  const StudyStats s = analyze(read_trials(tin, "trials.csv"), std::nullopt,
                               read_preferences(ok, "preferences.csv"));
  ASSERT_TRUE(s.preferences);
  EXPECT_EQ(*s.preferences, (std::vector<int>{1, 2, 1, 0}));
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("preferences.csv:5:"),
                                                    HasSubstr("subject Z"))));
  const nlohmann::json j = to_json(s);
  EXPECT_EQ(j["preferences"]["S+VV"], 2);
  auto error = [](const std::string& text) {
    return error_of([&] {
      std::istringstream in(text);
      read_preferences(in, "preferences.csv");
    });
  };
  EXPECT_THAT(error("subject,preferred\nA,S+VV\nA,T+PV\n"),
              AllOf(HasSubstr("preferences.csv:3:"), HasSubstr("duplicate")));
  EXPECT_THAT(error("subject,preferred\nA,best\n"),
              AllOf(HasSubstr("preferences.csv:2:"), HasSubstr("condition")));
  EXPECT_THAT(error("subject,favourite\nA,S+VV\n"),
              AllOf(HasSubstr("preferences.csv:1:"), HasSubstr("missing column 'preferred'")));
}

}  // namespace
}  // namespace nudge::stats
