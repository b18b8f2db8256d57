// Single tests against R values (unit.json) and against closed forms.
#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>

#include "nudge/stats/hypothesis.hpp"
#include "reference.hpp"

namespace nudge::stats {
namespace {

namespace bm = boost::math;
using testing::close;

const nlohmann::json& unit() {
  static const nlohmann::json j = testing::load_json(testing::fixtures() / "unit.json");
  return j;
}

TEST(ShapiroWilk, MatchesRForEverySampleSizeBranch) {
  int cases = 0;
  for (const auto& [name, c] : unit()["shapiro"].items()) {
    const auto x = c["x"].get<std::vector<double>>();
    const ShapiroWilkResult r = shapiro_wilk(x);
    EXPECT_TRUE(close(c["W"].get<double>(), r.W)) << name << " W " << r.W << " vs R " << c["W"];
    EXPECT_TRUE(close(c["p"].get<double>(), r.p)) << name << " p " << r.p << " vs R " << c["p"];
    ++cases;
  }
  EXPECT_GE(cases, 10);
}

TEST(ShapiroWilk, RejectsDegenerateSamples) {
  EXPECT_THROW(shapiro_wilk(std::vector<double>{1.0, 2.0}), std::domain_error);
  EXPECT_THROW(shapiro_wilk(std::vector<double>(5, 3.0)), std::domain_error);
  EXPECT_THROW(shapiro_wilk(std::vector<double>(5001, 1.0)), std::domain_error);
}

TEST(ShapiroWilk, InvariantToOrderShiftAndScale) {
  const std::vector<double> x{3.1, 0.2, 5.7, 2.2, 9.9, 4.4, 1.0, 2.8};
  std::vector<double> y;
  for (auto it = x.rbegin(); it != x.rend(); ++it) y.push_back(100 + 7 * *it);
  const auto a = shapiro_wilk(x), b = shapiro_wilk(y);
  EXPECT_NEAR(a.W, b.W, 1e-12);
  EXPECT_NEAR(a.p, b.p, 1e-10);
}

TEST(Distributions, UpperTailsMatchR) {
  for (const auto& c : unit()["dist"]["t_upper"])
    EXPECT_TRUE(close(c["p"].get<double>(),
                      bm::cdf(bm::complement(bm::students_t(c["df"].get<double>()),
                                             c["x"].get<double>()))))
        << c;
  for (const auto& c : unit()["dist"]["t_q975"])
    EXPECT_TRUE(close(c["q"].get<double>(),
                      bm::quantile(bm::students_t(c["df"].get<double>()), 0.975)))
        << c;
  for (const auto& c : unit()["dist"]["f_upper"])
    EXPECT_TRUE(close(c["p"].get<double>(), f_upper_p(c["x"].get<double>(), c["df1"].get<double>(),
                                                       c["df2"].get<double>())))
        << c;
  for (const auto& c : unit()["dist"]["chisq_upper"])
    EXPECT_TRUE(close(c["p"].get<double>(),
                      bm::cdf(bm::complement(bm::chi_squared(c["df"].get<double>()),
                                             c["x"].get<double>()))))
        << c;
  for (const auto& c : unit()["dist"]["norm_upper"])
    EXPECT_TRUE(close(c["p"].get<double>(),
                      bm::cdf(bm::complement(bm::normal(), c["x"].get<double>()))))
        << c;
}

TEST(Midranks, AverageTies) {
  const Eigen::VectorXd r = midranks(std::vector<double>{3, 1, 3, 2, 3});
  EXPECT_EQ(r, (Eigen::VectorXd(5) << 4, 1, 4, 2, 4).finished());
}

TEST(RmAnova, TwoLevelEffectIsTheSquaredPairedT) {
  // With one contrast the RM-ANOVA F equals the paired t statistic squared (closed form).
  Eigen::MatrixXd Y(6, 2);
  Y << 1.0, 2.5, 2.0, 2.9, 3.0, 4.4, 1.5, 1.7, 2.2, 3.9, 0.7, 1.1;
  Eigen::MatrixXd C(2, 1);
  C << 1, -1;
  const auto f = rm_effect(Y, C);
  std::vector<double> a(Y.col(0).data(), Y.col(0).data() + 6), b(Y.col(1).data(), Y.col(1).data() + 6);
  const auto t = paired_t(a, b);
  EXPECT_NEAR(f.F, t.t * t.t, 1e-10 * f.F);
  EXPECT_NEAR(f.p, t.p, 1e-10);
  EXPECT_EQ(f.df1, 1);
  EXPECT_EQ(f.df2, 5);
  // The contrast's scale and sign do not matter.
  EXPECT_NEAR(rm_effect(Y, -3.0 * C).F, f.F, 1e-10 * f.F);
}

TEST(RmAnova, SphericalDataGiveEpsilonOne) {
  // Differences with equal variances and zero covariances in an orthonormal basis: GG = 1.
  Eigen::MatrixXd Y(4, 3);
  Eigen::MatrixXd C(3, 2);
  C << 1, 1, -1, 1, 0, -2;
  // Scores constructed so the centred contrast scores are orthogonal with equal norms.
  Eigen::MatrixXd Q = C;
  Q.col(0).normalize();
  Q.col(1).normalize();
  Eigen::MatrixXd D(4, 2);
  D << 1, 1, 1, -1, -1, 1, -1, -1;
  Y = D * Q.transpose();
  Y.array() += 5.0;
  const auto s = sphericity(Y, C);
  EXPECT_NEAR(s.gg_epsilon, 1.0, 1e-12);
  EXPECT_NEAR(s.mauchly_W, 1.0, 1e-12);
}

TEST(Friedman, NoTiesClosedForm) {
  // Every subject ranks the 3 groups identically: chi2 = n (k - 1), Kendall's W = 1.
  Eigen::MatrixXd Y(5, 3);
  for (int i = 0; i < 5; ++i) Y.row(i) << 1.0 + i, 2.0 + i, 3.5 + i;
  const auto f = friedman(Y);
  EXPECT_NEAR(f.chisq, 10.0, 1e-12);
  EXPECT_NEAR(f.kendall_W, 1.0, 1e-12);
  EXPECT_NEAR(f.p, std::exp(-5.0), 1e-14);  // chi2(2) upper tail is exp(-x/2)
  Eigen::MatrixXd flat = Eigen::MatrixXd::Constant(4, 3, 2.0);
  EXPECT_THROW(friedman(flat), std::domain_error);
}

TEST(Wilcoxon, DropsZerosAndHandlesAllZero) {
  const std::vector<double> a{5, 6, 7, 8, 4}, b{5, 4, 4, 4, 1};
  const auto r = wilcoxon_signed_rank(a, b);
  EXPECT_EQ(r.n, 4);
  EXPECT_EQ(r.V, 10.0);  // all remaining differences positive: V = n (n + 1) / 2
  EXPECT_THROW(wilcoxon_signed_rank(a, a), std::domain_error);
}

TEST(Descriptives, TIntervalClosedForm) {
  const auto d = describe(std::vector<double>{1, 2, 3});
  EXPECT_DOUBLE_EQ(d.mean, 2.0);
  EXPECT_DOUBLE_EQ(d.sd, 1.0);
  // For 2 df, qt(p) = (2p - 1) sqrt(2 / (4 p (1 - p))) = 4.3027 at p = 0.975.
  const double q = 0.95 * std::sqrt(2.0 / (4 * 0.975 * 0.025));
  EXPECT_NEAR(d.ci95_upper - 2.0, q / std::sqrt(3.0), 1e-12);
  EXPECT_THROW(describe(std::vector<double>{1}), std::domain_error);
}

}  // namespace
}  // namespace nudge::stats
