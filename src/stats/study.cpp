#include "nudge/stats/study.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <fmt/format.h>

namespace nudge::stats {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Runs one test; if it is undefined for these data, records why and returns the fallback
// (all NaN) so that the JSON shows null instead of a wrong number.
template <typename T, typename F>
T attempt(std::vector<std::string>& warnings, const std::string& what, F&& run, T fallback) {
  try {
    return run();
  } catch (const std::exception& e) {  // std::domain_error and Boost.Math's errors
    warnings.push_back(fmt::format("{}: not computed ({})", what, e.what()));
    return fallback;
  }
}

const RmEffectResult kNaNEffect{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};

// Cell contrasts over (S+PV, S+VV, T+PV, T+VV).
Eigen::MatrixXd effect_contrast(int effect) {
  static const double c[3][4] = {{1, 1, -1, -1}, {1, -1, 1, -1}, {1, -1, -1, 1}};
  Eigen::MatrixXd m(4, 1);
  for (int i = 0; i < 4; ++i) m(i, 0) = c[effect][i];
  return m;
}
Eigen::MatrixXd condition_contrasts() {
  Eigen::MatrixXd m(4, 3);
  for (int e = 0; e < 3; ++e) m.col(e) = effect_contrast(e);
  return m;
}

std::span<const double> column(const Eigen::MatrixXd& Y, int c) {
  return {Y.col(c).data(), static_cast<size_t>(Y.rows())};
}

MetricStats analyze_metric(const Eigen::MatrixXd& Y, std::string_view metric,
                           std::vector<std::string>& w) {
  MetricStats m;
  for (int c = 0; c < kNumConditions; ++c) {
    const std::string where = fmt::format("{} {}", metric, kConditions[c]);
    m.descriptives[c] = attempt(w, where + " descriptives", [&] { return describe(column(Y, c)); },
                                Descriptives{kNaN, kNaN, kNaN, kNaN, static_cast<int>(Y.rows())});
    m.shapiro[c] = attempt(w, where + " Shapiro-Wilk", [&] { return shapiro_wilk(column(Y, c)); },
                           ShapiroWilkResult{kNaN, kNaN});
  }
  for (int e = 0; e < 3; ++e)
    m.anova_2way[e] = attempt(w, fmt::format("{} two-way ANOVA {}", metric, kEffects[e]),
                              [&] { return rm_effect(Y, effect_contrast(e)); }, kNaNEffect);

  OneWayAnova& a = m.anova_1way;
  const Eigen::MatrixXd C = condition_contrasts();
  a.uncorrected = attempt(w, fmt::format("{} one-way ANOVA", metric),
                          [&] { return rm_effect(Y, C); }, kNaNEffect);
  a.sphericity = attempt(w, fmt::format("{} one-way ANOVA: Mauchly's test and the GG/HF "
                                     "corrections", metric),
                         [&] { return sphericity(Y, C); },
                         SphericityResult{kNaN, kNaN, kNaN, kNaN});
  const double F = a.uncorrected.F, df1 = a.uncorrected.df1, df2 = a.uncorrected.df2;
  const double gg = a.sphericity.gg_epsilon;
  const double hf = std::isnan(a.sphericity.hf_epsilon) ? kNaN  // std::min would give 1
                                                        : std::min(1.0, a.sphericity.hf_epsilon);
  a.gg_df1 = gg * df1;
  a.gg_df2 = gg * df2;
  a.hf_df1 = hf * df1;
  a.hf_df2 = hf * df2;
  a.gg_p = a.hf_p = kNaN;
  if (std::isfinite(gg)) {  // else the warning above already says why; no second warning
    a.gg_p = attempt(w, fmt::format("{} one-way ANOVA GG p", metric),
                     [&] { return f_upper_p(F, a.gg_df1, a.gg_df2); }, kNaN);
    a.hf_p = attempt(w, fmt::format("{} one-way ANOVA HF p", metric),
                     [&] { return f_upper_p(F, a.hf_df1, a.hf_df2); }, kNaN);
  } else if (std::isfinite(a.uncorrected.p)) {
    w.push_back(fmt::format("{} one-way ANOVA: sphericity could not be tested, so the "
                            "uncorrected F test is reported (as afex does)", metric));
  }
  a.gg_reported = a.sphericity.mauchly_p < 0.05;

  for (size_t k = 0; k < kPairs.size(); ++k) {
    const int i = kPairs[k][0], j = kPairs[k][1];  // not bindings: lambdas capture them
    PairTest& t = m.posthoc[k];
    t.a = i;
    t.b = j;
    t.test = attempt(w, fmt::format("{} paired t-test {} - {}", metric, kConditions[i], kConditions[j]),
                     [&] { return paired_t(column(Y, i), column(Y, j)); },
                     PairedTResult{kNaN, static_cast<double>(Y.rows() - 1), kNaN});
    t.p_bonf = std::min(1.0, 6.0 * t.test.p);
    if (std::isnan(t.test.p)) t.p_bonf = kNaN;
  }
  return m;
}

// Subjects in order of first appearance.
template <typename Rows>
std::vector<std::string> subject_order(const Rows& rows) {
  std::vector<std::string> order;
  std::set<std::string> seen;
  for (const auto& r : rows)
    if (seen.insert(r.subject).second) order.push_back(r.subject);
  return order;
}

std::string list_of(const std::vector<int>& v) { return fmt::format("{}", fmt::join(v, ", ")); }

LikertStats analyze_likert(const Likert& likert, const std::set<std::string>& trial_subjects,
                           std::vector<std::string>& w) {
  std::map<std::string, std::array<std::optional<int>, 4>> cells;
  for (const auto& r : likert.rows) cells[r.subject][r.condition] = r.rating;
  LikertStats out;
  for (const auto& s : subject_order(likert.rows)) {
    const auto& c = cells[s];
    std::vector<std::string> lacking;
    for (int k = 0; k < kNumConditions; ++k)
      if (!c[k]) lacking.emplace_back(kConditions[k]);
    if (!lacking.empty()) {
      w.push_back(fmt::format("{}: subject {} has no rating for {}; excluded from the rating "
                              "analyses", likert.source, s, fmt::join(lacking, ", ")));
      continue;
    }
    if (!trial_subjects.count(s))
      w.push_back(fmt::format("{}: subject {} has ratings but no complete trials", likert.source, s));
    out.subjects.push_back(s);
  }
  if (out.subjects.size() < 3)
    throw InputError(fmt::format("{}: fewer than 3 subjects rated all four conditions",
                                 likert.source));
  Eigen::MatrixXd Y(static_cast<Eigen::Index>(out.subjects.size()), 4);
  for (size_t i = 0; i < out.subjects.size(); ++i)
    for (int k = 0; k < 4; ++k) Y(static_cast<Eigen::Index>(i), k) = *cells[out.subjects[i]][k];

  for (int c = 0; c < kNumConditions; ++c) {
    out.descriptives[c] = describe(column(Y, c));
    std::vector<double> v(column(Y, c).begin(), column(Y, c).end());
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    out.median[c] = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }
  out.friedman = attempt(w, "likert Friedman test", [&] { return friedman(Y); },
                         FriedmanResult{kNaN, 3, kNaN, kNaN, static_cast<int>(Y.rows())});
  for (size_t k = 0; k < kPairs.size(); ++k) {
    const int i = kPairs[k][0], j = kPairs[k][1];
    RankPairTest& t = out.posthoc[k];
    t.a = i;
    t.b = j;
    t.test = attempt(w, fmt::format("likert Wilcoxon test {} - {}", kConditions[i], kConditions[j]),
                     [&] { return wilcoxon_signed_rank(column(Y, i), column(Y, j)); },
                     SignedRankResult{kNaN, kNaN, kNaN, 0});
    t.p_bonf = std::isnan(t.test.p) ? kNaN : std::min(1.0, 6.0 * t.test.p);
  }
  return out;
}

}  // namespace

StudyStats analyze(const Trials& trials, const std::optional<Likert>& likert,
                   const std::optional<Preferences>& preferences) {
  StudyStats out;
  auto& w = out.warnings;

  // Cells: subject -> condition -> repetition -> row.
  std::map<std::string, std::array<std::map<int, const TrialRow*>, 4>> cells;
  std::array<std::set<int>, 4> reps_seen;
  for (const auto& r : trials.rows) {
    cells[r.subject][r.condition][r.repetition] = &r;
    reps_seen[r.condition].insert(r.repetition);
  }
  for (const auto& s : subject_order(trials.rows)) {
    const auto& c = cells[s];
    std::vector<std::string> lacking;
    for (int k = 0; k < kNumConditions; ++k)
      if (c[k].empty()) lacking.emplace_back(kConditions[k]);
    if (!lacking.empty()) {
      w.push_back(fmt::format("{}: subject {} has no trials in {}; excluded from all trial "
                              "analyses", trials.source, s, fmt::join(lacking, ", ")));
      out.excluded.push_back(s);
      continue;
    }
    for (int k = 0; k < kNumConditions; ++k) {
      std::vector<int> missing;
      for (int rep : reps_seen[k])
        if (!c[k].count(rep)) missing.push_back(rep);
      if (!missing.empty())
        w.push_back(fmt::format("{}: subject {}, {}: repetition {} missing; the mean of the "
                                "remaining {} is used", trials.source, s, kConditions[k],
                                list_of(missing), c[k].size()));
    }
    out.subjects.push_back(s);
  }
  if (out.subjects.size() < 3)
    throw InputError(fmt::format("{}: fewer than 3 subjects have trials in all four conditions",
                                 trials.source));

  // Per-subject means of the repetitions, one matrix (subjects x conditions) per metric.
  const auto n = static_cast<Eigen::Index>(out.subjects.size());
  std::array<Eigen::MatrixXd, 3> Y{Eigen::MatrixXd(n, 4), Eigen::MatrixXd(n, 4),
                                   Eigen::MatrixXd(n, 4)};
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = 0; k < kNumConditions; ++k) {
      const auto& reps = cells[out.subjects[static_cast<size_t>(i)]][k];
      double t = 0, l = 0, a = 0;
      for (const auto& [rep, row] : reps) {
        t += row->time_s;
        l += row->length_m;
        a += row->angle_rad;
      }
      const double cnt = static_cast<double>(reps.size());
      Y[0](i, k) = t / cnt;
      Y[1](i, k) = l / cnt;
      Y[2](i, k) = a / cnt;
    }
  for (int m = 0; m < 3; ++m) out.metrics[m] = analyze_metric(Y[m], kMetrics[m], w);

  const std::set<std::string> used(out.subjects.begin(), out.subjects.end());
  if (likert) out.likert = analyze_likert(*likert, used, w);
  if (preferences) {
    std::array<int, 4> counts{};
    for (const auto& r : preferences->rows) {
      ++counts[r.preferred];
      if (!used.count(r.subject))
        w.push_back(fmt::format("{}:{}: subject {} has no complete trials (preference counted)",
                                preferences->source, r.line, r.subject));
    }
    out.preferences = counts;
  }
  return out;
}

// ------------------------------------------------------------------------------- JSON

namespace {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json to_json(const Descriptives& d) {
  return {{"mean", num(d.mean)}, {"sd", num(d.sd)}, {"ci95_lower", num(d.ci95_lower)},
          {"ci95_upper", num(d.ci95_upper)}, {"n", d.n}};
}

nlohmann::json to_json(const RmEffectResult& r) {
  return {{"F", num(r.F)}, {"df1", num(r.df1)}, {"df2", num(r.df2)}, {"p", num(r.p)},
          {"pes", num(r.pes)}, {"ss_effect", num(r.ss_effect)}, {"ss_error", num(r.ss_error)}};
}

nlohmann::json to_json(const MetricStats& m) {
  nlohmann::json j;
  for (int c = 0; c < kNumConditions; ++c) {
    const std::string cond(kConditions[c]);
    j["descriptives"][cond] = to_json(m.descriptives[c]);
    j["shapiro"][cond] = {{"W", num(m.shapiro[c].W)}, {"p", num(m.shapiro[c].p)}};
  }
  for (int e = 0; e < 3; ++e) j["anova_2way"][std::string(kEffects[e])] = to_json(m.anova_2way[e]);
  const OneWayAnova& a = m.anova_1way;
  nlohmann::json one = to_json(a.uncorrected);
  one["mauchly"] = {{"W", num(a.sphericity.mauchly_W)}, {"p", num(a.sphericity.mauchly_p)}};
  one["gg"] = {{"epsilon", num(a.sphericity.gg_epsilon)}, {"df1", num(a.gg_df1)},
               {"df2", num(a.gg_df2)}, {"p", num(a.gg_p)}};
  one["hf"] = {{"epsilon", num(a.sphericity.hf_epsilon)}, {"df1", num(a.hf_df1)},
               {"df2", num(a.hf_df2)}, {"p", num(a.hf_p)}};
  one["reported"] = {{"correction", a.gg_reported ? "GG" : "none"}, {"F", num(a.uncorrected.F)},
                     {"df1", num(a.reported_df1())}, {"df2", num(a.reported_df2())},
                     {"p", num(a.reported_p())}, {"text", format_F(a)}};
  j["anova_1way"] = one;
  j["posthoc"] = nlohmann::json::array();
  for (const auto& t : m.posthoc)
    j["posthoc"].push_back({{"a", kConditions[t.a]}, {"b", kConditions[t.b]}, {"t", num(t.test.t)},
                            {"df", num(t.test.df)}, {"p", num(t.test.p)},
                            {"p_bonf", num(t.p_bonf)}});
  return j;
}

}  // namespace

nlohmann::json to_json(const StudyStats& s) {
  nlohmann::json j;
  j["units"] = {{"time", "s"}, {"length", "m"}, {"angle", "rad"}};
  for (int m = 0; m < 3; ++m) j["metrics"][std::string(kMetrics[m])] = to_json(s.metrics[m]);
  if (s.likert) {
    const LikertStats& l = *s.likert;
    nlohmann::json lj;
    for (int c = 0; c < kNumConditions; ++c) {
      lj["descriptives"][std::string(kConditions[c])] = to_json(l.descriptives[c]);
      lj["descriptives"][std::string(kConditions[c])]["median"] = num(l.median[c]);
    }
    const FriedmanResult& f = l.friedman;
    lj["friedman"] = {{"chisq", num(f.chisq)}, {"df", num(f.df)}, {"p", num(f.p)},
                      {"kendall_W", num(f.kendall_W)}, {"n", f.n},
                      {"text", format_chisq(f.chisq, f.df, f.p)}};
    lj["posthoc"] = nlohmann::json::array();
    for (const auto& t : l.posthoc)
      lj["posthoc"].push_back({{"a", kConditions[t.a]}, {"b", kConditions[t.b]},
                               {"V", num(t.test.V)}, {"z", num(t.test.z)}, {"p", num(t.test.p)},
                               {"p_bonf", num(t.p_bonf)}, {"n", t.test.n}});
    lj["n_subjects"] = l.subjects.size();
    lj["subjects"] = l.subjects;
    j["likert"] = lj;
  }
  if (s.preferences)
    for (int c = 0; c < kNumConditions; ++c)
      j["preferences"][std::string(kConditions[c])] = (*s.preferences)[c];
  j["n_subjects"] = s.subjects.size();
  j["subjects"] = s.subjects;
  j["excluded_subjects"] = s.excluded;
  j["warnings"] = s.warnings;
  return j;
}

// ------------------------------------------------------------------------------- text

std::string format_p(double p) {
  if (std::isnan(p)) return "p = n/a";
  return p < 0.001 ? std::string("p < 0.001") : fmt::format("p = {:.3f}", p);
}

std::string format_df(double df) {
  if (std::isnan(df)) return "n/a";
  if (std::fabs(df - std::round(df)) < 1e-9) return fmt::format("{}", std::lround(df));
  return fmt::format("{:.3f}", df);
}

std::string format_F(double F, double df1, double df2, double p) {
  return fmt::format("F({}, {}) = {:.3f}, {}", format_df(df1), format_df(df2), F, format_p(p));
}
std::string format_F(const RmEffectResult& r) { return format_F(r.F, r.df1, r.df2, r.p); }
std::string format_F(const OneWayAnova& a) {
  return format_F(a.uncorrected.F, a.reported_df1(), a.reported_df2(), a.reported_p());
}

std::string format_chisq(double chisq, double df, double p) {
  return fmt::format("χ²({}) = {:.3f}, {}", format_df(df), chisq, format_p(p));
}

std::string format_t(const PairedTResult& r) {
  return fmt::format("t({}) = {:.3f}, {}", format_df(r.df), r.t, format_p(r.p));
}

std::string summary_text(const StudyStats& s) {
  std::string out = fmt::format("{} subjects", s.subjects.size());
  if (!s.excluded.empty()) out += fmt::format(" ({} excluded)", s.excluded.size());
  out += "\n";
  static constexpr std::array<std::string_view, 3> units{"s", "m", "rad"};
  for (int m = 0; m < 3; ++m) {
    const MetricStats& ms = s.metrics[m];
    out += fmt::format("{} [{}]: means", kMetrics[m], units[m]);
    for (int c = 0; c < kNumConditions; ++c)
      out += fmt::format(" {} {:.3f}", kConditions[c], ms.descriptives[c].mean);
    out += "\n  two-way ANOVA:";
    for (int e = 0; e < 3; ++e)
      out += fmt::format(" {} {}{}", kEffects[e], format_F(ms.anova_2way[e]), e < 2 ? ";" : "");
    const OneWayAnova& a = ms.anova_1way;
    if (std::isnan(a.sphericity.mauchly_W))
      out += fmt::format("\n  one-way ANOVA: {} (uncorrected; Mauchly's test not computed)\n",
                         format_F(a));
    else
      out += fmt::format("\n  one-way ANOVA: {} ({}; Mauchly W = {:.3f}, {})\n", format_F(a),
                         a.gg_reported ? "Greenhouse-Geisser corrected" : "sphericity assumed",
                         a.sphericity.mauchly_W, format_p(a.sphericity.mauchly_p));
    out += "  post hoc (Bonferroni):";
    for (const auto& t : ms.posthoc)
      out += fmt::format(" {} vs. {} {};", kConditions[t.a], kConditions[t.b], format_p(t.p_bonf));
    out.back() = '\n';
  }
  if (s.likert) {
    const FriedmanResult& f = s.likert->friedman;
    out += fmt::format("likert: Friedman {}, Kendall's W = {:.3f}\n  post hoc (Bonferroni):",
                       format_chisq(f.chisq, f.df, f.p), f.kendall_W);
    for (const auto& t : s.likert->posthoc)
      out += fmt::format(" {} vs. {} {};", kConditions[t.a], kConditions[t.b], format_p(t.p_bonf));
    out.back() = '\n';
  }
  if (s.preferences) {
    out += "preferred:";
    for (int c = 0; c < kNumConditions; ++c)
      out += fmt::format(" {} {}", kConditions[c], (*s.preferences)[c]);
    out += "\n";
  }
  for (const auto& w : s.warnings) out += fmt::format("warning: {}\n", w);
  return out;
}

}  // namespace nudge::stats
