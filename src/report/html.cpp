// The self-contained report page: sentences, tables, figures (the Vega-Lite specs rendered
// in the browser by the inlined bundles), warnings and protocol.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <regex>
#include <set>

#include "internal.hpp"
#include "nudge/report/format.hpp"

namespace nudge::report::detail {

namespace {

// Makes text safe inside <script>: "</script" (any case) would end the element early.
std::string script_safe(std::string text) {
  for (std::size_t i = 0; (i = text.find("</", i)) != std::string::npos; i += 3) {
    std::string next = text.substr(i + 2, 6);
    std::transform(next.begin(), next.end(), next.begin(), ::tolower);
    if (next == "script") text.replace(i, 2, "<\\/");
  }
  return text;
}

// ---- HTML helpers -------------------------------------------------------------------------

// A sentence as HTML in which "p < 0.001", "F(1, 9) = 25.852" never break across lines.
std::string sentence_html(const std::string& text) {
  std::string h = html_escape(text);
  auto replace_all = [&h](const std::string& from, const std::string& to) {
    for (std::size_t i = 0; (i = h.find(from, i)) != std::string::npos; i += to.size()) h.replace(i, from.size(), to);
  };
  replace_all(" = ", "&nbsp;=&nbsp;");
  replace_all(" &lt; ", "&nbsp;&lt;&nbsp;");
  h = std::regex_replace(h, std::regex(R"(F\(([^,()]+), ([^()]+)\))"), "F($1,&nbsp;$2)");
  return h;
}

std::string td(const std::string& s, bool num = true) {
  return fmt::format("<td{}>{}</td>", num ? " class=\"num\"" : "", html_escape(s));
}

std::string p_cell(double p, double alpha) {
  const bool sig = std::isfinite(p) && p < alpha;
  return fmt::format("<td class=\"num{}\">{}</td>", sig ? " sig" : "", html_escape(fmt_p_value(p)));
}

std::string cond_cell(const std::string& c) {
  auto it = kConditionColours.find(c);
  const std::string colour = it != kConditionColours.end() ? it->second : "#888888";
  return fmt::format("<td><span class=\"swatch\" style=\"background:{}\"></span>{}</td>", colour, html_escape(c));
}

std::string descriptives_table(const std::map<std::string, Descriptive>& d, const std::string& unit) {
  std::string h = fmt::format(
      "<table><caption>Descriptive statistics{}</caption><thead><tr><th>Condition</th><th>n</th><th>Mean</th>"
      "<th>SD</th><th>95% CI</th></tr></thead><tbody>",
      unit.empty() ? "" : " [" + html_escape(unit) + "]");
  for (const auto& c : ordered_conditions(d)) {
    const auto& x = d.at(c);
    h += "<tr>" + cond_cell(c) + td(std::to_string(x.n)) + td(fmt3(x.mean)) + td(fmt3(x.sd)) +
         td(fmt::format("[{}, {}]", fmt3(x.ci95_lower), fmt3(x.ci95_upper))) + "</tr>";
  }
  return h + "</tbody></table>";
}

std::string metric_tables(const MetricStats& s, const std::string& unit, double alpha) {
  std::string h = "<div class=\"tables\">" + descriptives_table(s.descriptives, unit);
  if (!s.shapiro.empty()) {
    h += "<table><caption>Shapiro-Wilk normality test</caption><thead><tr><th>Condition</th><th>W</th><th>p</th>"
         "</tr></thead><tbody>";
    for (const auto& c : kConditions)
      if (auto it = s.shapiro.find(c); it != s.shapiro.end())
        h += "<tr>" + cond_cell(c) + td(fmt3(it->second.W)) + p_cell(it->second.p, alpha) + "</tr>";
    for (const auto& [c, t] : s.shapiro)
      if (std::find(kConditions.begin(), kConditions.end(), c) == kConditions.end())
        h += "<tr>" + cond_cell(c) + td(fmt3(t.W)) + p_cell(t.p, alpha) + "</tr>";
    h += "</tbody></table>";
  }
  if (!s.anova_2way.empty() || s.anova_1way) {
    h += "<table><caption>Repeated-measures ANOVA</caption><thead><tr><th>Effect</th><th>F</th><th>df1</th>"
         "<th>df2</th><th>p</th><th>&eta;<sup>2</sup><sub>p</sub></th></tr></thead><tbody>";
    const std::pair<const char*, const char*> effects[] = {{"involvement", "Involvement (S vs. T)"},
                                                           {"coupling", "Coupling (PV vs. VV)"},
                                                           {"involvement:coupling", "Involvement &times; coupling"}};
    for (const auto& [key, name] : effects)
      if (auto it = s.anova_2way.find(key); it != s.anova_2way.end()) {
        const auto& e = it->second;
        h += fmt::format("<tr><td>{}</td>", name) + td(fmt3(e.F)) + td(fmt_df(e.df1)) + td(fmt_df(e.df2)) +
             p_cell(e.p, alpha) + td(fmt3(e.pes)) + "</tr>";
      }
    if (s.anova_1way) {
      const auto& o = *s.anova_1way;
      h += "<tr><td>Condition (one-way)</td>" + td(fmt3(o.F)) + td(fmt_df(o.df1)) + td(fmt_df(o.df2)) +
           p_cell(o.p, alpha) + td("") + "</tr>";
      if (o.gg_epsilon)
        h += fmt::format("<tr><td>&nbsp;&nbsp;Greenhouse-Geisser (&epsilon; = {})</td>", fmt3(*o.gg_epsilon)) +
             td(fmt3(o.F)) + td(fmt_df(o.gg_df1.value_or(NAN))) + td(fmt_df(o.gg_df2.value_or(NAN))) +
             p_cell(o.gg_p.value_or(NAN), alpha) + td("") + "</tr>";
      if (o.hf_epsilon)
        h += fmt::format("<tr><td>&nbsp;&nbsp;Huynh-Feldt (&epsilon; = {})</td>", fmt3(*o.hf_epsilon)) +
             td(fmt3(o.F)) + td("") + td("") + p_cell(o.hf_p.value_or(NAN), alpha) + td("") + "</tr>";
    }
    h += "</tbody>";
    if (s.anova_1way) {
      const auto& o = *s.anova_1way;
      std::string foot = fmt::format("Reported: {} ({}).",
                                     fmt_F(o.reported_F, o.reported_df1, o.reported_df2, o.reported_p),
                                     o.reported_correction != "none" ? o.reported_correction + " correction"
                                     : o.mauchly ? "sphericity assumed" : "uncorrected");
      if (o.mauchly)
        foot += fmt::format(" Mauchly's test: W = {}, {}.", fmt3(o.mauchly->W), fmt_p(o.mauchly->p));
      else
        foot += " Mauchly's test: not available (it needs at least as many subjects as conditions).";
      h += "<tfoot><tr><td colspan=\"6\">" + html_escape(foot) + "</td></tr></tfoot>";
    }
    h += "</table>";
  }
  if (!s.posthoc.empty()) {
    h += "<table><caption>Post hoc paired t tests (Bonferroni)</caption><thead><tr><th>Pair</th><th>t</th>"
         "<th>df</th><th>p</th><th>p<sub>Bonf</sub></th></tr></thead><tbody>";
    for (const auto& t : s.posthoc)
      h += "<tr>" + td(t.a + " vs. " + t.b, false) + td(fmt3(t.statistic)) + td(fmt_df(t.df_or_z)) +
           td(fmt_p_value(t.p)) + p_cell(t.p_bonf, alpha) + "</tr>";
    h += "</tbody></table>";
  }
  return h + "</div>";
}

std::string likert_tables(const LikertStats& s, double alpha) {
  std::string h = "<div class=\"tables\">" + descriptives_table(s.descriptives, "1-9");
  if (s.friedman) {
    const auto& f = *s.friedman;
    h += "<table><caption>Friedman test</caption><thead><tr><th>&chi;<sup>2</sup></th><th>df</th><th>p</th>"
         "<th>Kendall's W</th></tr></thead><tbody><tr>" +
         td(fmt3(f.chisq)) + td(fmt_df(f.df)) + p_cell(f.p, alpha) + td(f.kendall_W ? fmt3(*f.kendall_W) : "") +
         "</tr></tbody></table>";
  }
  if (!s.posthoc.empty()) {
    h += "<table><caption>Post hoc Wilcoxon signed-rank tests (Bonferroni)</caption><thead><tr><th>Pair</th>"
         "<th>V</th><th>z</th><th>p</th><th>p<sub>Bonf</sub></th></tr></thead><tbody>";
    for (const auto& t : s.posthoc)
      h += "<tr>" + td(t.a + " vs. " + t.b, false) + td(fmt3(t.statistic)) + td(fmt3(t.df_or_z)) +
           td(fmt_p_value(t.p)) + p_cell(t.p_bonf, alpha) + "</tr>";
    h += "</tbody></table>";
  }
  return h + "</div>";
}

std::string preferences_section(const std::map<std::string, int>& counts, int n_subjects) {
  int total = 0, shared = 0;
  for (const auto& [c, k] : counts) {
    total += k;
    if (c.rfind("S+", 0) == 0) shared += k;
  }
  const int n = n_subjects > 0 ? n_subjects : total;
  std::string h = "<table><caption>Preferred condition</caption><thead><tr><th>Condition</th><th>Subjects</th>"
                  "</tr></thead><tbody>";
  std::vector<std::string> order(kConditions.begin(), kConditions.end());
  for (const auto& [c, _] : counts)
    if (std::find(order.begin(), order.end(), c) == order.end()) order.push_back(c);
  std::string best;
  int best_count = -1;
  for (const auto& c : order) {
    const int k = counts.count(c) ? counts.at(c) : 0;
    if (k > best_count) best = c, best_count = k;
    h += "<tr>" + cond_cell(c) + td(std::to_string(k)) + "</tr>";
  }
  h += "</tbody></table>";
  std::string sentence =
      fmt::format("{} of {} subjects found a shared-control condition (S+PV or S+VV) to be the most effective. ",
                  shared, n);
  if (best_count > 0)
    sentence += fmt::format("{} of {} subjects chose {} as the most effective condition.", best_count, n, best);
  return "<p class=\"sentences\">" + html_escape(sentence) + "</p>" + h;
}

constexpr const char* kCss = R"CSS(
:root { --ink:#1a1a1a; --muted:#666; --rule:#d0d0d0; --accent:#2166ac; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.5 "Source Serif Pro", Georgia, "Times New Roman", serif; color: var(--ink);
       background: #f4f4f2; }
main { max-width: 1120px; margin: 0 auto; padding: 28px 36px 48px; background: #fff;
       box-shadow: 0 0 12px rgba(0,0,0,.06); }
header h1 { font: 600 26px/1.2 Helvetica, Arial, sans-serif; margin: 0 0 4px; }
header .meta { color: var(--muted); font: 13px Helvetica, Arial, sans-serif; }
h2 { font: 600 19px Helvetica, Arial, sans-serif; margin: 34px 0 8px; padding-bottom: 4px;
     border-bottom: 1px solid var(--rule); }
h3 { font: 600 16px Helvetica, Arial, sans-serif; margin: 22px 0 6px; }
figure { margin: 12px 0 0; }
.panels { display: grid; grid-template-columns: repeat(4, 1fr); gap: 6px; justify-items: center; }
.panel { min-height: 250px; }
.panel.empty { width: 230px; padding-top: 8px; color: var(--muted); font: 13px Helvetica, Arial, sans-serif; }
figcaption { font-size: 14px; color: #333; margin-top: 6px; }
figcaption .legend span { white-space: nowrap; margin-right: 10px; font-family: Helvetica, Arial, sans-serif;
                          font-size: 12px; }
.swatch { display: inline-block; width: 11px; height: 11px; margin-right: 6px; border: 1px solid #333;
          vertical-align: -1px; }
p.sentences { max-width: 880px; text-align: justify; }
.tables { display: flex; flex-wrap: wrap; gap: 12px 28px; align-items: flex-start; }
table { border-collapse: collapse; font: 13px Helvetica, Arial, sans-serif; margin: 6px 0; }
caption { text-align: left; font-weight: 600; padding-bottom: 4px; }
thead th { border-top: 1.5px solid #000; border-bottom: 1px solid #000; padding: 3px 9px; text-align: left; }
tbody td { padding: 2px 9px; }
tbody tr:last-child td { border-bottom: 1.5px solid #000; }
tfoot td { color: var(--muted); font-size: 12px; padding-top: 3px; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.sig { font-weight: 700; }
.warnings { background: #fff8e1; border-left: 4px solid #f0b400; padding: 8px 14px; }
.warnings li { font: 13px Helvetica, Arial, sans-serif; }
.snapshot img { max-width: 100%; border: 1px solid var(--rule); }
.files a { font: 13px Helvetica, Arial, sans-serif; margin-right: 12px; color: var(--accent); }
footer { margin-top: 36px; color: var(--muted); font: 12px Helvetica, Arial, sans-serif; }
@media (max-width: 980px) { .panels { grid-template-columns: repeat(2, 1fr); } }
@media print { body { background: #fff; } main { box-shadow: none; } }
)CSS";

constexpr const char* kBootJs = R"JS(
(function () {
  var figs = JSON.parse(document.getElementById('nudge-figures').textContent);
  var done = 0;
  figs.forEach(function (f) {
    var el = document.getElementById(f.id);
    vegaEmbed(el, f.spec, { actions: false, renderer: 'svg' }).then(function () {
      el.setAttribute('data-rendered', 'true');
      if (++done === figs.length) document.body.setAttribute('data-charts-ready', 'true');
    }).catch(function (e) {
      el.textContent = 'This chart could not be rendered: ' + e.message;
      console.error('nudge report: chart ' + f.id + ' failed: ' + e.message);
    });
  });
})();
)JS";

std::string now_utc() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

}  // namespace

std::string page_html(const fs::path& study_dir, const Inputs& in, const std::vector<Panel>& panels,
                      const json& figures, const ReportResult& result, const fs::path& assets,
                      const ReportOptions& options) {
  const StudyStats& stats = in.stats;
  const json& protocol = in.protocol;
  const auto& prefs = in.preferences;
  auto units = in.units;
  const fs::path out_dir = study_dir / "report";
  std::string all_warnings_html;
  for (const auto& w : stats.warnings) all_warnings_html += "<li>stats: " + html_escape(w) + "</li>";
  for (const auto& w : result.warnings) all_warnings_html += "<li>report: " + html_escape(w) + "</li>";

  std::string h;
  h.reserve(1400000);
  h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
       "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">";
  std::string study_name = fs::absolute(study_dir).lexically_normal().filename().string();
  if (study_name.empty()) study_name = fs::absolute(study_dir).lexically_normal().parent_path().filename().string();
  h += "<title>" + html_escape(options.title) + " - " + html_escape(study_name) + "</title>";
  h += "<style>" + std::string(kCss) + "</style></head><body><main>";
  h += "<header><h1>" + html_escape(options.title) + "</h1><div class=\"meta\">Study <b>" + html_escape(study_name) +
       "</b>";
  if (stats.n_subjects > 0) h += fmt::format(" &middot; {} subjects", stats.n_subjects);
  h += " &middot; generated " + now_utc() + " by <code>nudge report</code></div></header>";

  h += "<h2>Figure 4</h2><figure><div class=\"panels\">";
  std::set<std::string> drawn;
  for (const auto& f : figures) drawn.insert(f["id"].get<std::string>());
  for (const auto& p : panels)
    h += drawn.count(p.id) ? fmt::format("<div class=\"panel\" id=\"{}\"></div>", p.id)
                           : fmt::format("<div class=\"panel empty\" id=\"{}\"><b>{}</b><br>no data in stats.json</div>",
                                         p.id, html_escape(p.title));
  h += "</div><figcaption><p><b>Fig. 4.</b> Experimental evaluation. Mean and 95% confidence interval of "
       "(a) completion time, (b) trajectory length, (c) angular motion, and (d) perceived effectiveness of the "
       "four feedback conditions";
  if (options.subject_points) h += "; faint dots are the means of individual subjects";
  h += ".</p><p class=\"legend\">";
  h += "<span><span class=\"swatch\" style=\"background:#2166ac\"></span>S+PV shared control, position-velocity</span>"
       "<span><span class=\"swatch\" style=\"background:#67a9cf\"></span>S+VV shared control, velocity-velocity</span>"
       "<span><span class=\"swatch\" style=\"background:#b2182b\"></span>T+PV teleoperation, position-velocity</span>"
       "<span><span class=\"swatch\" style=\"background:#ef8a62\"></span>T+VV teleoperation, velocity-velocity</span>";
  h += "</p>";
  if (!result.svgs.empty()) {
    h += "<p class=\"files\">Figures as SVG: ";
    for (const auto& s : result.svgs)
      h += fmt::format("<a href=\"{0}\">{0}</a>", html_escape(s.filename().string()));
    h += "</p>";
  }
  h += "</figcaption></figure>";

  if (const fs::path snap = out_dir / "snapshot.png"; fs::is_regular_file(snap)) {
    h += "<h2>Simulation snapshot</h2><figure class=\"snapshot\"><img alt=\"snapshot of the simulated setup\" "
         "src=\"data:image/png;base64," + base64_encode(read_file(snap)) + "\"></figure>";
  }

  for (const auto& p : panels) {
    if (p.metric == "likert") continue;
    auto it = stats.metrics.find(p.metric);
    if (it == stats.metrics.end()) continue;
    h += fmt::format("<h2 id=\"metric-{}\">{}</h2>", p.metric, html_escape(p.title));
    h += "<p class=\"sentences\">" + sentence_html(metric_sentences(p.metric, it->second, options.alpha)) + "</p>";
    h += metric_tables(it->second, units[p.metric], options.alpha);
  }
  if (stats.likert) {
    h += "<h2 id=\"metric-likert\">(d) Perceived effectiveness</h2>";
    h += "<p class=\"sentences\">" + sentence_html(likert_sentences(*stats.likert, options.alpha)) + "</p>";
    h += likert_tables(*stats.likert, options.alpha);
  }
  if (!prefs.empty()) h += "<h2 id=\"preferences\">Preferred condition</h2>" + preferences_section(prefs, stats.n_subjects);

  h += "<h2 id=\"warnings\">Warnings</h2>";
  h += all_warnings_html.empty() ? "<p>None.</p>" : "<ul class=\"warnings\">" + all_warnings_html + "</ul>";
  if (protocol.is_object() && !protocol.empty()) {
    h += "<h2 id=\"protocol\">Protocol</h2>";
    std::vector<std::string> facts;
    if (protocol.contains("design") && protocol["design"].is_string())
      facts.push_back("Design: " + protocol["design"].get<std::string>() + ".");
    const bool has_subjects = protocol.contains("subjects") && protocol["subjects"].is_array();
    if (has_subjects) facts.push_back(fmt::format("{} subjects planned.", protocol["subjects"].size()));
    if (protocol.contains("repetitions") && protocol["repetitions"].is_number_integer())
      facts.push_back(fmt::format("{} repetitions per condition.", protocol["repetitions"].get<int>()));
    if (protocol.contains("seed") && protocol["seed"].is_number())
      facts.push_back("Seed " + protocol["seed"].dump() + ".");
    std::string text;
    for (const auto& f : facts) text += (text.empty() ? "" : " ") + f;
    if (!text.empty()) h += "<p>" + html_escape(text) + "</p>";
    if (has_subjects) {
      std::string rows;
      for (const auto& subj : protocol["subjects"]) {
        if (!subj.is_object() || !subj.contains("block_order") || !subj["block_order"].is_array()) continue;
        std::string order;
        for (const auto& c : subj["block_order"]) order += (order.empty() ? "" : " \u2192 ") + (c.is_string() ? c.get<std::string>() : c.dump());
        const std::string id = subj.contains("id") && subj["id"].is_string() ? subj["id"].get<std::string>()
                                                                               : subj.value("id", json()).dump();
        rows += "<tr>" + td(id, false) + td(order, false) + "</tr>";
      }
      if (!rows.empty())
        h += "<details><summary>Block order per subject</summary><table><thead><tr><th>Subject</th><th>Block "
             "order</th></tr></thead><tbody>" + rows + "</tbody></table></details>";
    }
    h += "<details><summary>protocol.json</summary><pre>" + html_escape(protocol.dump(2)) + "</pre></details>";
  }
  h += fmt::format("<footer>Significance level &alpha; = {}. Numbers rounded to 3 decimals; p values below 0.001 "
                   "shown as p &lt; 0.001. Charts: Vega-Lite, rendered offline from inlined bundles.</footer>",
                   fmt3(options.alpha));
  h += "</main>";

  for (const char* f : {"vega.min.js", "vega-lite.min.js", "vega-embed.min.js"})
    h += "<script>" + script_safe(read_file(assets / f)) + "\n</script>";
  json page_figs = json::array();
  for (const auto& f : figures) page_figs.push_back({{"id", f["id"]}, {"spec", f["spec"]}});
  // "<" as \u003c keeps the JSON inert inside <script> whatever the subject ids contain.
  std::string figs_json;
  for (char c : page_figs.dump()) figs_json += c == '<' ? std::string("\\u003c") : std::string(1, c);
  h += "<script type=\"application/json\" id=\"nudge-figures\">" + figs_json + "</script>";
  h += "<script>" + std::string(kBootJs) + "</script></body></html>\n";

  return h;
}

}  // namespace nudge::report::detail
