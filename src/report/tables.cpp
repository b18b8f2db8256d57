// The report's tables: one model per table, rendered as HTML (the page), CSV (unrounded
// numbers, for further analysis) and LaTeX (booktabs, ready for a paper).
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "internal.hpp"
#include "nudge/report/format.hpp"

namespace nudge::report::detail {

namespace {

bool significant(double p, double alpha) { return std::isfinite(p) && p < alpha; }

// ---------------------------------------------------------------------------- cells

Cell text_cell(std::string text, bool num = false) {
  Cell c;
  c.text = std::move(text);
  c.num = num;
  return c;
}
Cell num_cell(std::string text, double value) {
  Cell c;
  c.text = std::move(text);
  c.values = {value};
  return c;
}
Cell int_cell(int v) { return num_cell(std::to_string(v), v); }
Cell p_cell(double p, double alpha, Style style) {
  Cell c = num_cell(fmt_p_value(p, style), p);
  c.bold = significant(p, alpha);
  return c;
}
Cell ci_cell(double lo, double hi, Style style) {
  Cell c;
  c.text = fmt::format("[{}, {}]", fmt_num(lo, style), fmt_num(hi, style));
  c.values = {lo, hi};
  return c;
}
Cell blank(int values = 1) {
  Cell c;
  c.values.assign(static_cast<std::size_t>(values), kNaN);
  return c;
}
Cell cond_cell(const std::string& label, const DesignInfo& d) {
  Cell c = text_cell(label);
  c.swatch = d.colour(label);
  return c;
}

Column col(std::string html, std::string latex, std::vector<std::string> csv) {
  return {std::move(html), std::move(latex), std::move(csv)};
}
Column plain(const std::string& name, const std::string& csv) { return col(name, name, {csv}); }

const Column kPes = col("&eta;<sup>2</sup><sub>p</sub>", "$\\eta^2_p$", {"pes"});
const Column kGes = col("&eta;<sup>2</sup><sub>G</sub>", "$\\eta^2_G$", {"ges"});
const Column kP = col("p", "$p$", {"p"});
const Column kPBonf = col("p<sub>Bonf</sub>", "$p_\\mathrm{Bonf}$", {"p_bonf"});

// ---------------------------------------------------------------------------- names

std::string capitalised(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

// "Involvement (S vs. T)", "Involvement × coupling".
std::string effect_display(const std::string& effect, const DesignInfo& d) {
  if (effect.find(':') == std::string::npos) {
    const FactorInfo* f = d.factor(effect);
    if (!f) return capitalised(effect);
    if (f->levels.size() > 4) return fmt::format("{} ({} levels)", capitalised(f->name), f->levels.size());
    std::string levels;
    for (const auto& l : f->levels) levels += (levels.empty() ? "" : " vs. ") + l.name;
    return fmt::format("{} ({})", capitalised(f->name), levels);
  }
  std::string out, rest = effect;
  for (std::size_t pos; (pos = rest.find(':')) != std::string::npos; rest = rest.substr(pos + 1))
    out += (out.empty() ? "" : " \u00d7 ") + rest.substr(0, pos);
  out += " \u00d7 " + rest;
  return capitalised(out);
}

bool any_finite(const std::vector<PairwiseTest>& tests, double PairwiseTest::*field) {
  return std::any_of(tests.begin(), tests.end(), [&](const PairwiseTest& t) { return std::isfinite(t.*field); });
}

// ---------------------------------------------------------------------------- tables

Table descriptives_table(const std::string& metric, const std::map<std::string, Descriptive>& desc,
                         const DesignInfo& d, const std::string& unit, Style style, bool quartiles) {
  Table t;
  t.id = metric + "_descriptives";
  t.caption = "Descriptive statistics" + (unit.empty() ? "" : " [" + unit + "]");
  t.columns = {plain("Condition", "condition"), col("n", "$n$", {"n"}), plain("Mean", "mean"), plain("SD", "sd"),
               col("95% CI", "95\\% CI", {"ci95_lower", "ci95_upper"})};
  bool has_quartiles = quartiles;
  if (quartiles) {
    has_quartiles = false;
    for (const auto& [c, x] : desc) has_quartiles = has_quartiles || std::isfinite(x.median);
  }
  if (has_quartiles) {
    t.columns.push_back(plain("Median", "median"));
    t.columns.push_back(col("IQR", "IQR", {"q1", "q3"}));
  }
  std::vector<std::string> order;
  for (const auto& c : d.conditions)
    if (desc.count(c.label)) order.push_back(c.label);
  for (const auto& [c, _] : desc)
    if (std::find(order.begin(), order.end(), c) == order.end()) order.push_back(c);
  for (const auto& c : order) {
    const auto& x = desc.at(c);
    std::vector<Cell> row{cond_cell(c, d), int_cell(x.n), num_cell(fmt_num(x.mean, style), x.mean),
                          num_cell(fmt_num(x.sd, style), x.sd), ci_cell(x.ci95_lower, x.ci95_upper, style)};
    if (has_quartiles) {
      row.push_back(num_cell(fmt_num(x.median, style), x.median));
      row.push_back(ci_cell(x.q1, x.q3, style));
    }
    t.rows.push_back(std::move(row));
  }
  // The measure's direction (design "better"): which condition did best.
  if (const MeasureInfo* m = d.measure(metric); m && (m->better == "lower" || m->better == "higher")) {
    const bool lower = m->better == "lower";
    std::string best;
    double best_mean = kNaN;
    for (const auto& c : order) {
      const double v = desc.at(c).mean;
      if (std::isfinite(v) && (!std::isfinite(best_mean) || (lower ? v < best_mean : v > best_mean))) best = c, best_mean = v;
    }
    if (!best.empty())
      t.note = fmt::format("{} is better; the {} mean: {}.", lower ? "Lower" : "Higher", lower ? "lowest" : "highest", best);
  }
  return t;
}

Table shapiro_table(const std::string& metric, const MetricStats& s, const DesignInfo& d, double alpha, Style style) {
  Table t;
  t.id = metric + "_shapiro";
  t.caption = "Shapiro-Wilk normality test";
  t.columns = {plain("Condition", "condition"), col("W", "$W$", {"W"}), kP};
  std::vector<std::string> order;
  for (const auto& c : d.conditions)
    if (s.shapiro.count(c.label)) order.push_back(c.label);
  for (const auto& [c, _] : s.shapiro)
    if (std::find(order.begin(), order.end(), c) == order.end()) order.push_back(c);
  for (const auto& c : order) {
    const auto& x = s.shapiro.at(c);
    t.rows.push_back({cond_cell(c, d), num_cell(fmt_num(x.W, style), x.W), p_cell(x.p, alpha, style)});
  }
  return t;
}

void anova_rows(Table& t, const std::string& name, const AnovaEffect& e, double alpha, Style style) {
  t.rows.push_back({text_cell(name), num_cell(fmt_num(e.F, style), e.F), num_cell(fmt_df(e.df1, style), e.df1),
                    num_cell(fmt_df(e.df2, style), e.df2), p_cell(e.p, alpha, style),
                    num_cell(fmt_unit(e.pes, style), e.pes),
                    std::isfinite(e.ges) ? num_cell(fmt_unit(e.ges, style), e.ges) : blank()});
  auto sub = [&](const char* method, double eps, std::optional<double> df1, std::optional<double> df2,
                 std::optional<double> p) {
    Cell label = text_cell(fmt::format("{} (\u03b5 = {})", method, fmt_unit(eps, style)));
    label.indent = 1;
    t.rows.push_back({label, num_cell(fmt_num(e.F, style), e.F),
                      df1 ? num_cell(fmt_df(*df1, style), *df1) : blank(), df2 ? num_cell(fmt_df(*df2, style), *df2) : blank(),
                      p_cell(p.value_or(kNaN), alpha, style), blank(), blank()});
  };
  if (e.gg_epsilon) sub("Greenhouse-Geisser", *e.gg_epsilon, e.gg_df1, e.gg_df2, e.gg_p);
  if (e.hf_epsilon) sub("Huynh-Feldt", *e.hf_epsilon, e.hf_df1, e.hf_df2, e.hf_p);
}

Table anova_table(const std::string& metric, const MetricStats& s, const DesignInfo& d, double alpha, Style style) {
  Table t;
  t.id = metric + "_anova";
  t.caption = "Repeated-measures ANOVA";
  t.columns = {plain("Effect", "effect"), col("F", "$F$", {"F"}), col("df1", "$\\mathit{df}_1$", {"df1"}),
               col("df2", "$\\mathit{df}_2$", {"df2"}), kP, kPes, kGes};
  std::vector<std::string> notes;
  if (d.factors.size() >= 2) {
    std::vector<std::string> order = d.effects();
    for (const auto& [e, _] : s.anova)
      if (std::find(order.begin(), order.end(), e) == order.end()) order.push_back(e);
    for (const auto& name : order) {
      auto it = s.anova.find(name);
      if (it == s.anova.end()) continue;
      const AnovaEffect& e = it->second;
      anova_rows(t, effect_display(name, d), e, alpha, style);
      if (e.mauchly)
        notes.push_back(fmt::format("Mauchly's test of {}: W = {}, {}; {}.", effect_display(name, d),
                                    fmt_num(e.mauchly->W, style), fmt_p(e.mauchly->p, style),
                                    e.reported_correction == "GG" ? "GG correction reported" : "sphericity assumed"));
      else if (e.df1 > 1 && !e.gg_epsilon)
        notes.push_back(fmt::format("Mauchly's test of {}: not available (too few subjects); uncorrected.",
                                    effect_display(name, d)));
    }
  }
  if (s.anova_1way) {
    const auto& o = *s.anova_1way;
    anova_rows(t, "Condition (one-way)", o, alpha, style);
    std::string foot = fmt::format("Reported: {} ({}).", fmt_F(o.reported_F, o.reported_df1, o.reported_df2, o.reported_p, style),
                                   o.reported_correction != "none" ? o.reported_correction + " correction"
                                   : o.mauchly || o.df1 <= 1       ? "sphericity assumed"
                                                                   : "uncorrected");
    if (o.mauchly)
      foot += fmt::format(" Mauchly's test: W = {}, {}.", fmt_num(o.mauchly->W, style), fmt_p(o.mauchly->p, style));
    else if (o.df1 > 1)
      foot += " Mauchly's test: not available (it needs at least as many subjects as conditions).";
    notes.push_back(foot);
  }
  // Columns without any value (nudge-stats/1 has no generalized eta squared) are dropped.
  for (std::size_t c = t.columns.size(); c-- > 1;) {
    const bool empty = std::all_of(t.rows.begin(), t.rows.end(), [&](const std::vector<Cell>& r) {
      return std::all_of(r[c].values.begin(), r[c].values.end(), [](double v) { return !std::isfinite(v); });
    });
    if (empty && (t.columns[c].csv[0] == "ges")) {
      t.columns.erase(t.columns.begin() + static_cast<long>(c));
      for (auto& r : t.rows) r.erase(r.begin() + static_cast<long>(c));
    }
  }
  for (const auto& n : notes) t.note += (t.note.empty() ? "" : " ") + n;
  return t;
}

Table ttest_table(const std::string& id, const std::string& caption, const std::vector<PairwiseTest>& tests,
                  double alpha, Style style) {
  Table t;
  t.id = id;
  t.caption = caption;
  const bool diffs = any_finite(tests, &PairwiseTest::mean_diff);
  const bool dz = any_finite(tests, &PairwiseTest::d_z);
  t.columns = {plain("Pair", "pair")};
  if (diffs) {
    t.columns.push_back(col("Mean diff.", "$M_\\mathrm{diff}$", {"mean_diff"}));
    t.columns.push_back(col("95% CI", "95\\% CI", {"ci95_lower", "ci95_upper"}));
  }
  t.columns.insert(t.columns.end(), {col("t", "$t$", {"t"}), col("df", "$\\mathit{df}$", {"df"}), kP, kPBonf});
  if (dz) {
    t.columns.push_back(col("d<sub>z</sub>", "$d_z$", {"d_z"}));
    t.columns.push_back(col("95% CI of d<sub>z</sub>", "95\\% CI of $d_z$", {"d_z_ci95_lower", "d_z_ci95_upper"}));
  }
  for (const auto& x : tests) {
    std::vector<Cell> row{text_cell(x.a + " vs. " + x.b)};
    if (diffs) {
      row.push_back(num_cell(fmt_num(x.mean_diff, style), x.mean_diff));
      row.push_back(ci_cell(x.ci95_lower, x.ci95_upper, style));
    }
    Cell p = num_cell(fmt_p_value(x.p, style), x.p);
    row.insert(row.end(), {num_cell(fmt_num(x.statistic, style), x.statistic), num_cell(fmt_df(x.df_or_z, style), x.df_or_z),
                           p, p_cell(x.p_bonf, alpha, style)});
    if (dz) {
      row.push_back(num_cell(fmt_num(x.d_z, style), x.d_z));
      row.push_back(ci_cell(x.d_z_lower, x.d_z_upper, style));
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

Table friedman_table(const std::string& id, const FriedmanTest& f, double alpha, Style style) {
  Table t;
  t.id = id;
  t.caption = "Friedman test";
  t.columns = {col("&chi;<sup>2</sup>", "$\\chi^2$", {"chisq"}), col("df", "$\\mathit{df}$", {"df"}), kP,
               col("Kendall's W", "Kendall's $W$", {"kendall_W"})};
  std::vector<Cell> row{num_cell(fmt_num(f.chisq, style), f.chisq), num_cell(fmt_df(f.df, style), f.df),
                        p_cell(f.p, alpha, style),
                        f.kendall_W ? num_cell(fmt_unit(*f.kendall_W, style), *f.kendall_W) : blank()};
  if (f.n > 0) {
    t.columns.push_back(col("n", "$n$", {"n"}));
    row.push_back(int_cell(f.n));
  }
  t.rows.push_back(std::move(row));
  return t;
}

Table wilcoxon_table(const std::string& id, const std::vector<PairwiseTest>& tests, double alpha, Style style) {
  Table t;
  t.id = id;
  t.caption = "Post hoc Wilcoxon signed-rank tests (Bonferroni)";
  const bool r = any_finite(tests, &PairwiseTest::r);
  const bool exact = std::any_of(tests.begin(), tests.end(), [](const PairwiseTest& x) { return x.exact.has_value(); });
  t.columns = {plain("Pair", "pair"), col("V", "$V$", {"V"}), col("z", "$z$", {"z"}), kP, kPBonf};
  if (r) t.columns.push_back(col("r", "$r$", {"r"}));
  if (exact) t.columns.push_back(plain("p from", "p_method"));
  for (const auto& x : tests) {
    std::vector<Cell> row{text_cell(x.a + " vs. " + x.b), num_cell(fmt_num(x.statistic, style), x.statistic),
                          num_cell(fmt_num(x.df_or_z, style), x.df_or_z), num_cell(fmt_p_value(x.p, style), x.p),
                          p_cell(x.p_bonf, alpha, style)};
    if (r) row.push_back(num_cell(fmt_unit(x.r, style), x.r));
    if (exact) row.push_back(text_cell(!x.exact ? "" : *x.exact ? "exact" : "normal approx."));
    t.rows.push_back(std::move(row));
  }
  if (exact)
    t.note = "Exact p (as R's wilcox.test) without ties or zero differences and fewer than 50 pairs; otherwise the "
             "normal approximation with continuity and tie corrections. r = z / sqrt(N), N pairs.";
  return t;
}

Table art_table(const std::string& id, const std::map<std::string, ArtEffect>& art, const DesignInfo& d, double alpha,
                Style style) {
  Table t;
  t.id = id;
  t.caption = "Aligned rank transform ANOVA";
  t.columns = {plain("Effect", "effect"), col("F", "$F$", {"F"}), col("df1", "$\\mathit{df}_1$", {"df1"}),
               col("df2", "$\\mathit{df}_2$", {"df2"}), kP, kPes};
  std::vector<std::string> order = d.effects();
  for (const auto& [e, _] : art)
    if (std::find(order.begin(), order.end(), e) == order.end()) order.push_back(e);
  for (const auto& name : order) {
    auto it = art.find(name);
    if (it == art.end()) continue;
    const ArtEffect& e = it->second;
    t.rows.push_back({text_cell(effect_display(name, d)), num_cell(fmt_num(e.F, style), e.F),
                      num_cell(fmt_df(e.df1, style), e.df1), num_cell(fmt_df(e.df2, style), e.df2),
                      p_cell(e.p, alpha, style), num_cell(fmt_unit(e.pes, style), e.pes)});
  }
  t.note = "Responses aligned for each effect and ranked (Wobbrock et al. 2011); each effect tested against the "
           "pooled within-subject residual of its ranks, as ARTool's art(y ~ ... + Error(subject)).";
  return t;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : ""; }

// LaTeX text of a cell: escaped, with the few symbols the report writes in math mode.
std::string latex_text(const std::string& s) {
  std::string out = latex_escape(s);
  auto replace_all = [&out](const std::string& from, const std::string& to) {
    for (std::size_t i = 0; (i = out.find(from, i)) != std::string::npos; i += to.size()) out.replace(i, from.size(), to);
  };
  replace_all("\u00d7", "$\\times$");
  replace_all("\u03b5", "$\\varepsilon$");
  replace_all("\u03b7\u00b2p", "$\\eta^2_p$");
  replace_all("\u03c7\u00b2", "$\\chi^2$");
  replace_all("< ", "$<$ ");
  replace_all("> ", "$>$ ");
  return out;
}

}  // namespace

bool normality_rejected(const MetricStats& s, double alpha) {
  return std::any_of(s.shapiro.begin(), s.shapiro.end(), [&](const auto& kv) { return significant(kv.second.p, alpha); });
}

std::vector<Table> measure_tables(const std::string& metric, const MetricStats& s, const DesignInfo& d,
                                  const std::string& unit, double alpha, Style style, bool nonparametric) {
  std::vector<Table> out;
  const bool ordinal = s.kind == "ordinal";
  out.push_back(descriptives_table(metric, s.descriptives, d, unit, style, ordinal));
  if (!ordinal) {
    if (!s.shapiro.empty()) out.push_back(shapiro_table(metric, s, d, alpha, style));
    if (!s.anova.empty() || s.anova_1way) out.push_back(anova_table(metric, s, d, alpha, style));
    if (!s.posthoc.empty())
      out.push_back(ttest_table(metric + "_posthoc", "Post hoc paired t tests (Bonferroni)", s.posthoc, alpha, style));
    for (const auto& f : d.factors)
      if (auto it = s.posthoc_factors.find(f.name); it != s.posthoc_factors.end())
        out.push_back(ttest_table(metric + "_posthoc_" + f.name,
                                  fmt::format("Post hoc paired t tests of the {} levels (subject means over the other "
                                              "factors; Bonferroni)", f.name),
                                  it->second, alpha, style));
  }
  if (ordinal || nonparametric) {
    const std::string prefix = ordinal ? "" : "Non-parametric: ";
    if (!s.ranks.art.empty()) {
      out.push_back(art_table(metric + "_art", s.ranks.art, d, alpha, style));
      out.back().caption = prefix + out.back().caption;
    }
    if (s.ranks.friedman) {
      out.push_back(friedman_table(metric + "_friedman", *s.ranks.friedman, alpha, style));
      out.back().caption = prefix + out.back().caption;
    }
    if (!s.ranks.posthoc.empty()) {
      out.push_back(wilcoxon_table(metric + "_wilcoxon", s.ranks.posthoc, alpha, style));
      out.back().caption = prefix + out.back().caption;
    }
  }
  return out;
}

Table preferences_table(const std::map<std::string, int>& counts, const DesignInfo& d) {
  Table t;
  t.id = "preferences";
  t.caption = "Preferred condition";
  t.columns = {plain("Condition", "condition"), plain("Subjects", "subjects")};
  std::vector<std::string> order = d.labels();
  for (const auto& [c, _] : counts)
    if (std::find(order.begin(), order.end(), c) == order.end()) order.push_back(c);
  for (const auto& c : order) t.rows.push_back({cond_cell(c, d), int_cell(counts.count(c) ? counts.at(c) : 0)});
  return t;
}

std::string table_html(const Table& t) {
  std::string h = "<table><caption>" + html_escape(t.caption) + "</caption><thead><tr>";
  for (const auto& c : t.columns) h += "<th>" + c.html + "</th>";
  h += "</tr></thead><tbody>";
  for (const auto& row : t.rows) {
    h += "<tr>";
    for (const auto& c : row) {
      std::string cls = c.num ? "num" : "";
      if (c.bold) cls += cls.empty() ? "sig" : " sig";
      h += cls.empty() ? "<td>" : "<td class=\"" + cls + "\">";
      if (!c.swatch.empty()) h += "<span class=\"swatch\" style=\"background:" + html_escape(c.swatch) + "\"></span>";
      for (int i = 0; i < c.indent; ++i) h += "&nbsp;&nbsp;";
      h += html_escape(c.text) + "</td>";
    }
    h += "</tr>";
  }
  h += "</tbody>";
  if (!t.note.empty())
    h += fmt::format("<tfoot><tr><td colspan=\"{}\">{}</td></tr></tfoot>", t.columns.size(), html_escape(t.note));
  return h + "</table>";
}

std::string table_csv(const Table& t) {
  std::string out;
  std::string line;
  for (const auto& c : t.columns)
    for (const auto& name : c.csv) {
      if (!line.empty()) line += ',';
      line += csv_field(name);
    }
  out += line + "\n";
  for (const auto& row : t.rows) {
    line.clear();
    bool first = true;
    for (std::size_t i = 0; i < row.size(); ++i) {
      const Cell& c = row[i];
      const std::size_t width = t.columns[i].csv.size();
      for (std::size_t k = 0; k < width; ++k) {
        std::string v;
        if (!c.values.empty()) v = k < c.values.size() ? csv_number(c.values[k]) : "";
        else if (k == 0) v = csv_field(c.text);
        if (!first) line += ',';
        line += v;
        first = false;
      }
    }
    out += line + "\n";
  }
  return out;
}

std::string table_latex(const Table& t) {
  std::string spec;
  for (std::size_t i = 0; i < t.columns.size(); ++i) {
    const bool num = !t.rows.empty() && t.rows[0][i].num;
    spec += num ? "r" : "l";
  }
  std::string out = fmt::format("% {} (nudge report; needs \\usepackage{{booktabs}})\n", t.caption);
  out += "\\begin{table}[tbp]\n  \\centering\n";
  out += "  \\caption{" + latex_text(t.caption) + "}\n";
  out += "  \\label{tab:" + t.id + "}\n";
  out += "  \\begin{tabular}{" + spec + "}\n    \\toprule\n    ";
  for (std::size_t i = 0; i < t.columns.size(); ++i) out += (i ? " & " : "") + t.columns[i].latex;
  out += " \\\\\n    \\midrule\n";
  for (const auto& row : t.rows) {
    out += "    ";
    for (std::size_t i = 0; i < row.size(); ++i) {
      const Cell& c = row[i];
      std::string text = latex_text(c.text);
      if (c.indent > 0) text = "\\quad " + text;
      if (c.bold && !text.empty()) text = "\\textbf{" + text + "}";
      out += (i ? " & " : "") + text;
    }
    out += " \\\\\n";
  }
  out += "    \\bottomrule\n  \\end{tabular}\n";
  if (!t.note.empty()) out += "  \\par\\smallskip{\\footnotesize " + latex_text(t.note) + "}\n";
  out += "\\end{table}\n";
  return out;
}

}  // namespace nudge::report::detail
