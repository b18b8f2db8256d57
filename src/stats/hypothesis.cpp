#include "nudge/stats/hypothesis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/non_central_t.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <boost/math/tools/roots.hpp>
#include <fmt/format.h>

namespace nudge::stats {

namespace bm = boost::math;

namespace {

double mean_of(std::span<const double> x) {
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

double sd_of(std::span<const double> x, double mean) {
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(x.size() - 1));
}

// Two-sided p of a t statistic, from the upper tail so that tiny p keep their precision.
double t_two_sided_p(double t, double df) {
  return 2.0 * bm::cdf(bm::complement(bm::students_t(df), std::fabs(t)));
}

double normal_two_sided_p(double z) {
  return 2.0 * bm::cdf(bm::complement(bm::normal(), std::fabs(z)));
}

double polynomial(const double* c, int n, double x) {  // c[0] + c[1] x + ... + c[n-1] x^(n-1)
  double r = 0;
  for (int i = n - 1; i >= 0; --i) r = r * x + c[i];
  return r;
}

// Orthonormal basis of the column space of C.
Eigen::MatrixXd orthonormal_columns(const Eigen::MatrixXd& C) {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(C);
  Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(C.rows(), C.cols());
  Eigen::FullPivLU<Eigen::MatrixXd> lu(C);
  if (lu.rank() != C.cols()) throw std::invalid_argument("rm_effect: contrasts are not full rank");
  return Q;
}

// Subject scores on the orthonormal contrasts, centred; returns the centred scores and means.
struct Scores {
  Eigen::MatrixXd centred;  // n x q
  Eigen::VectorXd mean;     // q
};
Scores contrast_scores(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& C) {
  if (Y.cols() != C.rows()) throw std::invalid_argument("rm_effect: Y and contrasts disagree");
  if (Y.rows() < 2) throw std::domain_error("needs at least 2 subjects");
  if (!Y.allFinite()) throw std::domain_error("data are not finite");
  Eigen::MatrixXd D = Y * orthonormal_columns(C);
  Scores s;
  s.mean = D.colwise().mean().transpose();
  s.centred = D.rowwise() - s.mean.transpose();
  return s;
}

// The noncentrality parameter ncp of a t distribution with df degrees of freedom whose cdf
// at t equals `target` (cdf falls as ncp grows): the confidence limits of a standardised mean.
// Computed in double with 12 significant digits (Boost's default promotes to long double, about
// 20x slower); the limits need far less (the tests compare with R to 1e-6). The bracket starts
// at the normal approximation ncp = t -+ z sqrt(1 + t^2 / (2 df)).
double noncentrality_for(double t, double df, double target) {
  using Policy = bm::policies::policy<bm::policies::promote_double<false>, bm::policies::digits10<12>>;
  auto f = [&](double ncp) { return bm::cdf(bm::non_central_t_distribution<double, Policy>(df, ncp), t) - target; };
  const double z = bm::quantile(bm::normal(), target);
  const double spread = std::sqrt(1 + t * t / (2 * df));
  const double guess = t + z * spread;  // z < 0 for the upper limit (target 0.025 -> ncp above t)
  double lo = guess - 0.25 * spread, hi = guess + 0.25 * spread, step = 0.5 * spread;
  double f_lo = f(lo), f_hi = f(hi);  // each evaluation costs a few microseconds: none twice
  for (int i = 0; i < 60 && f_lo < 0; ++i, step *= 2) hi = lo, f_hi = f_lo, lo -= step, f_lo = f(lo);
  step = 0.5 * spread;
  for (int i = 0; i < 60 && f_hi > 0; ++i, step *= 2) lo = hi, f_lo = f_hi, hi += step, f_hi = f(hi);
  if (f_lo == 0) return lo;
  if (f_hi == 0) return hi;
  std::uintmax_t iterations = 100;
  const auto [a, b] = bm::tools::toms748_solve(f, lo, hi, f_lo, f_hi, bm::tools::eps_tolerance<double>(32), iterations);
  return 0.5 * (a + b);
}

}  // namespace

Descriptives describe(std::span<const double> x) {
  if (x.size() < 2) throw std::domain_error("descriptives need at least 2 values");
  Descriptives d;
  d.n = static_cast<int>(x.size());
  d.mean = mean_of(x);
  d.sd = sd_of(x, d.mean);
  const double q = bm::quantile(bm::students_t(d.n - 1), 0.975);
  const double half = q * d.sd / std::sqrt(static_cast<double>(d.n));
  d.ci95_lower = d.mean - half;
  d.ci95_upper = d.mean + half;
  d.median = quantile(x, 0.5);
  d.q1 = quantile(x, 0.25);
  d.q3 = quantile(x, 0.75);
  return d;
}

double quantile(std::span<const double> data, double prob) {
  if (data.empty()) throw std::domain_error("quantile of no values");
  std::vector<double> x(data.begin(), data.end());
  std::sort(x.begin(), x.end());
  // R type 7: index h = (n - 1) p (0-based); (1 - f) x[floor h] + f x[ceil h], f = h - floor h.
  const double h = (static_cast<double>(x.size()) - 1) * prob;
  const double lo = std::floor(h);
  const size_t i = static_cast<size_t>(lo);
  const double f = h - lo;
  if (f == 0 || i + 1 >= x.size() || x[i + 1] == x[i]) return x[i];
  return (1 - f) * x[i] + f * x[i + 1];
}

ShapiroWilkResult shapiro_wilk(std::span<const double> data) {
  const int n = static_cast<int>(data.size());
  if (n < 3 || n > 5000) throw std::domain_error("Shapiro-Wilk needs 3 to 5000 values");
  std::vector<double> x(data.begin(), data.end());
  std::sort(x.begin(), x.end());
  const double range = x.back() - x.front();
  if (range < 1e-10) throw std::domain_error("Shapiro-Wilk: all values are identical");

  // Coefficients a_1..a_m (m = n/2) of the upper half, Royston's approximation.
  const int m = n / 2;
  std::vector<double> a(m + 1, 0.0);  // 1-based
  if (n == 3) {
    a[1] = std::sqrt(0.5);
  } else {
    static const double c1[6] = {0.0, 0.221157, -0.147981, -2.07119, 4.434685, -2.706056};
    static const double c2[6] = {0.0, 0.042981, -0.293762, -1.752461, 5.682633, -3.582633};
    const double an25 = n + 0.25;
    std::vector<double> q(m + 1);  // normal scores of the lower half (negative)
    double summ2 = 0;
    for (int i = 1; i <= m; ++i) {
      q[i] = bm::quantile(bm::normal(), (i - 0.375) / an25);
      summ2 += q[i] * q[i];
    }
    summ2 *= 2.0;
    const double ssumm2 = std::sqrt(summ2);
    const double rsn = 1.0 / std::sqrt(static_cast<double>(n));
    const double a1 = polynomial(c1, 6, rsn) - q[1] / ssumm2;
    int first = 2;
    double fac;
    if (n > 5) {
      first = 3;
      const double a2 = -q[2] / ssumm2 + polynomial(c2, 6, rsn);
      fac = std::sqrt((summ2 - 2.0 * q[1] * q[1] - 2.0 * q[2] * q[2]) /
                      (1.0 - 2.0 * a1 * a1 - 2.0 * a2 * a2));
      a[2] = a2;
    } else {
      fac = std::sqrt((summ2 - 2.0 * q[1] * q[1]) / (1.0 - 2.0 * a1 * a1));
    }
    a[1] = a1;
    for (int i = first; i <= m; ++i) a[i] = -q[i] / fac;
  }

  // W is the squared correlation of the sorted data with the antisymmetric coefficients;
  // computing 1 - W directly keeps precision when W is close to 1.
  std::vector<double> coef(n, 0.0), xs(n);
  for (int i = 0; i < n; ++i) {
    const int j = n - 1 - i;
    if (i < j) coef[i] = -a[i + 1];
    else if (i > j) coef[i] = a[j + 1];
    xs[i] = x[i] / range;
  }
  const double ca = mean_of(coef), cx = mean_of(xs);
  double ssa = 0, ssx = 0, sax = 0;
  for (int i = 0; i < n; ++i) {
    const double da = coef[i] - ca, dx = xs[i] - cx;
    ssa += da * da;
    ssx += dx * dx;
    sax += da * dx;
  }
  const double root = std::sqrt(ssa * ssx);
  const double w1 = (root - sax) * (root + sax) / (ssa * ssx);  // 1 - W
  ShapiroWilkResult r;
  r.W = 1.0 - w1;

  if (n == 3) {  // exact
    constexpr double pi = 3.14159265358979323846;
    r.p = std::max(0.0, 6.0 / pi * (std::asin(std::sqrt(r.W)) - pi / 3.0));
    return r;
  }
  const double y = std::log(w1);
  const double ln_n = std::log(static_cast<double>(n));
  double mu, sigma, z;
  if (n <= 11) {
    static const double g[2] = {-2.273, 0.459};
    static const double c3[4] = {0.544, -0.39978, 0.025054, -6.714e-4};
    static const double c4[4] = {1.3822, -0.77857, 0.062767, -0.0020322};
    const double gamma = polynomial(g, 2, n);
    if (y >= gamma) {  // beyond the approximation: an "obviously" tiny p, as R returns
      r.p = 1e-99;
      return r;
    }
    z = -std::log(gamma - y);
    mu = polynomial(c3, 4, n);
    sigma = std::exp(polynomial(c4, 4, n));
  } else {
    static const double c5[4] = {-1.5861, -0.31082, -0.083751, 0.0038915};
    static const double c6[3] = {-0.4803, -0.082676, 0.0030302};
    z = y;
    mu = polynomial(c5, 4, ln_n);
    sigma = std::exp(polynomial(c6, 3, ln_n));
  }
  r.p = bm::cdf(bm::complement(bm::normal(mu, sigma), z));
  return r;
}

PairedTResult paired_t(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) throw std::invalid_argument("paired_t: samples differ in size");
  if (a.size() < 2) throw std::domain_error("paired t-test needs at least 2 pairs");
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  const double m = mean_of(d), s = sd_of(d, m);
  const double se = s / std::sqrt(static_cast<double>(d.size()));
  if (!(se > 10 * std::numeric_limits<double>::epsilon() * std::fabs(m)))
    throw std::domain_error("paired t-test: differences are constant");
  PairedTResult r;
  r.t = m / se;
  r.df = static_cast<double>(d.size() - 1);
  r.p = t_two_sided_p(r.t, r.df);
  r.mean_diff = m;
  r.se = se;
  const double q = bm::quantile(bm::students_t(r.df), 0.975);
  r.ci95_lower = m - q * se;
  r.ci95_upper = m + q * se;
  r.d_z = m / s;
  const double root_n = std::sqrt(static_cast<double>(d.size()));
  r.d_z_ci95_lower = noncentrality_for(r.t, r.df, 0.975) / root_n;
  r.d_z_ci95_upper = noncentrality_for(r.t, r.df, 0.025) / root_n;
  return r;
}

double f_upper_p(double F, double df1, double df2) {
  return bm::cdf(bm::complement(bm::fisher_f(df1, df2), F));
}

RmEffectResult rm_effect(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& C) {
  const Scores s = contrast_scores(Y, C);
  const double n = static_cast<double>(Y.rows()), q = static_cast<double>(C.cols());
  RmEffectResult r;
  r.ss_effect = n * s.mean.squaredNorm();
  r.ss_error = s.centred.squaredNorm();
  r.df1 = q;
  r.df2 = q * (n - 1);
  if (!(r.ss_error > 1e-14 * (r.ss_effect + Y.squaredNorm())))
    throw std::domain_error("repeated-measures ANOVA: zero error variance");
  r.F = (r.ss_effect / r.df1) / (r.ss_error / r.df2);
  r.p = f_upper_p(r.F, r.df1, r.df2);
  r.pes = r.ss_effect / (r.ss_effect + r.ss_error);
  return r;
}

SphericityResult sphericity(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& C) {
  // With n - 1 < q the q x q error SSP matrix has rank n - 1: its determinant (hence W) is
  // rounding noise and the epsilons are undefined. R's mauchly.test returns W = NaN, p = NA
  // and car/afex give NA epsilons; refuse instead of returning noise.
  if (Y.rows() - 1 < C.cols())
    throw std::domain_error(fmt::format(
        "with {} subjects the {}x{} error matrix has rank {} < {}; at least {} subjects are "
        "needed (R gives NA)", Y.rows(), C.cols(), C.cols(), Y.rows() - 1, C.cols(),
        C.cols() + 1));
  const Scores s = contrast_scores(Y, C);
  const Eigen::MatrixXd E = s.centred.transpose() * s.centred;  // error SSP, q x q
  const double p = static_cast<double>(C.cols());
  const double dfe = static_cast<double>(Y.rows() - 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(E, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd lambda = eig.eigenvalues();
  const double tr = lambda.sum();
  if (!(tr > 0)) throw std::domain_error("sphericity: zero error variance");
  SphericityResult r;
  // Mauchly: log W = log det(E) - p log(tr(E) / p); chi-square approximation with the
  // second-order term, as stats:::mauchly.test.SSD.
  double log_det = 0;
  for (int i = 0; i < lambda.size(); ++i) log_det += std::log(std::max(lambda[i], 0.0));
  const double logW = log_det - p * std::log(tr / p);
  r.mauchly_W = std::exp(logW);
  const double rho = 1.0 - (2 * p * p + p + 2) / (6 * p * dfe);
  const double k = static_cast<double>(C.rows());  // R's "3 * p" term (see the header)
  const double w2 = (p + 2) * (p - 1) * (p - 2) * (2 * p * p * p + 6 * p * p + 3 * k + 2) /
                    (288 * std::pow(dfe * p * rho, 2));
  const double z = -dfe * rho * logW;
  const double f = p * (p + 1) / 2 - 1;
  if (std::isfinite(z) && f > 0) {
    const double pr1 = bm::cdf(bm::complement(bm::chi_squared(f), z));
    const double pr2 = bm::cdf(bm::complement(bm::chi_squared(f + 4), z));
    r.mauchly_p = pr1 + w2 * (pr2 - pr1);
  } else {  // q = 1 (nothing to test) or a singular error matrix
    r.mauchly_p = std::numeric_limits<double>::quiet_NaN();
  }
  double sum2 = 0;
  for (int i = 0; i < lambda.size(); ++i)
    if (lambda[i] > 0) sum2 += lambda[i] * lambda[i];
  r.gg_epsilon = (tr / p) * (tr / p) / (sum2 / p);
  r.hf_epsilon = ((dfe + 1) * p * r.gg_epsilon - 2) / (p * (dfe - p * r.gg_epsilon));
  return r;
}

Eigen::VectorXd midranks(std::span<const double> x) {
  const size_t n = x.size();
  std::vector<size_t> idx(n);
  std::iota(idx.begin(), idx.end(), size_t{0});
  std::stable_sort(idx.begin(), idx.end(), [&](size_t i, size_t j) { return x[i] < x[j]; });
  Eigen::VectorXd r(static_cast<Eigen::Index>(n));
  for (size_t i = 0; i < n;) {
    size_t j = i;
    while (j + 1 < n && x[idx[j + 1]] == x[idx[i]]) ++j;
    const double rank = 0.5 * static_cast<double>(i + j) + 1.0;
    for (size_t k = i; k <= j; ++k) r[static_cast<Eigen::Index>(idx[k])] = rank;
    i = j + 1;
  }
  return r;
}

namespace {
// sum over tie groups of (t^3 - t), for sorted-able ranks
double tie_term(const Eigen::VectorXd& ranks) {
  std::vector<double> r(ranks.data(), ranks.data() + ranks.size());
  std::sort(r.begin(), r.end());
  double s = 0;
  for (size_t i = 0; i < r.size();) {
    size_t j = i;
    while (j < r.size() && r[j] == r[i]) ++j;
    const double t = static_cast<double>(j - i);
    s += t * t * t - t;
    i = j;
  }
  return s;
}
}  // namespace

FriedmanResult friedman(const Eigen::MatrixXd& Y) {
  const Eigen::Index n = Y.rows(), k = Y.cols();
  if (n < 2 || k < 2) throw std::domain_error("Friedman test needs at least 2 subjects and groups");
  if (!Y.allFinite()) throw std::domain_error("data are not finite");
  Eigen::VectorXd rank_sums = Eigen::VectorXd::Zero(k);
  double ties = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::VectorXd row = Y.row(i).transpose();
    Eigen::VectorXd r = midranks(std::span<const double>(row.data(), static_cast<size_t>(k)));
    rank_sums += r;
    ties += tie_term(r);
  }
  const double dn = static_cast<double>(n), dk = static_cast<double>(k);
  const double denom = dn * dk * (dk + 1) - ties / (dk - 1);
  if (!(denom > 0)) throw std::domain_error("Friedman test: every subject rated all groups equal");
  const double centre = dn * (dk + 1) / 2;
  FriedmanResult r;
  r.chisq = 12.0 * (rank_sums.array() - centre).square().sum() / denom;
  r.df = dk - 1;
  r.p = bm::cdf(bm::complement(bm::chi_squared(r.df), r.chisq));
  r.kendall_W = r.chisq / (dn * (dk - 1));
  r.n = static_cast<int>(n);
  return r;
}

double psignrank(double q, int n) {
  const double total = n * (n + 1) / 2.0;
  const double x = std::floor(q + 1e-7);
  if (x < 0) return 0.0;
  if (x >= total) return 1.0;
  // counts[s]: subsets of {1..n} with sum s (exact in double below 2^53, i.e. n <= 52).
  std::vector<double> counts(static_cast<size_t>(total) + 1, 0.0);
  counts[0] = 1;
  int top = 0;
  for (int k = 1; k <= n; ++k) {
    top += k;
    for (int s = top; s >= k; --s) counts[static_cast<size_t>(s)] += counts[static_cast<size_t>(s - k)];
  }
  const double scale = std::ldexp(1.0, -n);
  double p = 0;
  if (x <= total / 2) {
    for (int s = 0; s <= static_cast<int>(x); ++s) p += counts[static_cast<size_t>(s)];
    return p * scale;
  }
  for (int s = static_cast<int>(x) + 1; s <= static_cast<int>(total); ++s) p += counts[static_cast<size_t>(s)];
  return 1.0 - p * scale;
}

SignedRankResult wilcoxon_signed_rank(std::span<const double> a, std::span<const double> b, bool allow_exact) {
  if (a.size() != b.size()) throw std::invalid_argument("wilcoxon: samples differ in size");
  std::vector<double> d, absd;
  for (size_t i = 0; i < a.size(); ++i) {
    const double v = a[i] - b[i];
    if (!std::isfinite(v)) throw std::domain_error("data are not finite");
    if (v != 0) {
      d.push_back(v);
      absd.push_back(std::fabs(v));
    }
  }
  if (d.empty()) throw std::domain_error("Wilcoxon signed-rank test: all differences are zero");
  const Eigen::VectorXd r = midranks(absd);
  SignedRankResult out;
  out.n = static_cast<int>(d.size());
  out.n_pairs = static_cast<int>(a.size());
  for (size_t i = 0; i < d.size(); ++i)
    if (d[i] > 0) out.V += r[static_cast<Eigen::Index>(i)];
  const double n = static_cast<double>(d.size());
  const double centred = out.V - n * (n + 1) / 4;
  const double ties = tie_term(r);
  const double sigma = std::sqrt(n * (n + 1) * (2 * n + 1) / 24 - ties / 48);
  const double correction = centred > 0 ? 0.5 : (centred < 0 ? -0.5 : 0.0);
  out.z = (centred - correction) / sigma;
  out.r = out.z / std::sqrt(static_cast<double>(out.n_pairs));
  const bool zeros = d.size() != a.size();
  out.exact = allow_exact && out.n < 50 && ties == 0 && !zeros;
  if (out.exact) {
    const double total = n * (n + 1) / 2;
    out.p = std::min(1.0, 2.0 * psignrank(std::min(out.V, total - out.V), out.n));
  } else {
    out.p = std::min(1.0, normal_two_sided_p(out.z));
  }
  return out;
}

Eigen::MatrixXd effect_contrasts(const std::vector<int>& levels, const std::vector<int>& factors) {
  Eigen::MatrixXd C = Eigen::MatrixXd::Ones(1, 1);
  for (size_t f = 0; f < levels.size(); ++f) {
    const int L = levels[f];
    if (L < 2) throw std::invalid_argument("effect_contrasts: a factor needs 2 levels");
    Eigen::MatrixXd M;
    if (std::find(factors.begin(), factors.end(), static_cast<int>(f)) != factors.end()) {
      M = Eigen::MatrixXd::Zero(L, L - 1);  // Helmert: level j + 1 against the mean of the first j
      for (int j = 0; j < L - 1; ++j) {
        for (int i = 0; i <= j; ++i) M(i, j) = 1;
        M(j + 1, j) = -(j + 1);
        M.col(j).normalize();
      }
    } else {
      M = Eigen::MatrixXd::Constant(L, 1, 1.0 / std::sqrt(static_cast<double>(L)));
    }
    Eigen::MatrixXd K(C.rows() * M.rows(), C.cols() * M.cols());  // Kronecker C (x) M
    for (Eigen::Index i = 0; i < C.rows(); ++i)
      for (Eigen::Index j = 0; j < C.cols(); ++j) K.block(i * M.rows(), j * M.cols(), M.rows(), M.cols()) = C(i, j) * M;
    C = std::move(K);
  }
  return C;
}

std::vector<ArtResult> art_anova(const Eigen::MatrixXd& Y, const std::vector<int>& levels,
                                 const std::vector<std::vector<int>>& effects) {
  const Eigen::Index n = Y.rows(), k = Y.cols();
  int cells = 1;
  for (int L : levels) cells *= L;
  if (cells != k) throw std::invalid_argument("art_anova: Y's columns are not the design's cells");
  if (n < 2) throw std::domain_error("needs at least 2 subjects");
  if (!Y.allFinite()) throw std::domain_error("data are not finite");
  const int F = static_cast<int>(levels.size());
  // Cell index -> level of each factor (row-major, last factor fastest).
  std::vector<std::vector<int>> lv(static_cast<size_t>(k), std::vector<int>(static_cast<size_t>(F)));
  for (int c = 0; c < k; ++c)
    for (int f = F - 1, rest = c; f >= 0; --f) {
      lv[static_cast<size_t>(c)][static_cast<size_t>(f)] = rest % levels[static_cast<size_t>(f)];
      rest /= levels[static_cast<size_t>(f)];
    }
  // Everything is scaled by n * k and computed from sums, so that integer data (ratings) give
  // exact integers and their ties stay exact; ranks do not depend on the scale.
  const Eigen::RowVectorXd cell_sum = Y.colwise().sum();  // n * cell mean
  const double nk = static_cast<double>(n * k);
  // n * k * (marginal mean over the factors in S) at cell c: (k / m_S) * sum of the cell sums
  // in c's margin, m_S = number of cells in a margin.
  auto margin = [&](const std::vector<int>& S, int c) {
    double sum = 0;
    int m = 0;
    for (int c2 = 0; c2 < k; ++c2) {
      bool same = true;
      for (int f : S) same = same && lv[static_cast<size_t>(c2)][static_cast<size_t>(f)] == lv[static_cast<size_t>(c)][static_cast<size_t>(f)];
      if (same) sum += cell_sum[c2], ++m;
    }
    return static_cast<double>(k / m) * sum;
  };
  // The pooled ANOVA of ranks uses the orthonormal contrasts of every effect.
  std::vector<std::vector<int>> all;  // every non-empty subset of factors
  for (int mask = 1; mask < (1 << F); ++mask) {
    std::vector<int> s;
    for (int f = 0; f < F; ++f)
      if (mask & (1 << f)) s.push_back(f);
    all.push_back(std::move(s));
  }
  Eigen::MatrixXd Q(k, k - 1);
  std::vector<std::pair<Eigen::Index, Eigen::Index>> span_of;  // columns of each of `all`
  Eigen::Index col = 0;
  for (const auto& s : all) {
    const Eigen::MatrixXd C = effect_contrasts(levels, s);
    Q.middleCols(col, C.cols()) = C;
    span_of.emplace_back(col, C.cols());
    col += C.cols();
  }
  std::vector<ArtResult> out;
  for (const auto& E : effects) {
    // Effect estimate at each cell by inclusion-exclusion over the subsets of E.
    Eigen::RowVectorXd est = Eigen::RowVectorXd::Zero(k);
    const int e = static_cast<int>(E.size());
    for (int mask = 0; mask < (1 << e); ++mask) {
      std::vector<int> S;
      for (int i = 0; i < e; ++i)
        if (mask & (1 << i)) S.push_back(E[static_cast<size_t>(i)]);
      const double sign = ((e - static_cast<int>(S.size())) % 2) ? -1.0 : 1.0;
      for (int c = 0; c < k; ++c) est[c] += sign * margin(S, c);
    }
    Eigen::MatrixXd A(n, k);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index c = 0; c < k; ++c) A(i, c) = nk * Y(i, c) - static_cast<double>(k) * cell_sum[c] + est[c];
    const Eigen::VectorXd ranks = midranks(std::span<const double>(A.data(), static_cast<size_t>(A.size())));
    const Eigen::MatrixXd R = Eigen::Map<const Eigen::MatrixXd>(ranks.data(), n, k);
    const Eigen::MatrixXd D = R * Q;
    const Eigen::RowVectorXd mean = D.colwise().mean();
    const double ss_res = (D.rowwise() - mean).squaredNorm();
    auto it = std::find(all.begin(), all.end(), E);
    if (it == all.end()) throw std::invalid_argument("art_anova: unknown effect");
    const auto [c0, q] = span_of[static_cast<size_t>(it - all.begin())];
    const double ss = static_cast<double>(n) * mean.segment(c0, q).squaredNorm();
    ArtResult r;
    r.df1 = static_cast<double>(q);
    r.df2 = static_cast<double>((n - 1) * (k - 1));
    if (!(ss_res > 1e-12 * (ss + R.squaredNorm())))
      throw std::domain_error("aligned rank transform ANOVA: zero residual variance");
    r.F = (ss / r.df1) / (ss_res / r.df2);
    r.p = f_upper_p(r.F, r.df1, r.df2);
    r.pes = ss / (ss + ss_res);
    out.push_back(r);
  }
  return out;
}

}  // namespace nudge::stats
