// Paper-style sentences of the results section (Sec. III-D of the paper).
#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "nudge/report/format.hpp"
#include "nudge/report/report.hpp"

namespace nudge::report {

namespace {

bool significant(double p, double alpha) { return std::isfinite(p) && p < alpha; }

std::string metric_label(const std::string& metric) {
  if (metric == "time") return "task completion time";
  if (metric == "length") return "trajectory length";
  if (metric == "angle") return "angular motion";
  return metric;
}

struct Factor {
  const char* key;
  const char* name;
  const char* contrast;
};
constexpr Factor kFactors[] = {
    {"involvement", "human involvement in the control", "shared control vs. teleoperation"},
    {"coupling", "motion control type", "position-velocity vs. velocity-velocity"},
};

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

std::string posthoc_sentence(const std::vector<PairwiseTest>& tests, double alpha, const char* method) {
  std::vector<std::string> pairs;
  for (const auto& t : tests)
    if (significant(t.p_bonf, alpha)) pairs.push_back(fmt::format("{} vs. {} ({})", t.a, t.b, fmt_p(t.p_bonf)));
  if (pairs.empty())
    return fmt::format("Post hoc analysis{} with Bonferroni adjustments revealed no statistically significant "
                       "pairwise difference.", method);
  return fmt::format("Post hoc analysis{} with Bonferroni adjustments revealed a statistically significant "
                     "difference between {}.", method, join_list(pairs));
}

}  // namespace

std::string metric_sentences(const std::string& metric, const MetricStats& s, double alpha) {
  const std::string label = metric_label(metric);
  std::vector<std::string> out;

  if (!s.shapiro.empty()) {
    std::vector<std::string> failed;
    for (const auto& [cond, t] : s.shapiro)
      if (significant(t.p, alpha)) failed.push_back(fmt::format("{} (W = {}, {})", cond, fmt3(t.W), fmt_p(t.p)));
    if (failed.empty())
      out.push_back(fmt::format("All {} data passed the Shapiro-Wilk normality test.", label));
    else
      out.push_back(fmt::format("The Shapiro-Wilk test rejected normality of the {} for {}.", label,
                                join_list(failed)));
  }

  if (!s.anova_2way.empty()) {
    std::vector<std::string> sig, nonsig;
    std::string sig_single;  // the paper's wording for one factor: "the X variable (contrast, F...)"
    for (const auto& f : kFactors) {
      auto it = s.anova_2way.find(f.key);
      if (it == s.anova_2way.end()) continue;
      const auto& e = it->second;
      const std::string F = fmt_F(e.F, e.df1, e.df2, e.p);
      if (significant(e.p, alpha)) {
        sig.push_back(fmt::format("the {} ({}, {})", f.name, f.contrast, F));
        sig_single = fmt::format("the {} variable ({}, {})", f.name, f.contrast, F);
      } else {
        nonsig.push_back(fmt::format("the {} ({})", f.name, F));
      }
    }
    if (sig.size() == 1)
      out.push_back(fmt::format("The two-way ANOVA revealed a statistically significant change in the {} for {}.",
                                label, sig_single));
    else if (sig.size() == 2)
      out.push_back(fmt::format("The two-way ANOVA revealed a statistically significant change in the {} for both "
                                "{} and {} variables.", label, sig[0], sig[1]));
    if (!nonsig.empty())
      out.push_back(fmt::format("{} of {} on the {} was not statistically significant.",
                                sig.empty() ? "In the two-way ANOVA, the effect" : "The effect", join_list(nonsig),
                                label));
    if (auto it = s.anova_2way.find("involvement:coupling"); it != s.anova_2way.end()) {
      const auto& e = it->second;
      out.push_back(fmt::format("The interaction effect between these two factors was {}statistically significant "
                                "({}).", significant(e.p, alpha) ? "" : "not ", fmt_F(e.F, e.df1, e.df2, e.p)));
    }
  }

  if (s.anova_1way) {
    const auto& o = *s.anova_1way;
    std::string correction;
    if (o.reported_correction == "GG")
      correction = fmt::format("; Greenhouse-Geisser corrected, \u03b5 = {}", fmt3(o.gg_epsilon.value_or(NAN)));
    else if (o.reported_correction == "HF")
      correction = fmt::format("; Huynh-Feldt corrected, \u03b5 = {}", fmt3(o.hf_epsilon.value_or(NAN)));
    out.push_back(fmt::format("The one-way ANOVA revealed {} change in the {} across the conditions ({}{}).",
                              significant(o.reported_p, alpha) ? "a statistically significant" : "no statistically significant",
                              label, fmt_F(o.reported_F, o.reported_df1, o.reported_df2, o.reported_p), correction));
  }

  if (!s.posthoc.empty()) out.push_back(posthoc_sentence(s.posthoc, alpha, ""));

  std::string text;
  for (const auto& sentence : out) text += (text.empty() ? "" : " ") + sentence;
  return text;
}

std::string likert_sentences(const LikertStats& s, double alpha) {
  std::vector<std::string> out;
  if (s.friedman) {
    const auto& f = *s.friedman;
    const std::string w = f.kendall_W ? fmt::format(", Kendall's W = {}", fmt3(*f.kendall_W)) : "";
    out.push_back(fmt::format("A Friedman test showed {} difference between the four feedback conditions ({}{}).",
                              significant(f.p, alpha) ? "a statistically significant" : "no statistically significant",
                              fmt_chisq(f.chisq, f.df, f.p), w));
  }
  if (!s.posthoc.empty()) out.push_back(posthoc_sentence(s.posthoc, alpha, " (Wilcoxon signed-rank tests)"));
  std::string text;
  for (const auto& sentence : out) text += (text.empty() ? "" : " ") + sentence;
  return text;
}

}  // namespace nudge::report
