#pragma once
// Statistical tests used by the study analysis, each matching the R function named beside it.
// Functions throw std::domain_error when a test is undefined for the data (too few values,
// constant data, zero error variance); analyze() turns that into a warning and null values.
#include <span>
#include <vector>

#include <Eigen/Core>

namespace nudge::stats {

struct Descriptives {
  double mean = 0, sd = 0, ci95_lower = 0, ci95_upper = 0;  // t-based 95% CI of the mean
  int n = 0;
  double median = 0, q1 = 0, q3 = 0;  // quartiles as R's quantile(type = 7); IQR = q3 - q1
};
Descriptives describe(std::span<const double> x);  // needs n >= 2

// The p-quantile of x as R's quantile(x, p, type = 7) (linear between order statistics).
double quantile(std::span<const double> x, double p);

struct ShapiroWilkResult {
  double W = 0, p = 0;
};
// Royston (1995), algorithm AS R94, as stats::shapiro.test: 3 <= n <= 5000.
ShapiroWilkResult shapiro_wilk(std::span<const double> x);

struct PairedTResult {
  double t = 0, df = 0, p = 0;                                   // two-sided, on a - b
  double mean_diff = 0, se = 0, ci95_lower = 0, ci95_upper = 0;  // t.test(paired)$conf.int
  // Cohen's d_z = mean / sd of the differences; its 95% CI from the noncentral t
  // distribution (the ncp whose upper / lower 2.5% point is t, divided by sqrt(n)).
  double d_z = 0, d_z_ci95_lower = 0, d_z_ci95_upper = 0;
};
PairedTResult paired_t(std::span<const double> a, std::span<const double> b);

// Univariate repeated-measures test of one within-subject effect (as car::Anova / afex for a
// fully within design). Y is subjects x cells (complete data); the columns of `contrasts`
// (cells x q, full column rank) span the effect. Each effect gets its own error term.
struct RmEffectResult {
  double F = 0, df1 = 0, df2 = 0, p = 0, pes = 0;
  double ss_effect = 0, ss_error = 0;
};
RmEffectResult rm_effect(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& contrasts);

// Sphericity of the same effect: Mauchly's W and p, the
// Greenhouse-Geisser epsilon and the Huynh-Feldt epsilon as car computes it (Lecoutre's
// correction, ((dfe + 1) q eps_GG - 2) / (q (dfe - q eps_GG)), dfe = subjects - 1; may be > 1).
// Mauchly's p uses the chi-square approximation with Anderson's second-order term, written
// exactly as R has it (stats::mauchly.test and car agree): its factor (2q^3 + 6q^2 + 3k + 2)
// takes the number of cells k where the textbook has q; we follow R so numbers match afex.
// Throws std::domain_error when subjects - 1 < q (rank-deficient error matrix; R gives NA).
struct SphericityResult {
  double mauchly_W = 0, mauchly_p = 0, gg_epsilon = 1, hf_epsilon = 1;
};
SphericityResult sphericity(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& contrasts);

// Upper-tail p of F(df1 * eps, df2 * eps) at F (epsilon-corrected p).
double f_upper_p(double F, double df1, double df2);

struct FriedmanResult {
  double chisq = 0, df = 0, p = 0, kendall_W = 0;  // tie-corrected, as stats::friedman.test
  int n = 0;
};
FriedmanResult friedman(const Eigen::MatrixXd& Y);  // rows: blocks (subjects), cols: groups

// Wilcoxon signed-rank test of a - b as R's wilcox.test(a, b, paired = TRUE): zero
// differences dropped; the exact p (psignrank) when fewer than 50 differences remain and
// there are neither ties nor zeros, else the normal approximation with R's tie and continuity
// corrections. z is always that approximation's statistic; r = z / sqrt(n_pairs).
struct SignedRankResult {
  double V = 0, z = 0, p = 0;
  int n = 0;          // pairs left after dropping zero differences
  int n_pairs = 0;    // all pairs
  bool exact = false;
  double r = 0;
};
SignedRankResult wilcoxon_signed_rank(std::span<const double> a, std::span<const double> b,
                                      bool allow_exact = true);

// P(V <= q) of the signed-rank statistic of n differences without ties, as R's psignrank.
double psignrank(double q, int n);

// Orthonormal contrasts (cells x q) of one effect of a fully crossed within design: `levels`
// holds each factor's number of levels (cells in row-major order, last factor fastest),
// `factors` the factors of the effect. Kronecker products of normalised Helmert contrasts
// (factors in the effect) and normalised ones (the others).
Eigen::MatrixXd effect_contrasts(const std::vector<int>& levels, const std::vector<int>& factors);

// Aligned rank transform ANOVA (Wobbrock et al. 2011, as ARTool's art(y ~ A*B*... +
// Error(subject))) of a fully crossed within design, Y subjects x cells. For each effect the
// responses are aligned (cell residual + that effect's estimate from the cell means), ranked
// over all values (midranks), and the full factorial ANOVA of the ranks tests the effect
// against the pooled within-subject residual, df2 = (n - 1)(cells - 1). pes = SS / (SS + SSres).
struct ArtResult {
  double F = 0, df1 = 0, df2 = 0, p = 0, pes = 0;
};
std::vector<ArtResult> art_anova(const Eigen::MatrixXd& Y, const std::vector<int>& levels,
                                 const std::vector<std::vector<int>>& effects);

// Midranks (ties get the mean of their ranks), as R's rank(ties.method = "average").
Eigen::VectorXd midranks(std::span<const double> x);

}  // namespace nudge::stats
