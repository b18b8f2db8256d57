// The sentences of the results section, in the words of the paper's Sec. III-D, for any
// within-subject design (the factors, levels and measures come from the design).
#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "nudge/report/format.hpp"
#include "nudge/report/report.hpp"

namespace nudge::report {

namespace {

bool significant(double p, double alpha) { return std::isfinite(p) && p < alpha; }

std::string phrase_of(const std::string& metric, const DesignInfo& d) {
  if (const MeasureInfo* m = d.measure(metric)) return m->phrase.empty() ? m->name : m->phrase;
  if (const MeasureInfo* m = paper_design_info().measure(metric)) return m->phrase;
  return metric;
}

std::string number_word(std::size_t n) {
  static const char* const words[] = {"zero", "one", "two", "three", "four", "five", "six",
                                      "seven", "eight", "nine", "ten", "eleven", "twelve"};
  return n < 13 ? words[n] : std::to_string(n);
}

std::string way(std::size_t factors) {
  static const char* const words[] = {"", "one-way", "two-way", "three-way", "four-way", "five-way"};
  return factors < 6 ? words[factors] : fmt::format("{}-way", factors);
}

// "A", "A and B", "A, B, and C".
std::string join_list(const std::vector<std::string>& items) {
  if (items.empty()) return "";
  if (items.size() == 1) return items[0];
  if (items.size() == 2) return items[0] + " and " + items[1];
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += ", ";
    if (i + 1 == items.size()) out += "and ";
    out += items[i];
  }
  return out;
}

std::string sentences(const std::vector<std::string>& out) {
  std::string text;
  for (const auto& sentence : out) text += (text.empty() ? "" : " ") + sentence;
  return text;
}

// The test of an ANOVA effect as quoted: the GG-corrected F when that is the reported one;
// APA adds partial eta squared.
std::string effect_F(const AnovaEffect& e, Style style) {
  const bool gg = e.reported_correction == "GG" && e.gg_df1 && e.gg_df2 && e.gg_p;
  std::string s = gg ? fmt_F(e.F, *e.gg_df1, *e.gg_df2, *e.gg_p, style) : fmt_F(e.F, e.df1, e.df2, e.p, style);
  if (style == Style::kApa && std::isfinite(e.pes)) s += fmt::format(", \u03b7\u00b2p = {}", fmt_unit(e.pes, style));
  if (gg) s += fmt::format("; Greenhouse-Geisser corrected, \u03b5 = {}", fmt_unit(e.gg_epsilon.value_or(NAN), style));
  return s;
}
double effect_p(const AnovaEffect& e) {
  return e.reported_correction == "GG" && e.gg_p ? *e.gg_p : e.p;
}

std::string level_contrast(const FactorInfo& f) {
  std::vector<std::string> labels;
  for (const auto& l : f.levels) labels.push_back(l.label);
  std::string out;
  for (std::size_t i = 0; i < labels.size(); ++i) out += (i ? " vs. " : "") + labels[i];
  return out;
}

std::string interaction_name(const std::string& effect, const DesignInfo& d) {
  std::vector<std::string> names;
  std::size_t start = 0;
  for (std::size_t pos; (pos = effect.find(':', start)) != std::string::npos; start = pos + 1)
    names.push_back(effect.substr(start, pos - start));
  names.push_back(effect.substr(start));
  std::string out;
  for (const auto& n : names) {
    const FactorInfo* f = d.factor(n);
    out += (out.empty() ? "" : " \u00d7 ") + (f ? f->label : n);
  }
  return out;
}

std::string posthoc_sentence(const std::vector<PairwiseTest>& tests, double alpha, const std::string& method,
                             Style style) {
  std::vector<std::string> pairs;
  for (const auto& t : tests)
    if (significant(t.p_bonf, alpha)) {
      std::string es;
      if (style == Style::kApa && std::isfinite(t.d_z)) es = fmt::format(", d_z = {}", fmt_num(t.d_z, style));
      if (style == Style::kApa && std::isfinite(t.r)) es = fmt::format(", r = {}", fmt_unit(t.r, style));
      pairs.push_back(fmt::format("{} vs. {} ({}{})", t.a, t.b, fmt_p(t.p_bonf, style), es));
    }
  if (pairs.empty())
    return fmt::format("Post hoc analysis{} with Bonferroni adjustments revealed no statistically significant "
                       "pairwise difference.", method);
  return fmt::format("Post hoc analysis{} with Bonferroni adjustments revealed a statistically significant "
                     "difference between {}.", method, join_list(pairs));
}

std::string friedman_sentence(const FriedmanTest& f, const DesignInfo& d, double alpha, Style style,
                              const std::string& in_the) {
  const std::string w = f.kendall_W ? fmt::format(", Kendall's W = {}", fmt_unit(*f.kendall_W, style)) : "";
  return fmt::format("A Friedman test showed {} difference{} between the {} {} ({}{}).",
                     significant(f.p, alpha) ? "a statistically significant" : "no statistically significant", in_the,
                     number_word(d.conditions.size()), d.conditions_noun, fmt_chisq(f.chisq, f.df, f.p, style), w);
}

std::string art_sentence(const std::map<std::string, ArtEffect>& art, const DesignInfo& d, double alpha, Style style) {
  std::vector<std::string> sig, nonsig;
  for (const auto& effect : d.effects()) {
    auto it = art.find(effect);
    if (it == art.end()) continue;
    const ArtEffect& e = it->second;
    std::string F = fmt_F(e.F, e.df1, e.df2, e.p, style);
    if (style == Style::kApa && std::isfinite(e.pes)) F += fmt::format(", \u03b7\u00b2p = {}", fmt_unit(e.pes, style));
    const std::string what = effect.find(':') == std::string::npos ? "the " + interaction_name(effect, d)
                                                                     : "the " + interaction_name(effect, d) + " interaction";
    (significant(e.p, alpha) ? sig : nonsig).push_back(fmt::format("{} ({})", what, F));
  }
  if (sig.empty() && nonsig.empty()) return "";
  std::string s = "The aligned rank transform ANOVA revealed ";
  if (!sig.empty()) s += "a statistically significant effect of " + join_list(sig);
  if (!sig.empty() && !nonsig.empty()) s += " and ";
  if (!nonsig.empty()) s += "no statistically significant effect of " + join_list(nonsig);
  return s + ".";
}

// The factorial ANOVA in the paper's words (its 2x2: "... for the human involvement in the
// control variable (shared control vs. teleoperation, F(1, 9) = 25.852, p = 0.001).").
void factorial_sentences(std::vector<std::string>& out, const MetricStats& s, const DesignInfo& d,
                         const std::string& label, double alpha, Style style) {
  std::vector<std::string> sig, nonsig;
  std::string sig_single;  // the paper's wording for one factor: "the X variable (contrast, F...)"
  for (const auto& f : d.factors) {
    auto it = s.anova.find(f.name);
    if (it == s.anova.end()) continue;
    const auto& e = it->second;
    const std::string F = effect_F(e, style);
    if (significant(effect_p(e), alpha)) {
      sig.push_back(fmt::format("the {} ({}, {})", f.label, level_contrast(f), F));
      sig_single = fmt::format("the {} variable ({}, {})", f.label, level_contrast(f), F);
    } else {
      nonsig.push_back(fmt::format("the {} ({})", f.label, F));
    }
  }
  const std::string anova = fmt::format("The {} ANOVA", way(d.factors.size()));
  if (sig.size() == 1)
    out.push_back(fmt::format("{} revealed a statistically significant change in the {} for {}.", anova, label,
                              sig_single));
  else if (sig.size() == 2)
    out.push_back(fmt::format("{} revealed a statistically significant change in the {} for both {} and {} "
                              "variables.", anova, label, sig[0], sig[1]));
  else if (sig.size() > 2)
    out.push_back(fmt::format("{} revealed a statistically significant change in the {} for {} variables.", anova,
                              label, join_list(sig)));
  if (!nonsig.empty())
    out.push_back(fmt::format("{} of {} on the {} was not statistically significant.",
                              sig.empty() ? "In the " + way(d.factors.size()) + " ANOVA, the effect" : "The effect",
                              join_list(nonsig), label));
  for (const auto& effect : d.effects()) {
    if (effect.find(':') == std::string::npos) continue;
    auto it = s.anova.find(effect);
    if (it == s.anova.end()) continue;
    const auto& e = it->second;
    const char* is = significant(effect_p(e), alpha) ? "" : "not ";
    if (d.factors.size() == 2)
      out.push_back(fmt::format("The interaction effect between these two factors was {}statistically significant "
                                "({}).", is, effect_F(e, style)));
    else
      out.push_back(fmt::format("The {} interaction was {}statistically significant ({}).", interaction_name(effect, d),
                                is, effect_F(e, style)));
  }
}

}  // namespace

std::string metric_sentences(const std::string& metric, const MetricStats& s, double alpha, const DesignInfo& d,
                             Style style) {
  const std::string label = phrase_of(metric, d);
  std::vector<std::string> out;

  bool rejected = false;
  if (!s.shapiro.empty()) {
    std::vector<std::string> failed;
    for (const auto& c : d.conditions)
      if (auto it = s.shapiro.find(c.label); it != s.shapiro.end() && significant(it->second.p, alpha))
        failed.push_back(fmt::format("{} (W = {}, {})", c.label, fmt_num(it->second.W, style), fmt_p(it->second.p, style)));
    rejected = !failed.empty();
    if (failed.empty())
      out.push_back(fmt::format("All {} data passed the Shapiro-Wilk normality test.", label));
    else
      out.push_back(fmt::format("The Shapiro-Wilk test rejected normality of the {} for {}.", label, join_list(failed)));
  }

  if (d.factors.size() >= 2 && !s.anova.empty()) factorial_sentences(out, s, d, label, alpha, style);

  if (s.anova_1way) {
    const auto& o = *s.anova_1way;
    std::string correction;
    if (o.reported_correction == "GG")
      correction = fmt::format("; Greenhouse-Geisser corrected, \u03b5 = {}", fmt_unit(o.gg_epsilon.value_or(NAN), style));
    else if (o.reported_correction == "HF")
      correction = fmt::format("; Huynh-Feldt corrected, \u03b5 = {}", fmt_unit(o.hf_epsilon.value_or(NAN), style));
    std::string es;
    if (style == Style::kApa && std::isfinite(o.pes)) es = fmt::format(", \u03b7\u00b2p = {}", fmt_unit(o.pes, style));
    out.push_back(fmt::format("The one-way ANOVA revealed {} change in the {} across the conditions ({}{}{}).",
                              significant(o.reported_p, alpha) ? "a statistically significant" : "no statistically significant",
                              label, fmt_F(o.reported_F, o.reported_df1, o.reported_df2, o.reported_p, style), es,
                              correction));
  }

  if (!s.posthoc.empty()) out.push_back(posthoc_sentence(s.posthoc, alpha, "", style));

  // Normality rejected: the non-parametric counterpart beside the ANOVA.
  if (rejected && (s.ranks.friedman || !s.ranks.art.empty())) {
    out.push_back("Because normality was rejected, the non-parametric counterparts are reported as well.");
    if (const std::string a = art_sentence(s.ranks.art, d, alpha, style); !a.empty()) out.push_back(a);
    if (s.ranks.friedman) out.push_back(friedman_sentence(*s.ranks.friedman, d, alpha, style, " in the " + label));
    if (!s.ranks.posthoc.empty())
      out.push_back(posthoc_sentence(s.ranks.posthoc, alpha, " (Wilcoxon signed-rank tests)", style));
  }
  return sentences(out);
}

std::string rank_sentences(const std::string& metric, const MetricStats& s, double alpha, const DesignInfo& d,
                           Style style) {
  (void)metric;
  std::vector<std::string> out;
  if (s.ranks.friedman) out.push_back(friedman_sentence(*s.ranks.friedman, d, alpha, style, ""));
  if (!s.ranks.posthoc.empty())
    out.push_back(posthoc_sentence(s.ranks.posthoc, alpha, " (Wilcoxon signed-rank tests)", style));
  if (const std::string a = art_sentence(s.ranks.art, d, alpha, style); !a.empty()) out.push_back(a);
  return sentences(out);
}

std::string likert_sentences(const MetricStats& s, double alpha, const DesignInfo& d, Style style) {
  return rank_sentences("likert", s, alpha, d, style);
}

}  // namespace nudge::report
