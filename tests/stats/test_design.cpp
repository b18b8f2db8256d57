// Designs: the paper's, from a YAML file (and its errors), from the data; data read against a
// design (factor columns, NA, an optional repetition column).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "nudge/config/reader.hpp"
#include "nudge/stats/study.hpp"

namespace nudge::stats {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::vector<std::string> level_names(const Factor& f) {
  std::vector<std::string> out;
  for (const auto& l : f.levels) out.push_back(l.name);
  return out;
}

template <typename F>
std::string error_of(F&& run) {
  try {
    run();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

TEST(Design, PaperDesignIsTheTwoByTwo) {
  const Design& d = paper_design();
  EXPECT_TRUE(d.is_paper());
  EXPECT_THAT(d.cell_labels(), ElementsAre("S+PV", "S+VV", "T+PV", "T+VV"));
  EXPECT_EQ(d.cells[0].colour, "#2166ac");
  EXPECT_EQ(d.cells[3].colour, "#ef8a62");
  ASSERT_EQ(d.measures.size(), 3u);
  EXPECT_EQ(d.measures[0].phrase, "task completion time");
  EXPECT_EQ(d.ratings.at(0).name, "likert");
  const auto e = effects(d);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[2].name, "involvement:coupling");
  for (size_t i = 0; i < kConditions.size(); ++i) EXPECT_EQ(d.cell_index(kConditions[i]), static_cast<int>(i));
}

TEST(Design, EffectsInTheOrderRExpandsThem) {
  Design d;
  for (const char* f : {"A", "B", "C"}) d.factors.push_back({f, f, {{"1", "1"}, {"2", "2"}}});
  std::vector<std::string> names;
  for (const auto& e : effects(d)) names.push_back(e.name);
  EXPECT_THAT(names, ElementsAre("A", "B", "C", "A:B", "A:C", "B:C", "A:B:C"));
}

TEST(Design, FromYaml) {
  const Design d = design_from_yaml(R"(
name: demo
factors:
  - name: autonomy
    label: level of autonomy
    levels: [manual, shared, auto]
  - name: coupling
    levels:
      - {name: PV, label: position-velocity}
      - {name: VV, label: velocity-velocity}
conditions:
  - {levels: [auto, VV], label: A+VV, colour: "#123456"}
measures:
  - {name: time, label: Completion time, unit: s, better: lower, min: 0}
  - {name: difficulty, kind: ordinal, min: 1, max: 7}
ratings:
  - {name: trust, label: Trust, min: 1, max: 7, better: higher}
)", "demo.yaml");
  EXPECT_EQ(d.origin, "demo.yaml");
  EXPECT_THAT(d.cell_labels(), ElementsAre("manual+PV", "manual+VV", "shared+PV", "shared+VV", "auto+PV", "A+VV"));
  EXPECT_EQ(d.cells[5].colour, "#123456");
  EXPECT_EQ(d.cells[0].colour, "#2166ac");  // the paper's pairs by default
  EXPECT_EQ(d.factors[1].levels[0].label, "position-velocity");
  EXPECT_EQ(d.measures[0].phrase, "completion time");
  EXPECT_EQ(d.measures[0].better, Better::kLower);
  EXPECT_EQ(d.measures[1].kind, MeasureKind::kOrdinal);
  EXPECT_TRUE(d.ratings[0].integer);
  EXPECT_EQ(d.ratings[0].kind, MeasureKind::kOrdinal);
  EXPECT_EQ(to_json(d)["measures"].size(), 3u);
}

TEST(Design, YamlErrorsNameTheKey) {
  auto err = [](const std::string& text) { return error_of([&] { design_from_yaml(text, "d.yaml"); }); };
  const std::string two = "factors:\n  - {name: A, levels: [a1, a2]}\n";
  EXPECT_THAT(err(two + "colour: red\n"), AllOf(HasSubstr("d.yaml"), HasSubstr("colour: unknown key")));
  EXPECT_THAT(err("factors:\n  - {name: A, levels: [a1]}\n"), HasSubstr("at least 2 levels"));
  EXPECT_THAT(err("factors:\n  - {name: A, levels: [a1, a1]}\n"), HasSubstr("given twice"));
  EXPECT_THAT(err("factors:\n  - {name: A, levels: [a+1, a2]}\n"), HasSubstr("contains the separator"));
  EXPECT_THAT(err("name: x\n"), HasSubstr("factors: is required"));
  EXPECT_THAT(err(two + "measures:\n  - {name: t, kind: nominal}\n"), HasSubstr("continuous or ordinal"));
  EXPECT_THAT(err(two + "measures:\n  - {name: t, better: up}\n"), HasSubstr("lower, higher or none"));
  EXPECT_THAT(err(two + "ratings:\n  - {name: r}\n"), HasSubstr("needs its scale"));
  EXPECT_THAT(err(two + "measures: [time, time]\n"), HasSubstr("given twice"));
  EXPECT_THAT(err(two + "measures: [subject]\n"), HasSubstr("reserved"));
  EXPECT_THAT(err(two + "conditions:\n  - {levels: [a3], colour: \"#000000\"}\n"), HasSubstr("not a level of A"));
  EXPECT_THAT(err(two + "conditions:\n  - {levels: [a1], colour: blue}\n"), HasSubstr("#rrggbb"));
  EXPECT_THAT(err(two + "measures:\n  - {name: t, min: 3, max: 1}\n"), HasSubstr("min must be below max"));
  EXPECT_THAT(err("factors: [\n"), HasSubstr("not valid YAML"));
  EXPECT_THAT(err("factors:\n  - {name: A, levels: [a1, a2], name: B}\n"), HasSubstr("twice"));
  EXPECT_THAT(error_of([] { load_design("/nonexistent/design.yaml"); }), HasSubstr("cannot open"));
  // The errors are config::ConfigError, as for the configuration files.
  EXPECT_THROW(design_from_yaml("name: x\n", "d.yaml"), config::ConfigError);
}

TEST(Design, InferredFromTheLabels) {
  EXPECT_TRUE(infer_design({"T+VV", "S+PV", "S+VV", "T+PV"}).is_paper());
  const Design f = infer_design({"hi+B", "lo+A", "hi+A", "lo+B", "mid+A", "mid+B"});
  ASSERT_EQ(f.factors.size(), 2u);
  EXPECT_THAT(level_names(f.factors[0]), ElementsAre("hi", "lo", "mid"));
  EXPECT_EQ(f.factors[1].name, "factor2");
  EXPECT_EQ(f.cells[1].label, "hi+B");
  // Natural order: L2 before L10; an incomplete crossing is one factor.
  const Design one = infer_design({"L10", "L2", "L1"});
  ASSERT_EQ(one.factors.size(), 1u);
  EXPECT_THAT(level_names(one.factors[0]), ElementsAre("L1", "L2", "L10"));
  EXPECT_EQ(infer_design({"a+x", "a+y", "b+x"}).factors.size(), 1u);
  EXPECT_THAT(error_of([] { infer_design({"S+PV", "S+VV", "fast"}); }), HasSubstr("mix the paper's"));
  EXPECT_THAT(error_of([] { infer_design({"only"}); }), HasSubstr("fewer than 2"));
}

TEST(DesignInput, FactorColumnsNaAndNoRepetitionColumn) {
  const Design d = design_from_yaml(
      "factors:\n  - {name: A, levels: [a1, a2, a3]}\nmeasures:\n  - {name: y, min: 0}\n"
      "ratings:\n  - {name: r, min: 1, max: 5}\n", "d.yaml");
  std::string t = "subject,A,y\n";
  for (const char* s : {"P1", "P2", "P3", "P4"})
    for (const char* a : {"a1", "a2", "a3"}) {
      t += std::string(s) + "," + a + ",1." + std::to_string(s[1] - '0') + a[1] + "\n";
      t += std::string(s) + "," + a + ",2." + a[1] + "\n";
    }
  t += "P2,a1,NA\n";
  std::istringstream in(t);
  const Trials trials = read_trials(in, "trials.csv", d);
  ASSERT_EQ(trials.rows.size(), 25u);
  EXPECT_EQ(trials.rows[1].repetition, 2);  // numbered in order without a repetition column
  EXPECT_EQ(trials.rows[24].repetition, 3);
  EXPECT_TRUE(std::isnan(trials.rows[24].values[0]));
  std::istringstream lk("subject,condition,r\nP1,a1,1\nP1,a2,3\nP1,a3,5\nP2,a1,2\nP2,a2,2\nP2,a3,4\n"
                        "P3,a1,1\nP3,a2,NA\nP3,a3,5\nP4,a1,2\nP4,a2,3\nP4,a3,4\n");
  const StudyStats s = analyze(trials, read_likert(lk, "likert.csv", d));
  EXPECT_EQ(s.subjects.size(), 4u);
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("P2"), HasSubstr("y is NA in repetition 3"))));
  EXPECT_THAT(s.warnings, ::testing::Contains(AllOf(HasSubstr("likert.csv"), HasSubstr("P3"), HasSubstr("NA"))));
  EXPECT_EQ(s.find("r")->subjects.size(), 3u);
  // Bad cells name the factor column and its levels; a rating outside its scale.
  std::istringstream bad("subject,A,y\nP1,a9,1\n");
  EXPECT_THAT(error_of([&] { read_trials(bad, "trials.csv", d); }),
              AllOf(HasSubstr("trials.csv:2:"), HasSubstr("'A' is not a level of A (a1, a2, a3)")));
  std::istringstream neg("subject,A,y\nP1,a1,-1\n");
  EXPECT_THAT(error_of([&] { read_trials(neg, "trials.csv", d); }), HasSubstr("must be >= 0"));
  std::istringstream high("subject,condition,r\nP1,a1,6\n");
  EXPECT_THAT(error_of([&] { read_likert(high, "likert.csv", d); }), HasSubstr("must be in 1..5"));
  std::istringstream none("subject,y\nP1,1\n");
  EXPECT_THAT(error_of([&] { read_trials(none, "trials.csv", d); }), HasSubstr("missing column 'condition'"));
}

TEST(DesignInput, LabelsOfAnotherDesignAreInferred) {
  std::string t = "subject,condition,repetition,time,length,angle\n";
  int k = 0;
  for (const char* s : {"A", "B", "C", "D"})
    for (const char* c : {"slow", "fast", "medium"}) {
      t += std::string(s) + "," + c + ",1," + std::to_string(10 + (k * 7) % 5) + "," +
           std::to_string(1 + (k * 3) % 4) + "," + std::to_string(2 + (k * 5) % 3) + "\n";
      ++k;
    }
  std::istringstream in(t);
  const Trials trials = read_trials(in, "trials.csv");
  EXPECT_EQ(trials.design.origin, "data");
  EXPECT_THAT(trials.design.cell_labels(), ElementsAre("fast", "medium", "slow"));
  const StudyStats s = analyze(trials);
  const nlohmann::json j = to_json(s);
  EXPECT_EQ(j["design"]["factors"][0]["name"], "condition");
  EXPECT_EQ(j["metrics"]["time"]["posthoc"].size(), 3u);
  // Likert of the paper's conditions against this design: an error naming the line.
  std::istringstream lk("subject,condition,likert\nA,S+PV,3\n");
  EXPECT_THAT(error_of([&] { read_likert(lk, "likert.csv", trials.design); }),
              AllOf(HasSubstr("likert.csv:2:"), HasSubstr("fast, medium, slow")));
  std::istringstream lk2("subject,condition,likert\nA,S+PV,3\n");
  EXPECT_THAT(error_of([&] { analyze(trials, read_likert(lk2, "likert.csv")); }),
              HasSubstr("read for the conditions S+PV"));
}

}  // namespace
}  // namespace nudge::stats
