// Paper-style sentences (Sect. III-D formatting: 3 decimals, "p < 0.001").
#include <gtest/gtest.h>

#include <cmath>

#include "nudge/stats/study.hpp"

namespace nudge::stats {
namespace {

TEST(Format, PaperSentences) {
  EXPECT_EQ(format_F(25.852, 1, 9, 0.00065), "F(1, 9) = 25.852, p < 0.001");
  EXPECT_EQ(format_F(25.8521, 1, 9, 0.0012), "F(1, 9) = 25.852, p = 0.001");
  EXPECT_EQ(format_F(14.0724, 1.92889, 17.36011, 2e-4), "F(1.929, 17.360) = 14.072, p < 0.001");
  EXPECT_EQ(format_F(9.035, 1, 9, 0.0149), "F(1, 9) = 9.035, p = 0.015");
  EXPECT_EQ(format_chisq(26.7532, 3, 7e-6), "χ²(3) = 26.753, p < 0.001");
  EXPECT_EQ(format_t(PairedTResult{-3.2104, 9, 0.0107}), "t(9) = -3.210, p = 0.011");
  EXPECT_EQ(format_p(0.0495), "p = 0.050");
  EXPECT_EQ(format_p(0.001), "p = 0.001");
  EXPECT_EQ(format_p(0.000999), "p < 0.001");
  EXPECT_EQ(format_df(27.0), "27");
}

// APA 7: 2 decimals for statistics, p with 3 and no leading zero, "p < .001".
TEST(Format, ApaStyle) {
  const Style apa = Style::kApa;
  EXPECT_EQ(format_F(25.852, 1, 9, 0.036, apa), "F(1, 9) = 25.85, p = .036");
  EXPECT_EQ(format_F(14.0724, 1.92889, 17.36011, 2e-4, apa), "F(1.93, 17.36) = 14.07, p < .001");
  EXPECT_EQ(format_chisq(26.7532, 3, 0.2, apa), "χ²(3) = 26.75, p = .200");
  EXPECT_EQ(format_t(PairedTResult{-3.2104, 9, 0.0107}, apa), "t(9) = -3.21, p = .011");
  EXPECT_EQ(format_p(0.99999, apa), "p > .999");
  EXPECT_EQ(format_p(0.001, apa), "p = .001");
  EXPECT_EQ(format_p(std::nan(""), apa), "p = n/a");
  EXPECT_EQ(format_t(PairedTResult{-0.001, 9, 0.99}, apa), "t(9) = 0.00, p = .990");  // no "-0.00"
}

TEST(Format, OneWayReportsTheChosenCorrection) {
  OneWayAnova a;
  a.uncorrected = RmEffectResult{14.072, 3, 27, 1e-5, 0.6, 1, 1};
  a.gg_df1 = 1.929;
  a.gg_df2 = 17.36;
  a.gg_p = 2e-4;
  a.gg_reported = false;
  EXPECT_EQ(format_F(a), "F(3, 27) = 14.072, p < 0.001");
  a.gg_reported = true;
  EXPECT_EQ(format_F(a), "F(1.929, 17.360) = 14.072, p < 0.001");
}

}  // namespace
}  // namespace nudge::stats
