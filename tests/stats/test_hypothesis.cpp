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

TEST(Wilcoxon, MatchesRExactAndApproximate) {
  int exact = 0;
  for (const auto& [name, c] : unit()["wilcoxon"].items()) {
    const auto x = c["x"].get<std::vector<double>>(), y = c["y"].get<std::vector<double>>();
    const SignedRankResult r = wilcoxon_signed_rank(x, y);
    EXPECT_EQ(r.exact, c["exact"].get<bool>()) << name;
    EXPECT_TRUE(close(c["V"].get<double>(), r.V)) << name << " V " << r.V;
    EXPECT_TRUE(close(c["p"].get<double>(), r.p)) << name << " p " << r.p << " vs R " << c["p"];
    EXPECT_TRUE(close(c["z"].get<double>(), r.z)) << name << " z " << r.z;
    EXPECT_NEAR(r.r, r.z / std::sqrt(static_cast<double>(x.size())), 1e-15);
    exact += r.exact;
  }
  EXPECT_EQ(exact, 2);
}

TEST(Wilcoxon, PsignrankMatchesRAndIsADistribution) {
  for (const auto& c : unit()["dist"]["psignrank"])
    EXPECT_TRUE(close(c["p"].get<double>(), psignrank(c["q"].get<double>(), c["n"].get<int>()))) << c;
  // Closed forms: P(V <= 0) = 2^-n, symmetric about n (n + 1) / 4, P(V <= max) = 1.
  EXPECT_DOUBLE_EQ(psignrank(0, 10), std::ldexp(1.0, -10));
  EXPECT_NEAR(psignrank(27, 10) + psignrank(55 - 28, 10), 2 * psignrank(27, 10), 1e-15);
  EXPECT_NEAR(psignrank(26, 10), 1 - psignrank(28, 10), 1e-15);
  EXPECT_EQ(psignrank(55, 10), 1.0);
  EXPECT_EQ(psignrank(-1, 10), 0.0);
  EXPECT_NEAR(psignrank(612, 49), 0.5, 0.01);
}

TEST(Descriptives, QuantilesAsRType7) {
  for (const auto& c : unit()["quantile"]) {
    const auto x = c["x"].get<std::vector<double>>();
    EXPECT_TRUE(close(c["q1"].get<double>(), quantile(x, 0.25))) << c;
    EXPECT_TRUE(close(c["median"].get<double>(), quantile(x, 0.5))) << c;
    EXPECT_TRUE(close(c["q3"].get<double>(), quantile(x, 0.75))) << c;
  }
}

TEST(PairedT, EffectSizeAndIntervalsAgainstRAndClosedForms) {
  for (const auto& c : unit()["dz_ci"]) {
    // Differences with a given t: the d_z limits are R's noncentrality limits / sqrt(n).
    const double t = c["t"].get<double>(), df = c["df"].get<double>();
    const int n = static_cast<int>(df) + 1;
    std::vector<double> a(static_cast<size_t>(n)), b(static_cast<size_t>(n), 0.0);
    for (int i = 0; i < n; ++i) a[static_cast<size_t>(i)] = (i % 2 ? 1.0 : -1.0) * (1 + 0.1 * i);
    double m = 0;
    for (double v : a) m += v;
    m /= n;
    double ss = 0;
    for (double v : a) ss += (v - m) * (v - m);
    const double sd = std::sqrt(ss / df), shift = t * sd / std::sqrt(static_cast<double>(n)) - m;
    for (double& v : a) v += shift;
    const PairedTResult r = paired_t(a, b);
    ASSERT_NEAR(r.t, t, 1e-9 * std::max(1.0, std::fabs(t)));
    const double root_n = std::sqrt(static_cast<double>(n));
    EXPECT_TRUE(close(c["lower"].get<double>() / root_n, r.d_z_ci95_lower)) << c << " " << r.d_z_ci95_lower * root_n;
    EXPECT_TRUE(close(c["upper"].get<double>() / root_n, r.d_z_ci95_upper)) << c << " " << r.d_z_ci95_upper * root_n;
    EXPECT_NEAR(r.d_z, r.t / root_n, 1e-12);  // d_z = t / sqrt(n)
    EXPECT_NEAR(r.ci95_upper - r.mean_diff, r.mean_diff - r.ci95_lower, 1e-12);
  }
}

TEST(EffectContrasts, OrthonormalAndOrthogonalAcrossEffects) {
  const std::vector<int> levels{3, 2, 4};
  Eigen::MatrixXd all(24, 0);
  for (const auto& f : std::vector<std::vector<int>>{{0}, {1}, {2}, {0, 1}, {0, 2}, {1, 2}, {0, 1, 2}}) {
    const Eigen::MatrixXd C = effect_contrasts(levels, f);
    EXPECT_TRUE((C.transpose() * C).isIdentity(1e-12));
    EXPECT_LT((C.transpose() * Eigen::VectorXd::Ones(24)).norm(), 1e-12);
    Eigen::MatrixXd next(24, all.cols() + C.cols());
    next << all, C;
    all = next;
  }
  EXPECT_EQ(all.cols(), 23);  // with the grand mean: a basis of the 24 cells
  EXPECT_TRUE((all.transpose() * all).isIdentity(1e-12));
}

TEST(Art, OneContrastMatchesTheRankedPooledAnovaAndIsScaleFree) {
  // 2 x 2: the ART of every effect is defined; a positive affine change of the data leaves
  // the aligned ranks, hence the result, unchanged (closed form).
  Eigen::MatrixXd Y(6, 4);
  Y << 1.0, 2.5, 2.0, 2.9, 3.0, 4.4, 1.5, 1.7, 2.2, 3.9, 0.7, 1.1, 5.0, 4.1, 3.3, 2.2, 1.9, 2.8,
      3.6, 0.4, 2.7, 3.1, 1.2, 4.8;
  const auto r = art_anova(Y, {2, 2}, {{0}, {1}, {0, 1}});
  const auto s = art_anova(3.0 * Y.array() + 7.0, {2, 2}, {{0}, {1}, {0, 1}});
  ASSERT_EQ(r.size(), 3u);
  for (size_t e = 0; e < 3; ++e) {
    EXPECT_EQ(r[e].df1, 1);
    EXPECT_EQ(r[e].df2, 15);  // (n - 1)(cells - 1)
    EXPECT_NEAR(r[e].F, s[e].F, 1e-9 * r[e].F);
    EXPECT_NEAR(r[e].pes, r[e].F / (r[e].F + r[e].df2), 1e-12);
  }
  EXPECT_THROW(art_anova(Y, {3, 2}, {{0}}), std::invalid_argument);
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
