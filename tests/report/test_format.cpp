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
  s.anova_2way["involvement"] = {25.852, 1, 9, 0.001, 0.742};
  s.anova_2way["coupling"] = {0.5, 1, 9, 0.497, 0.05};
  s.anova_2way["involvement:coupling"] = {1.2, 1, 9, 0.302, 0.1};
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
  s.anova_2way["involvement"] = {30.968, 1, 9, 0.0004, 0.77};
  s.anova_2way["coupling"] = {9.035, 1, 9, 0.015, 0.5};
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
  LikertStats l;
  l.friedman = FriedmanTest{26.753, 3, 0.00001, std::nullopt};
  l.posthoc = {{"S+VV", "T+VV", 55, 2.8, 0.0001, 0.0006}, {"S+VV", "T+PV", 50, 2.5, 0.0043, 0.026},
               {"S+PV", "S+VV", 10, 1.0, 0.4, 1.0}};
  const std::string text = likert_sentences(l, 0.05);
  EXPECT_NE(text.find("A Friedman test showed a statistically significant difference between the four feedback "
                      "conditions (\u03c7\u00b2(3) = 26.753, p < 0.001)."), std::string::npos) << text;
  EXPECT_NE(text.find("between S+VV vs. T+VV (p < 0.001) and S+VV vs. T+PV (p = 0.026)."), std::string::npos) << text;
}

TEST(ReportSentences, NothingSignificant) {
  MetricStats s;
  s.anova_2way["involvement"] = {0.2, 1, 9, 0.66, 0.02};
  s.anova_2way["coupling"] = {0.1, 1, 9, 0.76, 0.01};
  s.posthoc = {{"S+PV", "S+VV", 1.0, 9, 0.3, 1.0}};
  const std::string text = metric_sentences("angle", s, 0.05);
  EXPECT_EQ(text.find("revealed a statistically significant"), std::string::npos) << text;
  EXPECT_NE(text.find("not statistically significant"), std::string::npos) << text;
  EXPECT_NE(text.find("revealed no statistically significant pairwise difference"), std::string::npos) << text;
}
