#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "nudge/report/format.hpp"
#include "nudge/report/report.hpp"

using namespace nudge::report;

TEST(ReportFormat, ThreeDecimalsAndDegreesOfFreedom) {
  EXPECT_EQ(fmt3(25.8524), "25.852");
  EXPECT_EQ(fmt3(9.0355), "9.036");  // 9.0355 is stored just above .0355
  EXPECT_EQ(fmt3(-0.0001), "0.000");
  EXPECT_EQ(fmt3(std::numeric_limits<double>::quiet_NaN()), "n/a");
  EXPECT_EQ(fmt_df(9.0), "9");
  EXPECT_EQ(fmt_df(27.0), "27");
  EXPECT_EQ(fmt_df(17.36), "17.360");
  EXPECT_EQ(fmt_df(1.92857), "1.929");
}

TEST(ReportFormat, PValuesFollowThePaper) {
  EXPECT_EQ(fmt_p(0.001), "p = 0.001");
  EXPECT_EQ(fmt_p(0.0009999), "p < 0.001");  // threshold on the unrounded value
  EXPECT_EQ(fmt_p(3e-7), "p < 0.001");
  EXPECT_EQ(fmt_p(0.0149), "p = 0.015");
  EXPECT_EQ(fmt_p(1.0), "p = 1.000");
  EXPECT_EQ(fmt_p_value(0.0004), "< 0.001");
  EXPECT_EQ(fmt_p(std::nan("")), "p = n/a");
}

TEST(ReportFormat, TestStatistics) {
  EXPECT_EQ(fmt_F(25.852, 1, 9, 0.001), "F(1, 9) = 25.852, p = 0.001");
  EXPECT_EQ(fmt_F(14.072, 1.929, 17.360, 0.0002), "F(1.929, 17.360) = 14.072, p < 0.001");
  EXPECT_EQ(fmt_chisq(26.753, 3, 1e-5), "\u03c7\u00b2(3) = 26.753, p < 0.001");
}

TEST(ReportFormat, Base64MatchesRfc4648Vectors) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foob"), "Zm9vYg==");
  EXPECT_EQ(base64_encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64_encode(std::string("\x89PNG\r\n\x1a\n", 8)), "iVBORw0KGgo=");
}

TEST(ReportFormat, HtmlEscape) {
  EXPECT_EQ(html_escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
}

// The paper's own numbers (Sec. III-D) must come out as the paper's sentences.
TEST(ReportSentences, PaperFigure4a) {
  MetricStats s;
  s.anova["involvement"] = {25.852, 1, 9, 0.001, 0.742};
  s.anova["coupling"] = {0.5, 1, 9, 0.497, 0.05};
  s.anova["involvement:coupling"] = {1.2, 1, 9, 0.302, 0.1};
  OneWayAnova o;
  o.F = o.reported_F = 9.312;
  o.df1 = o.reported_df1 = 3;
  o.df2 = o.reported_df2 = 27;
  o.p = o.reported_p = 0.0002;
  s.anova_1way = o;
  s.posthoc = {{"S+VV", "T+VV", 3.9, 9, 0.005, 0.030}, {"S+VV", "T+PV", 3.8, 9, 0.0058, 0.035},
               {"S+PV", "T+VV", 3.85, 9, 0.0052, 0.031}, {"S+PV", "T+PV", 4.0, 9, 0.0042, 0.025},
               {"S+PV", "S+VV", 1.0, 9, 0.3, 1.0}, {"T+PV", "T+VV", 0.5, 9, 0.6, 1.0}};
  const std::string text = metric_sentences("time", s, 0.05);
  EXPECT_NE(text.find("The two-way ANOVA revealed a statistically significant change in the task completion time "
                      "for the human involvement in the control variable (shared control vs. teleoperation, "
                      "F(1, 9) = 25.852, p = 0.001)."), std::string::npos) << text;
  EXPECT_NE(text.find("The interaction effect between these two factors was not statistically significant"),
            std::string::npos) << text;
  EXPECT_NE(text.find("The one-way ANOVA revealed a statistically significant change in the task completion time "
                      "across the conditions (F(3, 27) = 9.312, p < 0.001)."), std::string::npos) << text;
  EXPECT_NE(text.find("Post hoc analysis with Bonferroni adjustments revealed a statistically significant difference "
                      "between S+VV vs. T+VV (p = 0.030), S+VV vs. T+PV (p = 0.035), S+PV vs. T+VV (p = 0.031), and "
                      "S+PV vs. T+PV (p = 0.025)."), std::string::npos) << text;
  EXPECT_EQ(text.find("S+PV vs. S+VV ("), std::string::npos) << "non-significant pair listed: " << text;
}

TEST(ReportSentences, PaperFigure4bBothFactorsAndGreenhouseGeisser) {
  MetricStats s;
  s.anova["involvement"] = {30.968, 1, 9, 0.0004, 0.77};
  s.anova["coupling"] = {9.035, 1, 9, 0.015, 0.5};
  OneWayAnova o;
  o.F = o.reported_F = 14.072;
  o.df1 = 3, o.df2 = 27, o.p = 0.00001;
  o.reported_correction = "GG";
  o.gg_epsilon = 0.643;
  o.reported_df1 = 1.929, o.reported_df2 = 17.360, o.reported_p = 0.0002;
  s.anova_1way = o;
  const std::string text = metric_sentences("length", s, 0.05);
  EXPECT_NE(text.find("for both the human involvement in the control (shared control vs. teleoperation, "
                      "F(1, 9) = 30.968, p < 0.001) and the motion control type (position-velocity vs. "
                      "velocity-velocity, F(1, 9) = 9.035, p = 0.015) variables."), std::string::npos) << text;
  EXPECT_NE(text.find("(F(1.929, 17.360) = 14.072, p < 0.001; Greenhouse-Geisser corrected, \u03b5 = 0.643)"),
            std::string::npos) << text;
}

TEST(ReportSentences, PaperFigure4dFriedman) {
  MetricStats l;
  l.kind = "ordinal";
  l.ranks.friedman = FriedmanTest{26.753, 3, 0.00001, std::nullopt};
  l.ranks.posthoc = {{"S+VV", "T+VV", 55, 2.8, 0.0001, 0.0006}, {"S+VV", "T+PV", 50, 2.5, 0.0043, 0.026},
                     {"S+PV", "S+VV", 10, 1.0, 0.4, 1.0}};
  const std::string text = likert_sentences(l, 0.05);
  EXPECT_NE(text.find("A Friedman test showed a statistically significant difference between the four feedback "
                      "conditions (\u03c7\u00b2(3) = 26.753, p < 0.001)."), std::string::npos) << text;
  EXPECT_NE(text.find("between S+VV vs. T+VV (p < 0.001) and S+VV vs. T+PV (p = 0.026)."), std::string::npos) << text;
}

TEST(ReportFormat, ApaStyle) {
  const Style apa = Style::kApa;
  EXPECT_EQ(fmt_p(0.036, apa), "p = .036");
  EXPECT_EQ(fmt_p(0.0004, apa), "p < .001");
  EXPECT_EQ(fmt_p(0.9999, apa), "p > .999");
  EXPECT_EQ(fmt_F(25.852, 1, 9, 0.036, apa), "F(1, 9) = 25.85, p = .036");
  EXPECT_EQ(fmt_F(14.072, 1.929, 17.360, 0.0002, apa), "F(1.93, 17.36) = 14.07, p < .001");
  EXPECT_EQ(fmt_unit(0.742, apa), ".74");
  EXPECT_EQ(fmt_unit(-0.25, apa), "-.25");
  EXPECT_EQ(fmt_unit(0.742), "0.742");
  EXPECT_EQ(fmt_num(1.2345, apa), "1.23");
  EXPECT_EQ(fmt_num(-0.001, apa), "0.00");
  EXPECT_EQ(fmt_chisq(26.753, 3, 1e-5, apa), "\u03c7\u00b2(3) = 26.75, p < .001");
  EXPECT_EQ(latex_escape("a_b & 50% #1 {x} ~ ^ \\"), "a\\_b \\& 50\\% \\#1 \\{x\\} \\textasciitilde{} "
                                                    "\\textasciicircum{} \\textbackslash{}");
}

// APA sentences carry the effect sizes: partial eta squared in the F tests, d_z per pair.
TEST(ReportSentences, ApaSentencesCarryEffectSizes) {
  MetricStats s;
  s.anova["involvement"] = {25.852, 1, 9, 0.001, 0.742};
  s.anova["coupling"] = {0.5, 1, 9, 0.497, 0.05};
  s.posthoc = {{"S+VV", "T+VV", 3.9, 9, 0.005, 0.030}};
  s.posthoc[0].d_z = 1.234;
  const std::string text = metric_sentences("time", s, 0.05, paper_design_info(), Style::kApa);
  EXPECT_NE(text.find("(shared control vs. teleoperation, F(1, 9) = 25.85, p = .001, \u03b7\u00b2p = .74)"),
            std::string::npos) << text;
  EXPECT_NE(text.find("S+VV vs. T+VV (p = .030, d_z = 1.23)"), std::string::npos) << text;
}

// Normality rejected: the sentences say so and give the non-parametric counterpart.
TEST(ReportSentences, NormalityRejectedGivesTheNonParametricCounterpart) {
  MetricStats s;
  s.shapiro["S+PV"] = {0.98, 0.6};
  s.shapiro["T+VV"] = {0.81, 0.02};
  s.anova["involvement"] = {25.852, 1, 9, 0.001, 0.742};
  s.ranks.friedman = FriedmanTest{24.96, 3, 0.00002, 0.832};
  s.ranks.art["involvement"] = {103.568, 1, 27, 1e-10, 0.79};
  s.ranks.art["coupling"] = {2.368, 1, 27, 0.136, 0.08};
  s.ranks.posthoc = {{"S+PV", "T+PV", 0, -2.8, 0.002, 0.012}};
  const std::string text = metric_sentences("time", s, 0.05);
  EXPECT_NE(text.find("The Shapiro-Wilk test rejected normality of the task completion time for T+VV (W = 0.810, "
                      "p = 0.020)."), std::string::npos) << text;
  EXPECT_NE(text.find("Because normality was rejected, the non-parametric counterparts are reported as well."),
            std::string::npos) << text;
  EXPECT_NE(text.find("The aligned rank transform ANOVA revealed a statistically significant effect of the human "
                      "involvement in the control (F(1, 27) = 103.568, p < 0.001) and no statistically significant "
                      "effect of the motion control type (F(1, 27) = 2.368, p = 0.136)."), std::string::npos) << text;
  EXPECT_NE(text.find("A Friedman test showed a statistically significant difference in the task completion time "
                      "between the four feedback conditions (\u03c7\u00b2(3) = 24.960, p < 0.001, Kendall's W = 0.832)."),
            std::string::npos) << text;
  EXPECT_NE(text.find("(Wilcoxon signed-rank tests) with Bonferroni adjustments revealed a statistically significant "
                      "difference between S+PV vs. T+PV (p = 0.012)."), std::string::npos) << text;
  s.shapiro["T+VV"] = {0.95, 0.4};
  EXPECT_EQ(metric_sentences("time", s, 0.05).find("non-parametric"), std::string::npos);
}

// Another design: three levels, a GG-corrected factorial effect, the design's own words.
TEST(ReportSentences, AnyDesignUsesItsFactorsAndLevels) {
  DesignInfo d;
  d.origin = "design.yaml";
  d.conditions_noun = "conditions";
  d.factors = {{"autonomy", "level of autonomy", {{"manual", "manual"}, {"shared", "shared"}, {"auto", "automatic"}}},
               {"coupling", "motion control type", {{"PV", "position-velocity"}, {"VV", "velocity-velocity"}}}};
  d.measures = {{"time", "Completion time", "completion time", "s"}};
  MetricStats s;
  AnovaEffect a{40.0, 2, 18, 1e-6, 0.8};
  a.gg_epsilon = 0.61;
  a.gg_df1 = 1.22;
  a.gg_df2 = 10.98;
  a.gg_p = 2e-5;
  a.reported_correction = "GG";
  s.anova["autonomy"] = a;
  s.anova["coupling"] = {1.0, 1, 9, 0.34, 0.1};
  s.anova["autonomy:coupling"] = {4.5, 2, 18, 0.026, 0.33};
  const std::string text = metric_sentences("time", s, 0.05, d);
  EXPECT_NE(text.find("The two-way ANOVA revealed a statistically significant change in the completion time for the "
                      "level of autonomy variable (manual vs. shared vs. automatic, F(1.220, 10.980) = 40.000, "
                      "p < 0.001; Greenhouse-Geisser corrected, \u03b5 = 0.610)."), std::string::npos) << text;
  EXPECT_NE(text.find("The interaction effect between these two factors was statistically significant "
                      "(F(2, 18) = 4.500, p = 0.026)."), std::string::npos) << text;
  d.factors.push_back({"view", "view", {{"mono", "mono"}, {"stereo", "stereo"}}});
  s.anova["autonomy:view"] = {0.5, 2, 18, 0.6, 0.05};
  const std::string three = metric_sentences("time", s, 0.05, d);
  EXPECT_NE(three.find("The three-way ANOVA"), std::string::npos) << three;
  EXPECT_NE(three.find("The level of autonomy \u00d7 view interaction was not statistically significant"),
            std::string::npos) << three;
}

TEST(ReportSentences, NothingSignificant) {
  MetricStats s;
  s.anova["involvement"] = {0.2, 1, 9, 0.66, 0.02};
  s.anova["coupling"] = {0.1, 1, 9, 0.76, 0.01};
  s.posthoc = {{"S+PV", "S+VV", 1.0, 9, 0.3, 1.0}};
  const std::string text = metric_sentences("angle", s, 0.05);
  EXPECT_EQ(text.find("revealed a statistically significant"), std::string::npos) << text;
  EXPECT_NE(text.find("not statistically significant"), std::string::npos) << text;
  EXPECT_NE(text.find("revealed no statistically significant pairwise difference"), std::string::npos) << text;
}
