#include "nudge/stats/study.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <fmt/format.h>

namespace nudge::stats {

std::vector<std::array<int, 2>> pairs(int k) {
  std::vector<std::array<int, 2>> out;
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j) out.push_back({i, j});
  return out;
}

const MeasureStats* StudyStats::find(std::string_view name) const {
  for (const auto& m : metrics)
    if (m.name == name) return &m;
  return nullptr;
}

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
const SphericityResult kNaNSphericity{kNaN, kNaN, kNaN, kNaN};
const FriedmanResult kNaNFriedman{kNaN, kNaN, kNaN, kNaN, 0};
const PairedTResult kNaNPaired{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
const ArtResult kNaNArt{kNaN, kNaN, kNaN, kNaN, kNaN};

std::span<const double> column(const Eigen::MatrixXd& Y, Eigen::Index c) {
  return {Y.col(c).data(), static_cast<size_t>(Y.rows())};
}

std::string number_word(size_t n) {
  static const char* const words[] = {"zero", "one", "two", "three", "four", "five", "six",
                                      "seven", "eight", "nine", "ten", "eleven", "twelve"};
  return n < 13 ? words[n] : std::to_string(n);
}

std::vector<int> level_counts(const Design& d) {
  std::vector<int> out;
  for (const auto& f : d.factors) out.push_back(static_cast<int>(f.levels.size()));
  return out;
}

// One effect of the repeated-measures ANOVA (contrasts C), with sphericity when df1 > 1.
RmAnova rm_anova(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& C, const std::string& name,
                 const std::string& where, std::vector<std::string>& w) {
  RmAnova a;
  a.name = name;
  a.uncorrected = attempt(w, where, [&] { return rm_effect(Y, C); }, kNaNEffect);
  a.has_sphericity = C.cols() > 1;
  a.gg_df1 = a.gg_df2 = a.gg_p = a.hf_df1 = a.hf_df2 = a.hf_p = kNaN;
  if (!a.has_sphericity) {
    a.sphericity = SphericityResult{kNaN, kNaN, 1.0, 1.0};
    return a;
  }
  a.sphericity = attempt(w, where + ": Mauchly's test and the GG/HF corrections", [&] { return sphericity(Y, C); },
                         kNaNSphericity);
  const double F = a.uncorrected.F, df1 = a.uncorrected.df1, df2 = a.uncorrected.df2;
  const double gg = a.sphericity.gg_epsilon;
  const double hf = std::isnan(a.sphericity.hf_epsilon) ? kNaN  // std::min would give 1
                                                        : std::min(1.0, a.sphericity.hf_epsilon);
  a.gg_df1 = gg * df1;
  a.gg_df2 = gg * df2;
  a.hf_df1 = hf * df1;
  a.hf_df2 = hf * df2;
  if (std::isfinite(gg)) {  // else the warning above already says why; no second warning
    a.gg_p = attempt(w, where + " GG p", [&] { return f_upper_p(F, a.gg_df1, a.gg_df2); }, kNaN);
    a.hf_p = attempt(w, where + " HF p", [&] { return f_upper_p(F, a.hf_df1, a.hf_df2); }, kNaN);
  } else if (std::isfinite(a.uncorrected.p)) {
    w.push_back(where + ": sphericity could not be tested, so the uncorrected F test is reported (as afex does)");
  }
  a.gg_reported = a.sphericity.mauchly_p < 0.05;
  return a;
}

std::vector<PairTest> paired_tests(const Eigen::MatrixXd& Y, const std::vector<std::string>& names,
                                   const std::string& where, std::vector<std::string>& w) {
  const auto ps = pairs(static_cast<int>(Y.cols()));
  std::vector<PairTest> out;
  for (const auto& pair : ps) {
    const int i = pair[0], j = pair[1];  // not bindings: lambdas capture them (clang 14)
    PairTest t;
    t.a = i;
    t.b = j;
    t.test = attempt(w, fmt::format("{} paired t-test {} - {}", where, names[static_cast<size_t>(i)], names[static_cast<size_t>(j)]),
                     [&] { return paired_t(column(Y, i), column(Y, j)); }, kNaNPaired);
    if (std::isnan(t.test.df)) t.test.df = static_cast<double>(Y.rows() - 1);
    t.p_bonf = std::isnan(t.test.p) ? kNaN : std::min(1.0, static_cast<double>(ps.size()) * t.test.p);
    out.push_back(t);
  }
  return out;
}

RankTests rank_tests(const Eigen::MatrixXd& Y, const Design& d, const std::string& where, std::vector<std::string>& w) {
  RankTests r;
  const auto labels = d.cell_labels();
  r.friedman = attempt(w, where + " Friedman test", [&] { return friedman(Y); },
                       FriedmanResult{kNaN, static_cast<double>(Y.cols() - 1), kNaN, kNaN, static_cast<int>(Y.rows())});
  const auto ps = pairs(static_cast<int>(Y.cols()));
  for (const auto& pair : ps) {
    const int i = pair[0], j = pair[1];  // not bindings: lambdas capture them (clang 14)
    RankPairTest t;
    t.a = i;
    t.b = j;
    t.test = attempt(w, fmt::format("{} Wilcoxon test {} - {}", where, labels[static_cast<size_t>(i)], labels[static_cast<size_t>(j)]),
                     [&] { return wilcoxon_signed_rank(column(Y, i), column(Y, j)); },
                     SignedRankResult{kNaN, kNaN, kNaN, 0, static_cast<int>(Y.rows()), false, kNaN});
    t.p_bonf = std::isnan(t.test.p) ? kNaN : std::min(1.0, static_cast<double>(ps.size()) * t.test.p);
    r.posthoc.push_back(t);
  }
  if (d.factors.size() >= 2) {
    const auto effs = effects(d);
    std::vector<std::vector<int>> sets;
    for (const auto& e : effs) sets.push_back(e.factors);
    std::vector<ArtResult> res = attempt(w, where + " aligned rank transform ANOVA",
                                         [&] { return art_anova(Y, level_counts(d), sets); },
                                         std::vector<ArtResult>(effs.size(), kNaNArt));
    for (size_t e = 0; e < effs.size(); ++e) r.art.push_back({effs[e].name, res[e]});
  }
  return r;
}

MeasureStats analyze_measure(const Eigen::MatrixXd& Y, const Measure& m, bool rating, const Design& d,
                             std::vector<std::string>& w) {
  MeasureStats s;
  s.name = m.name;
  s.kind = m.kind;
  s.rating = rating;
  const int k = d.num_cells();
  const auto labels = d.cell_labels();
  for (int c = 0; c < k; ++c) {
    const std::string where = fmt::format("{} {}", m.name, labels[static_cast<size_t>(c)]);
    Descriptives fallback{kNaN, kNaN, kNaN, kNaN, static_cast<int>(Y.rows()), kNaN, kNaN, kNaN};
    s.descriptives.push_back(attempt(w, where + " descriptives", [&] { return describe(column(Y, c)); }, fallback));
  }
  // A constant measure has nothing to test: one warning, every test null.
  const double lo = Y.minCoeff(), hi = Y.maxCoeff();
  s.constant = hi - lo <= 1e-12 * std::max(1.0, std::max(std::fabs(lo), std::fabs(hi)));
  const bool continuous = m.kind == MeasureKind::kContinuous;
  const auto effs = effects(d);
  if (s.constant) {
    w.push_back(fmt::format("{}: every value is {} (a constant measure): no test computed", m.name, lo));
    if (continuous) {
      s.shapiro.assign(static_cast<size_t>(k), ShapiroWilkResult{kNaN, kNaN});
      for (const auto& e : effs) {
        RmAnova a;
        a.name = e.name;
        a.uncorrected = kNaNEffect;
        a.ges = kNaN;
        a.has_sphericity = effect_contrasts(level_counts(d), e.factors).cols() > 1;
        a.sphericity = kNaNSphericity;
        a.gg_df1 = a.gg_df2 = a.gg_p = a.hf_df1 = a.hf_df2 = a.hf_p = kNaN;
        s.anova.push_back(a);
      }
      s.anova_1way = s.anova.size() == 1 ? s.anova[0] : RmAnova{};
      s.anova_1way.name = "condition";
      s.anova_1way.uncorrected = kNaNEffect;
      s.anova_1way.ges = kNaN;
      s.anova_1way.has_sphericity = k > 2;
      s.anova_1way.sphericity = kNaNSphericity;
      s.anova_1way.gg_df1 = s.anova_1way.gg_df2 = s.anova_1way.gg_p = kNaN;
      s.anova_1way.hf_df1 = s.anova_1way.hf_df2 = s.anova_1way.hf_p = kNaN;
      for (const auto& [i, j] : pairs(k)) s.posthoc.push_back({i, j, kNaNPaired, kNaN});
      for (auto& t : s.posthoc) t.test.df = static_cast<double>(Y.rows() - 1);
    }
    s.ranks.friedman = FriedmanResult{kNaN, static_cast<double>(k - 1), kNaN, kNaN, static_cast<int>(Y.rows())};
    for (const auto& [i, j] : pairs(k))
      s.ranks.posthoc.push_back({i, j, SignedRankResult{kNaN, kNaN, kNaN, 0, static_cast<int>(Y.rows()), false, kNaN}, kNaN});
    if (d.factors.size() >= 2)
      for (const auto& e : effs) s.ranks.art.push_back({e.name, kNaNArt});
    return s;
  }

  if (continuous) {
    for (int c = 0; c < k; ++c) {
      const std::string where = fmt::format("{} {}", m.name, labels[static_cast<size_t>(c)]);
      s.shapiro.push_back(attempt(w, where + " Shapiro-Wilk", [&] { return shapiro_wilk(column(Y, c)); },
                                  ShapiroWilkResult{kNaN, kNaN}));
      if (s.shapiro.back().p < 0.05) s.normality_rejected = true;
    }
    // Factorial ANOVA: each effect against its own error term; generalized eta squared as afex:
    // SS_effect / (SS_effect + SS_subjects + sum of every effect's error SS).
    const std::vector<int> levels = level_counts(d);
    const std::string way = d.factors.size() == 2 ? "two-way" : fmt::format("{}-way", d.factors.size());
    for (const auto& e : effs)
      s.anova.push_back(rm_anova(Y, effect_contrasts(levels, e.factors), e.name,
                                 d.factors.size() == 1 ? fmt::format("{} ANOVA {}", m.name, e.name)
                                                       : fmt::format("{} {} ANOVA {}", m.name, way, e.name), w));
    const Eigen::VectorXd subject_means = Y.rowwise().mean();
    const double ss_subjects = static_cast<double>(k) * (subject_means.array() - Y.mean()).square().sum();
    double ss_errors = 0;
    for (const auto& a : s.anova) ss_errors += a.uncorrected.ss_error;
    for (auto& a : s.anova)
      a.ges = a.uncorrected.ss_effect / (a.uncorrected.ss_effect + ss_errors + ss_subjects);

    s.anova_1way = rm_anova(Y, effect_contrasts({k}, {0}), "condition", fmt::format("{} one-way ANOVA", m.name), w);
    s.anova_1way.ges = s.anova_1way.uncorrected.ss_effect /
                       (s.anova_1way.uncorrected.ss_effect + s.anova_1way.uncorrected.ss_error + ss_subjects);

    s.posthoc = paired_tests(Y, labels, m.name, w);
    for (size_t f = 0; f < d.factors.size(); ++f) {
      const Factor& fac = d.factors[f];
      if (fac.levels.size() < 3) continue;
      // Subject means per level of this factor, over the other factors' cells.
      Eigen::MatrixXd M = Eigen::MatrixXd::Zero(Y.rows(), static_cast<Eigen::Index>(fac.levels.size()));
      Eigen::VectorXd count = Eigen::VectorXd::Zero(M.cols());
      for (int c = 0; c < k; ++c) {
        const int level = d.cells[static_cast<size_t>(c)].levels[f];
        M.col(level) += Y.col(c);
        count[level] += 1;
      }
      for (Eigen::Index l = 0; l < M.cols(); ++l) M.col(l) /= count[l];
      std::vector<std::string> names;
      for (const auto& l : fac.levels) names.push_back(l.name);
      s.posthoc_factors.push_back({static_cast<int>(f), paired_tests(M, names, fmt::format("{} {}", m.name, fac.name), w)});
    }
  }
  s.ranks = rank_tests(Y, d, m.name, w);
  return s;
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

void same_design(const Design& a, const Design& b, const std::string& source) {
  if (a.cell_labels() != b.cell_labels())
    throw InputError(fmt::format("{}: read for the conditions {} but the trials have {}", source,
                                 fmt::join(b.cell_labels(), ", "), fmt::join(a.cell_labels(), ", ")));
}

std::vector<MeasureStats> analyze_ratings(const Likert& likert, const Design& d, const std::set<std::string>& trial_subjects,
                                          std::vector<std::string>& w, std::vector<std::string>& used) {
  const size_t k = static_cast<size_t>(d.num_cells()), items = d.ratings.size();
  std::map<std::string, std::vector<const LikertRow*>> cells;
  for (const auto& r : likert.rows) {
    auto& c = cells[r.subject];
    c.resize(k, nullptr);
    c[static_cast<size_t>(r.condition)] = &r;
  }
  for (const auto& s : subject_order(likert.rows)) {
    const auto& c = cells[s];
    std::vector<std::string> lacking, na;
    for (size_t j = 0; j < k; ++j) {
      if (!c[j]) lacking.push_back(d.cells[j].label);
      else
        for (size_t i = 0; i < items; ++i)
          if (std::isnan(c[j]->values[i])) na.push_back(fmt::format("{} in {}", d.ratings[i].name, d.cells[j].label));
    }
    if (!lacking.empty()) {
      w.push_back(fmt::format("{}: subject {} has no rating for {}; excluded from the rating analyses", likert.source, s,
                              fmt::join(lacking, ", ")));
      continue;
    }
    if (!na.empty()) {
      w.push_back(fmt::format("{}: subject {} has NA for {}; excluded from the rating analyses", likert.source, s,
                              fmt::join(na, ", ")));
      continue;
    }
    if (!trial_subjects.count(s))
      w.push_back(fmt::format("{}: subject {} has ratings but no complete trials", likert.source, s));
    used.push_back(s);
  }
  if (used.size() < 3)
    throw InputError(fmt::format("{}: fewer than 3 subjects rated all {} conditions", likert.source, number_word(k)));
  std::vector<MeasureStats> out;
  for (size_t i = 0; i < items; ++i) {
    Eigen::MatrixXd Y(static_cast<Eigen::Index>(used.size()), static_cast<Eigen::Index>(k));
    for (size_t s = 0; s < used.size(); ++s)
      for (size_t j = 0; j < k; ++j) Y(static_cast<Eigen::Index>(s), static_cast<Eigen::Index>(j)) = cells[used[s]][j]->values[i];
    out.push_back(analyze_measure(Y, d.ratings[i], true, d, w));
    out.back().subjects = used;
  }
  return out;
}

}  // namespace

StudyStats analyze(const Trials& trials, const std::optional<Likert>& likert,
                   const std::optional<Preferences>& preferences) {
  StudyStats out;
  out.design = trials.design;
  const Design& d = out.design;
  auto& w = out.warnings;
  const size_t k = static_cast<size_t>(d.num_cells()), M = d.measures.size();
  if (likert) same_design(d, likert->design, likert->source);
  if (preferences) same_design(d, preferences->design, preferences->source);

  // Cells: subject -> condition -> repetition -> row.
  std::map<std::string, std::vector<std::map<int, const TrialRow*>>> cells;
  std::vector<std::set<int>> reps_seen(k);
  for (const auto& r : trials.rows) {
    auto& c = cells[r.subject];
    c.resize(k);
    c[static_cast<size_t>(r.condition)][r.repetition] = &r;
    reps_seen[static_cast<size_t>(r.condition)].insert(r.repetition);
  }
  for (const auto& s : subject_order(trials.rows)) {
    const auto& c = cells[s];
    std::vector<std::string> lacking;
    for (size_t j = 0; j < k; ++j)
      if (c[j].empty()) lacking.push_back(d.cells[j].label);
    if (!lacking.empty()) {
      w.push_back(fmt::format("{}: subject {} has no trials in {}; excluded from all trial analyses", trials.source, s,
                              fmt::join(lacking, ", ")));
      out.excluded.push_back(s);
      continue;
    }
    // A measure that is NA in every repetition of a condition: listwise deletion.
    std::vector<std::string> no_value;
    for (size_t j = 0; j < k; ++j)
      for (size_t m = 0; m < M; ++m) {
        bool any = false;
        for (const auto& [rep, row] : c[j]) any = any || !std::isnan(row->values[m]);
        if (!any) no_value.push_back(fmt::format("{} in {}", d.measures[m].name, d.cells[j].label));
      }
    if (!no_value.empty()) {
      w.push_back(fmt::format("{}: subject {} has no value (NA) of {}; excluded from all trial analyses", trials.source,
                              s, fmt::join(no_value, ", ")));
      out.excluded.push_back(s);
      continue;
    }
    for (size_t j = 0; j < k; ++j) {
      std::vector<int> missing;
      for (int rep : reps_seen[j])
        if (!c[j].count(rep)) missing.push_back(rep);
      if (!missing.empty())
        w.push_back(fmt::format("{}: subject {}, {}: repetition {} missing; the mean of the remaining {} is used",
                                trials.source, s, d.cells[j].label, list_of(missing), c[j].size()));
      for (size_t m = 0; m < M; ++m) {
        std::vector<int> na;
        for (const auto& [rep, row] : c[j])
          if (std::isnan(row->values[m])) na.push_back(rep);
        if (!na.empty())
          w.push_back(fmt::format("{}: subject {}, {}: {} is NA in repetition {}; the mean of the remaining {} is used",
                                  trials.source, s, d.cells[j].label, d.measures[m].name, list_of(na),
                                  c[j].size() - na.size()));
      }
    }
    out.subjects.push_back(s);
  }
  if (out.subjects.size() < 3)
    throw InputError(fmt::format("{}: fewer than 3 subjects have trials in all {} conditions", trials.source,
                                 number_word(k)));

  // Per-subject means of the repetitions, one matrix (subjects x conditions) per measure.
  const auto n = static_cast<Eigen::Index>(out.subjects.size());
  for (size_t m = 0; m < M; ++m) {
    Eigen::MatrixXd Y(n, static_cast<Eigen::Index>(k));
    for (Eigen::Index i = 0; i < n; ++i)
      for (size_t j = 0; j < k; ++j) {
        double sum = 0;
        int count = 0;
        for (const auto& [rep, row] : cells[out.subjects[static_cast<size_t>(i)]][j])
          if (!std::isnan(row->values[m])) sum += row->values[m], ++count;
        Y(i, static_cast<Eigen::Index>(j)) = sum / count;
      }
    out.metrics.push_back(analyze_measure(Y, d.measures[m], false, d, w));
    out.metrics.back().subjects = out.subjects;
  }

  const std::set<std::string> used(out.subjects.begin(), out.subjects.end());
  if (likert && !d.ratings.empty()) {
    std::vector<std::string> raters;
    for (auto& r : analyze_ratings(*likert, d, used, w, raters)) out.metrics.push_back(std::move(r));
  }
  if (preferences) {
    std::vector<int> counts(k, 0);
    for (const auto& r : preferences->rows) {
      ++counts[static_cast<size_t>(r.preferred)];
      if (!used.count(r.subject))
        w.push_back(fmt::format("{}:{}: subject {} has no complete trials (preference counted)", preferences->source,
                                r.line, r.subject));
    }
    out.preferences = counts;
  }
  return out;
}

// ------------------------------------------------------------------------------- JSON

namespace {

using nlohmann::json;

json num(double v) { return std::isfinite(v) ? json(v) : json(); }

json to_json(const Descriptives& d) {
  return {{"mean", num(d.mean)},     {"sd", num(d.sd)},         {"ci95_lower", num(d.ci95_lower)},
          {"ci95_upper", num(d.ci95_upper)}, {"n", d.n},        {"median", num(d.median)},
          {"q1", num(d.q1)},         {"q3", num(d.q3)}};
}

json to_json(const RmEffectResult& r) {
  return {{"F", num(r.F)}, {"df1", num(r.df1)}, {"df2", num(r.df2)}, {"p", num(r.p)},
          {"pes", num(r.pes)}, {"ss_effect", num(r.ss_effect)}, {"ss_error", num(r.ss_error)}};
}

json to_json(const RmAnova& a) {
  json j = to_json(a.uncorrected);
  j["ges"] = num(a.ges);
  if (a.has_sphericity) {
    j["mauchly"] = {{"W", num(a.sphericity.mauchly_W)}, {"p", num(a.sphericity.mauchly_p)}};
    j["gg"] = {{"epsilon", num(a.sphericity.gg_epsilon)}, {"df1", num(a.gg_df1)}, {"df2", num(a.gg_df2)},
               {"p", num(a.gg_p)}};
    j["hf"] = {{"epsilon", num(a.sphericity.hf_epsilon)}, {"df1", num(a.hf_df1)}, {"df2", num(a.hf_df2)},
               {"p", num(a.hf_p)}};
  }
  j["reported"] = {{"correction", a.gg_reported ? "GG" : "none"}, {"F", num(a.uncorrected.F)},
                   {"df1", num(a.reported_df1())}, {"df2", num(a.reported_df2())},
                   {"p", num(a.reported_p())}, {"text", format_F(a)}};
  return j;
}

json to_json(const PairTest& t, const std::vector<std::string>& names) {
  const PairedTResult& r = t.test;
  return {{"a", names[static_cast<size_t>(t.a)]}, {"b", names[static_cast<size_t>(t.b)]},
          {"t", num(r.t)}, {"df", num(r.df)}, {"p", num(r.p)}, {"p_bonf", num(t.p_bonf)},
          {"mean_diff", num(r.mean_diff)}, {"se", num(r.se)}, {"ci95_lower", num(r.ci95_lower)},
          {"ci95_upper", num(r.ci95_upper)}, {"d_z", num(r.d_z)}, {"d_z_ci95_lower", num(r.d_z_ci95_lower)},
          {"d_z_ci95_upper", num(r.d_z_ci95_upper)}};
}

json to_json(const FriedmanResult& f) {
  return {{"chisq", num(f.chisq)}, {"df", num(f.df)}, {"p", num(f.p)}, {"kendall_W", num(f.kendall_W)},
          {"n", f.n}, {"text", format_chisq(f.chisq, f.df, f.p)}};
}

// friedman, posthoc (Wilcoxon) and art: the rank-based part of a measure.
void rank_json(json& j, const RankTests& r, const std::vector<std::string>& labels) {
  j["friedman"] = to_json(r.friedman);
  j["posthoc"] = json::array();
  for (const auto& t : r.posthoc)
    j["posthoc"].push_back({{"a", labels[static_cast<size_t>(t.a)]}, {"b", labels[static_cast<size_t>(t.b)]},
                            {"V", num(t.test.V)}, {"z", num(t.test.z)}, {"p", num(t.test.p)},
                            {"p_bonf", num(t.p_bonf)}, {"n", t.test.n}, {"n_pairs", t.test.n_pairs},
                            {"exact", t.test.exact}, {"r", num(t.test.r)}});
  if (!r.art.empty()) {
    json a = json::object();
    for (const auto& e : r.art)
      a[e.name] = {{"F", num(e.result.F)}, {"df1", num(e.result.df1)}, {"df2", num(e.result.df2)},
                   {"p", num(e.result.p)}, {"pes", num(e.result.pes)}};
    j["art"] = a;
  }
}

json to_json(const MeasureStats& m, const Design& d) {
  const auto labels = d.cell_labels();
  json j;
  j["kind"] = to_string(m.kind);
  j["source"] = m.rating ? "ratings" : "trials";
  j["n_subjects"] = m.subjects.size();
  if (m.rating) j["subjects"] = m.subjects;
  j["constant"] = m.constant;
  for (size_t c = 0; c < labels.size(); ++c) j["descriptives"][labels[c]] = to_json(m.descriptives[c]);
  if (m.kind == MeasureKind::kOrdinal) {
    rank_json(j, m.ranks, labels);
    return j;
  }
  for (size_t c = 0; c < labels.size(); ++c)
    j["shapiro"][labels[c]] = {{"W", num(m.shapiro[c].W)}, {"p", num(m.shapiro[c].p)}};
  j["normality_rejected"] = m.normality_rejected;
  for (const auto& a : m.anova) j["anova"][a.name] = to_json(a);
  j["anova_1way"] = to_json(m.anova_1way);
  j["posthoc"] = json::array();
  for (const auto& t : m.posthoc) j["posthoc"].push_back(to_json(t, labels));
  if (!m.posthoc_factors.empty()) {
    for (const auto& f : m.posthoc_factors) {
      const Factor& fac = d.factors[static_cast<size_t>(f.factor)];
      std::vector<std::string> names;
      for (const auto& l : fac.levels) names.push_back(l.name);
      json arr = json::array();
      for (const auto& t : f.pairs) arr.push_back(to_json(t, names));
      j["posthoc_factors"][fac.name] = arr;
    }
  }
  json np;
  rank_json(np, m.ranks, labels);
  j["nonparametric"] = np;
  return j;
}

}  // namespace

nlohmann::json to_json(const StudyStats& s) {
  json j;
  j["format"] = "nudge-stats/2";
  j["design"] = to_json(s.design);
  json units = json::object();
  for (const auto& m : s.design.measures) units[m.name] = m.unit;
  j["units"] = units;
  j["metrics"] = json::object();
  for (const auto& m : s.metrics) j["metrics"][m.name] = to_json(m, s.design);
  // The paper's ratings also under their earlier key, for readers of nudge-stats/1.
  if (const MeasureStats* l = s.find("likert"); l && l->rating) j["likert"] = j["metrics"]["likert"];
  if (s.preferences)
    for (size_t c = 0; c < s.design.cells.size(); ++c) j["preferences"][s.design.cells[c].label] = (*s.preferences)[c];
  j["n_subjects"] = s.subjects.size();
  j["subjects"] = s.subjects;
  j["excluded_subjects"] = s.excluded;
  j["warnings"] = s.warnings;
  return j;
}

// ------------------------------------------------------------------------------- text

namespace {

// A number below 1 in magnitude without its leading zero (APA: ".74", "-.25").
std::string drop_leading_zero(std::string s) {
  if (s.rfind("0.", 0) == 0) s.erase(0, 1);
  else if (s.rfind("-0.", 0) == 0) s.erase(1, 1);
  return s;
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  std::string s = fmt::format("{:.{}f}", v, decimals);
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);  // no "-0.00"
  return s;
}

int stat_decimals(Style style) { return style == Style::kApa ? 2 : 3; }

}  // namespace

std::string format_p(double p, Style style) {
  if (std::isnan(p)) return "p = n/a";
  if (style == Style::kApa) {
    if (p < 0.001) return "p < .001";
    if (p >= 0.9995) return "p > .999";
    return "p = " + drop_leading_zero(fmt::format("{:.3f}", p));
  }
  return p < 0.001 ? std::string("p < 0.001") : fmt::format("p = {:.3f}", p);
}

std::string format_df(double df, Style style) {
  if (std::isnan(df)) return "n/a";
  if (std::fabs(df - std::round(df)) < 1e-9) return fmt::format("{}", std::lround(df));
  return fixed(df, stat_decimals(style));
}

std::string format_F(double F, double df1, double df2, double p, Style style) {
  return fmt::format("F({}, {}) = {}, {}", format_df(df1, style), format_df(df2, style),
                     fixed(F, stat_decimals(style)), format_p(p, style));
}
std::string format_F(const RmEffectResult& r, Style style) { return format_F(r.F, r.df1, r.df2, r.p, style); }
std::string format_F(const RmAnova& a, Style style) {
  return format_F(a.uncorrected.F, a.reported_df1(), a.reported_df2(), a.reported_p(), style);
}

std::string format_chisq(double chisq, double df, double p, Style style) {
  return fmt::format("χ²({}) = {}, {}", format_df(df, style), fixed(chisq, stat_decimals(style)), format_p(p, style));
}

std::string format_t(const PairedTResult& r, Style style) {
  return fmt::format("t({}) = {}, {}", format_df(r.df, style), fixed(r.t, stat_decimals(style)), format_p(r.p, style));
}

std::string summary_text(const StudyStats& s, Style style) {
  const Design& d = s.design;
  const int dec = stat_decimals(style);
  auto bounded = [&](double v) { return style == Style::kApa ? drop_leading_zero(fixed(v, 2)) : fixed(v, 3); };
  const auto labels = d.cell_labels();
  std::string out = fmt::format("{} subjects", s.subjects.size());
  if (!s.excluded.empty()) out += fmt::format(" ({} excluded)", s.excluded.size());
  if (!d.is_paper()) out += fmt::format("; design: {}", d.name.empty() ? d.origin : d.name);
  out += "\n";
  for (const auto& ms : s.metrics) {
    const Measure* measure = nullptr;
    for (const Measure* m : d.all_measures())
      if (m->name == ms.name) measure = m;
    std::string unit = measure && !measure->unit.empty() ? measure->unit
                       : measure && measure->min && measure->max ? fmt::format("{}-{}", *measure->min, *measure->max)
                                                                 : "";
    if (ms.kind == MeasureKind::kOrdinal) {
      const FriedmanResult& f = ms.ranks.friedman;
      out += fmt::format("{}: Friedman {}, Kendall's W = {}\n  post hoc (Bonferroni):", ms.name,
                         format_chisq(f.chisq, f.df, f.p, style), bounded(f.kendall_W));
      for (const auto& t : ms.ranks.posthoc)
        out += fmt::format(" {} vs. {} {};", labels[static_cast<size_t>(t.a)], labels[static_cast<size_t>(t.b)],
                           format_p(t.p_bonf, style));
      out.back() = '\n';
      continue;
    }
    out += fmt::format("{} [{}]: means", ms.name, unit);
    for (size_t c = 0; c < labels.size(); ++c) out += fmt::format(" {} {}", labels[c], fixed(ms.descriptives[c].mean, dec));
    if (d.factors.size() >= 2) {
      out += fmt::format("\n  {} ANOVA:", d.factors.size() == 2 ? "two-way" : fmt::format("{}-way", d.factors.size()));
      for (size_t e = 0; e < ms.anova.size(); ++e)
        out += fmt::format(" {} {}{}", ms.anova[e].name, format_F(ms.anova[e], style), e + 1 < ms.anova.size() ? ";" : "");
    }
    const RmAnova& a = ms.anova_1way;
    if (!a.has_sphericity)
      out += fmt::format("\n  one-way ANOVA: {}\n", format_F(a, style));
    else if (std::isnan(a.sphericity.mauchly_W))
      out += fmt::format("\n  one-way ANOVA: {} (uncorrected; Mauchly's test not computed)\n", format_F(a, style));
    else
      out += fmt::format("\n  one-way ANOVA: {} ({}; Mauchly W = {}, {})\n", format_F(a, style),
                         a.gg_reported ? "Greenhouse-Geisser corrected" : "sphericity assumed",
                         fixed(a.sphericity.mauchly_W, 3), format_p(a.sphericity.mauchly_p, style));
    out += "  post hoc (Bonferroni):";
    for (const auto& t : ms.posthoc)
      out += fmt::format(" {} vs. {} {};", labels[static_cast<size_t>(t.a)], labels[static_cast<size_t>(t.b)],
                         format_p(t.p_bonf, style));
    out.back() = '\n';
    if (ms.normality_rejected) {
      const FriedmanResult& f = ms.ranks.friedman;
      out += fmt::format("  normality rejected (Shapiro-Wilk): Friedman {}", format_chisq(f.chisq, f.df, f.p, style));
      for (const auto& e : ms.ranks.art)
        out += fmt::format("; ART {} {}", e.name, format_F(e.result.F, e.result.df1, e.result.df2, e.result.p, style));
      out += "\n";
    }
  }
  if (s.preferences) {
    out += "preferred:";
    for (size_t c = 0; c < labels.size(); ++c) out += fmt::format(" {} {}", labels[c], (*s.preferences)[c]);
    out += "\n";
  }
  for (const auto& w : s.warnings) out += fmt::format("warning: {}\n", w);
  return out;
}

}  // namespace nudge::stats
