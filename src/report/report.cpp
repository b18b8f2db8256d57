// Study report writer: reads a study folder, builds one Vega-Lite spec per Fig. 4 panel, writes
// a self-contained index.html (bundles inlined) and renders the SVG figures in node.
#include "nudge/report/report.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "nudge/report/format.hpp"

extern char** environ;

namespace nudge::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kAssetFiles[] = {"vega.min.js", "vega-lite.min.js", "vega-embed.min.js", "render_svg.cjs"};

struct Panel {
  std::string id, file, letter, metric, title, axis_title;
};

// Shared control in blue, teleoperation in red; position-velocity dark, velocity-velocity light.
const std::map<std::string, std::string> kConditionColours = {
    {"S+PV", "#2166ac"}, {"S+VV", "#67a9cf"}, {"T+PV", "#b2182b"}, {"T+VV", "#ef8a62"}};

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("cannot read {}", p.string()));
  std::stringstream buf;
  buf << in.rdbuf();
  return buf.str();
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error(fmt::format("cannot write {}", p.string()));
}

bool has_assets(const fs::path& dir) {
  if (dir.empty()) return false;
  std::error_code ec;
  for (const char* f : kAssetFiles)
    if (!fs::is_regular_file(dir / f, ec)) return false;
  return true;
}

fs::path executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path{} : exe.parent_path();
}

std::optional<fs::path> find_in_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/local/bin:/usr/bin:/bin");
  std::string d;
  while (std::getline(dirs, d, ':')) {
    if (d.empty()) continue;
    const fs::path candidate = fs::path(d) / name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

// Makes text safe inside <script>: "</script" (any case) would end the element early.
std::string script_safe(std::string text) {
  for (std::size_t i = 0; (i = text.find("</", i)) != std::string::npos; i += 3) {
    std::string next = text.substr(i + 2, 6);
    std::transform(next.begin(), next.end(), next.begin(), ::tolower);
    if (next == "script") text.replace(i, 2, "<\\/");
  }
  return text;
}

std::vector<std::string> ordered_conditions(const std::map<std::string, Descriptive>& d) {
  std::vector<std::string> out;
  for (const auto& c : kConditions)
    if (d.count(c)) out.push_back(c);
  for (const auto& [c, _] : d)
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  return out;
}

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// The four Fig. 4 panels, axis titles in these units (time, length, angle).
std::vector<Panel> make_panels(std::map<std::string, std::string> units) {
  return {
      {"fig4a", "fig4a_time.svg", "a", "time", "(a) Completion time", "Completion time [" + units["time"] + "]"},
      {"fig4b", "fig4b_length.svg", "b", "length", "(b) Trajectory length", "Trajectory length [" + units["length"] + "]"},
      {"fig4c", "fig4c_angle.svg", "c", "angle", "(c) Angular motion", "Angular motion [" + units["angle"] + "]"},
      {"fig4d", "fig4d_likert.svg", "d", "likert", "(d) Perceived effectiveness", "Perceived effectiveness [1-9]"},
  };
}

const std::map<std::string, std::string> kDefaultUnits = {{"time", "s"}, {"length", "m"}, {"angle", "rad"}};

// One Fig. 4 panel: bars = mean, error bars = 95 % CI, faint dots = subject means.
json panel_spec(const Panel& panel, const std::map<std::string, Descriptive>& desc,
                const std::vector<SubjectPoint>& points, bool likert) {
  const auto conds = ordered_conditions(desc);
  json means = json::array();
  for (const auto& c : conds) {
    const auto& d = desc.at(c);
    means.push_back({{"condition", c}, {"mean", finite_or_null(d.mean)}, {"lo", finite_or_null(d.ci95_lower)},
                     {"hi", finite_or_null(d.ci95_upper)}, {"sd", finite_or_null(d.sd)}, {"n", d.n}});
  }
  json colours = json::array();
  for (const auto& c : conds) {
    auto it = kConditionColours.find(c);
    colours.push_back(it != kConditionColours.end() ? it->second : "#888888");
  }
  // x is the condition index on a linear scale, so bars, error bars and the jittered subject dots
  // share one centre per condition (a band scale + xOffset shifts the layers apart).
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < conds.size(); ++i) index[conds[i]] = static_cast<int>(i);
  for (auto& m : means) m["pos"] = index[m["condition"].get<std::string>()];
  // Deterministic jitter: subjects spread evenly across the bar, same offset in every panel.
  std::set<std::string> subject_ids;
  for (const auto& p : points) subject_ids.insert(p.subject);
  std::map<std::string, double> jitter;
  int k = 0;
  for (const auto& s : subject_ids) {
    jitter[s] = subject_ids.size() > 1 ? -0.22 + 0.44 * k / double(subject_ids.size() - 1) : 0.0;
    ++k;
  }
  json dots = json::array();
  for (const auto& p : points)
    if (desc.count(p.condition))
      dots.push_back({{"condition", p.condition}, {"subject", p.subject}, {"value", p.value},
                      {"pos", index[p.condition] + jitter[p.subject]}});

  const double n_cond = static_cast<double>(conds.size());
  const double width_px = 200.0, bar_px = std::round(0.62 * width_px / n_cond);
  json y_scale = likert ? json{{"domain", {1, 9}}, {"nice", false}} : json{{"zero", true}};
  json y_axis = {{"title", panel.axis_title}, {"grid", true}, {"tickCount", 6}};
  if (likert) y_axis["values"] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  json tick_values = json::array();
  for (std::size_t i = 0; i < conds.size(); ++i) tick_values.push_back(i);
  // Vega expression: an array literal of the names (JSON strings are valid expression strings).
  const std::string label_expr = json(conds).dump() + "[datum.value]";
  const json x = {{"field", "pos"}, {"type", "quantitative"},
                  {"scale", {{"domain", {-0.6, n_cond - 0.4}}, {"nice", false}, {"zero", false}}},
                  {"axis", {{"title", "Condition"}, {"values", tick_values}, {"labelExpr", label_expr},
                            {"grid", false}, {"labelFontWeight", "bold"}, {"labelFontSize", 11}}}};
  const json colour = {{"field", "condition"}, {"type", "nominal"},
                       {"scale", {{"domain", conds}, {"range", colours}}}, {"legend", nullptr}};

  // The data sit in top-level named datasets, apart from the spec's structure: node renders a
  // figure from a template prepared with stand-in data (SvgRenderer::prepare) when they match.
  json bar = {{"data", {{"name", "means"}}},
              {"mark", {{"type", "bar"}, {"size", bar_px}, {"opacity", 0.85}, {"stroke", "#333333"},
                        {"strokeWidth", 0.6}}},
              {"encoding",
               {{"x", x},
                {"y", {{"field", "mean"}, {"type", "quantitative"}, {"scale", y_scale}, {"axis", y_axis}}},
                {"color", colour},
                {"tooltip", json::array({{{"field", "condition"}, {"title", "Condition"}},
                                         {{"field", "mean"}, {"format", ".3f"}, {"title", "Mean"}},
                                         {{"field", "lo"}, {"format", ".3f"}, {"title", "95% CI lower"}},
                                         {{"field", "hi"}, {"format", ".3f"}, {"title", "95% CI upper"}},
                                         {{"field", "n"}, {"title", "n"}}})}}}};
  if (likert) bar["encoding"]["y2"] = {{"datum", 1}};
  json err = {{"data", {{"name", "means"}}},
              {"mark", {{"type", "errorbar"}, {"ticks", {{"size", 14}}}, {"color", "#111111"}, {"thickness", 1.5}}},
              {"encoding",
               {{"x", x},
                {"y", {{"field", "lo"}, {"type", "quantitative"}, {"scale", y_scale}, {"axis", y_axis}}},
                {"y2", {{"field", "hi"}}}}}};
  json layers = json::array({bar});
  if (!dots.empty())
    layers.push_back(
        {{"data", {{"name", "dots"}}},
         {"mark", {{"type", "circle"}, {"size", 18}, {"opacity", 0.45}, {"color", "#222222"}}},
         {"encoding",
          {{"x", x},
           {"y", {{"field", "value"}, {"type", "quantitative"}, {"scale", y_scale}, {"axis", y_axis}}},
           {"tooltip", json::array({{{"field", "subject"}, {"title", "Subject"}},
                                    {{"field", "value"}, {"format", ".3f"}, {"title", "Subject mean"}}})}}}});
  layers.push_back(err);
  json datasets = {{"means", means}};
  if (!dots.empty()) datasets["dots"] = dots;

  return {{"width", width_px},
          {"datasets", datasets},
          {"height", 230},
          {"background", "white"},
          {"padding", 6},
          {"title", {{"text", panel.title}, {"anchor", "start"}, {"fontSize", 13}, {"fontWeight", "bold"}}},
          {"layer", layers},
          {"config",
           {{"font", "Helvetica, Arial, sans-serif"},
            {"view", {{"stroke", nullptr}}},
            {"axis", {{"labelFontSize", 11}, {"titleFontSize", 12}, {"titleFontWeight", "normal"},
                      {"gridColor", "#e6e6e6"}, {"domainColor", "#333333"}, {"tickColor", "#333333"}}},
            {"axisX", {{"grid", false}}}}}};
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

// Waits for node and turns its exit status and stderr into "" (success) or the reason.
std::string node_outcome(pid_t pid, const fs::path& node, const fs::path& err_file) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return "waitpid failed";
  std::string err;
  try {
    err = read_file(err_file);
  } catch (const std::exception&) {
  }
  std::error_code ec;
  fs::remove(err_file, ec);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return "";
  if (err.size() > 2000) err = err.substr(0, 2000) + "...";
  return fmt::format("{} exited with status {}: {}", node.string(), WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                     err);
}

// Runs `node render_svg.cjs job.json`; returns "" on success, else the reason.
std::string run_node(const fs::path& node, const fs::path& script, const fs::path& job, const fs::path& err_file) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::string a0 = node.string(), a1 = script.string(), a2 = job.string();
  char* argv[] = {a0.data(), a1.data(), a2.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, node.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return fmt::format("cannot start {}: {}", node.string(), std::strerror(rc));
  return node_outcome(pid, node, err_file);
}

// node as write_report finds it: options.node, $NUDGE_NODE, then PATH.
std::optional<fs::path> resolve_node(const ReportOptions& options) {
  if (!options.node.empty()) return options.node;
  if (const char* env = std::getenv("NUDGE_NODE"); env && *env) return fs::path(env);
  return find_in_path("node");
}

// Writes all of `text` to a pipe; false if the reader is gone. SIGPIPE is blocked for this
// thread during the write and a pending one consumed, so a dead node cannot kill nudge.
bool write_to_pipe(int fd, const std::string& text) {
  sigset_t pipe_set, old;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
  bool ok = true;
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ok = false;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (!ok && errno == EPIPE) {
    const timespec zero{0, 0};
    sigtimedwait(&pipe_set, nullptr, &zero);
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return ok;
}

std::string now_utc() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

// write_report's figures for a study of `conditions`, with stand-in data of the same shape
// (every condition, one subject): the templates that SvgRenderer::prepare hands to node.
json figure_templates(const std::vector<std::string>& conditions, const ReportOptions& options) {
  std::map<std::string, std::string> units = kDefaultUnits;
  for (const auto& [k, v] : options.units) units[k] = v;
  std::map<std::string, Descriptive> desc;
  std::vector<SubjectPoint> points;
  for (const auto& c : conditions) {
    desc[c] = Descriptive{.mean = 1.0, .sd = 0.5, .ci95_lower = 0.5, .ci95_upper = 1.5, .n = 1};
    if (options.subject_points) points.push_back({"S01", c, 1.0});
  }
  json figures = json::array();
  for (const auto& p : make_panels(units))
    figures.push_back({{"id", p.id}, {"spec", panel_spec(p, desc, points, p.metric == "likert")}});
  return figures;
}

}  // namespace

fs::path find_asset_dir(const ReportOptions& options) {
  std::vector<fs::path> candidates;
  if (!options.asset_dir.empty()) {
    if (has_assets(options.asset_dir)) return options.asset_dir;
    candidates.push_back(options.asset_dir);
  } else {
    if (const char* env = std::getenv("NUDGE_REPORT_ASSETS"); env && *env) candidates.emplace_back(env);
    // An installed program (bin/../share) uses its own assets, even where the build tree exists.
    if (const fs::path exe = executable_dir(); !exe.empty())
      candidates.push_back(exe.parent_path() / "share" / "nudge" / "report");
#ifdef NUDGE_REPORT_ASSETS_BUILD
    candidates.emplace_back(NUDGE_REPORT_ASSETS_BUILD);
#endif
#ifdef NUDGE_REPORT_ASSETS_INSTALL
    candidates.emplace_back(NUDGE_REPORT_ASSETS_INSTALL);
#endif
    for (const auto& c : candidates)
      if (has_assets(c)) return c;
  }
  std::string searched;
  for (const auto& c : candidates) searched += "\n  " + c.string();
  throw std::runtime_error(
      "report: the chart bundles (vega.min.js, vega-lite.min.js, vega-embed.min.js, render_svg.cjs) were not "
      "found; searched:" + searched +
      "\nRun `npm ci` in web/report (scripts/setup.sh does it), re-run cmake and rebuild, or set NUDGE_REPORT_ASSETS.");
}

std::shared_ptr<SvgRenderer> SvgRenderer::start(const ReportOptions& options, std::string* why) {
  auto fail = [&](std::string w) -> std::shared_ptr<SvgRenderer> {
    if (why) *why = std::move(w);
    return nullptr;
  };
  fs::path assets;
  try {
    assets = find_asset_dir(options);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  const std::optional<fs::path> node = resolve_node(options);
  if (!node || ::access(node->c_str(), X_OK) != 0)
    return fail(fmt::format("node not found{}", node ? " at " + node->string() : " on PATH"));
  char err_template[] = "/tmp/nudge-render-XXXXXX";
  const int err_fd = ::mkstemp(err_template);
  if (err_fd < 0) return fail(std::string("cannot create a temporary file: ") + std::strerror(errno));
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    ::close(err_fd);
    ::unlink(err_template);
    return fail(std::string("pipe: ") + std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, err_fd, 2);
  const fs::path script = assets / "render_svg.cjs";
  std::string a0 = node->string(), a1 = script.string(), a2 = "--wait", a3 = assets.string();
  char* argv[] = {a0.data(), a1.data(), a2.data(), a3.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, node->c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  ::close(err_fd);
  if (rc != 0) {
    ::close(fds[1]);
    ::unlink(err_template);
    return fail(fmt::format("cannot start {}: {}", node->string(), std::strerror(rc)));
  }
  std::shared_ptr<SvgRenderer> r(new SvgRenderer());
  r->pid_ = pid;
  r->job_fd_ = fds[1];
  r->node_ = *node;
  r->err_file_ = err_template;
  return r;
}

std::string SvgRenderer::finish(bool cancelled) {
  if (pid_ < 0) return "this renderer has already rendered";
  ::close(job_fd_);  // end of the job text (none: cancelled)
  job_fd_ = -1;
  std::string outcome = node_outcome(pid_, node_, err_file_);
  pid_ = -1;
  if (!prepare_file_.empty()) {
    std::error_code ec;
    fs::remove(prepare_file_, ec);
  }
  return cancelled ? "" : outcome;
}

std::string SvgRenderer::prepare(const std::vector<std::string>& conditions, const ReportOptions& options) {
  if (pid_ < 0) return "this renderer has already rendered";
  if (!prepare_file_.empty()) return "this renderer is already prepared";
  char path[] = "/tmp/nudge-render-prepare-XXXXXX";
  const int fd = ::mkstemp(path);
  if (fd < 0) return std::string("cannot create a temporary file: ") + std::strerror(errno);
  ::close(fd);
  prepare_file_ = path;
  try {
    write_file(prepare_file_, json{{"prepare", true}, {"figures", figure_templates(conditions, options)}}.dump());
  } catch (const std::exception& e) {
    return e.what();
  }
  if (!write_to_pipe(job_fd_, prepare_file_.string() + "\n")) return "the renderer exited before it was prepared";
  return "";
}

std::string SvgRenderer::render(const fs::path& job) {
  if (pid_ < 0) return "this renderer has already rendered";
  if (!write_to_pipe(job_fd_, job.string() + "\n")) {
    const std::string outcome = finish(false);
    return outcome.empty() ? "the renderer exited before it was given the job" : outcome;
  }
  return finish(false);
}

SvgRenderer::~SvgRenderer() {
  if (pid_ >= 0) finish(true);
}

ReportResult write_report(const fs::path& study_dir, const ReportOptions& options) {
  if (!fs::is_directory(study_dir))
    throw std::runtime_error(fmt::format("report: {} is not a study folder (not a directory)", study_dir.string()));
  const fs::path stats_file = study_dir / "stats.json";
  if (!fs::is_regular_file(stats_file))
    throw std::runtime_error(fmt::format("report: {} not found: run the statistics step on this study first",
                                         stats_file.string()));
  const fs::path assets = find_asset_dir(options);  // fail early, before writing anything
  StudyStats stats = load_stats(stats_file);
  ReportResult result;
  auto warn = [&](std::string w) { result.warnings.push_back(std::move(w)); };

  // Units: defaults < stats.json "units" < protocol.json "units" < options.
  std::map<std::string, std::string> units = kDefaultUnits;
  for (const auto& [k, v] : stats.units) units[k] = v;
  json protocol;
  if (const fs::path pf = study_dir / "protocol.json"; fs::is_regular_file(pf)) {
    try {
      protocol = json::parse(read_file(pf));
      if (protocol.is_object() && protocol.contains("units") && protocol["units"].is_object())
        for (const auto& [k, v] : protocol["units"].items())
          if (v.is_string()) units[k] = v.get<std::string>();
    } catch (const std::exception& e) {
      warn(fmt::format("protocol.json could not be read ({}); default units used", e.what()));
      protocol = nullptr;
    }
  }
  for (const auto& [k, v] : options.units) units[k] = v;

  const std::vector<Panel> panels = make_panels(units);

  // Per-subject points, cross-checked against the descriptives of stats.json.
  std::map<std::string, std::vector<SubjectPoint>> points;
  if (options.subject_points) {
    const fs::path trials = study_dir / "trials.csv";
    for (const auto& m : kMetrics) {
      if (!stats.metrics.count(m)) continue;
      if (!fs::is_regular_file(trials)) {
        warn("trials.csv not found: no per-subject points on panels (a)-(c)");
        break;
      }
      int skipped = 0;
      try {
        points[m] = load_trial_subject_means(trials, m, &skipped);
      } catch (const std::exception& e) {
        warn(fmt::format("per-subject points of '{}' skipped: {}", m, e.what()));
        continue;
      }
      if (skipped > 0) warn(fmt::format("trials.csv: {} row(s) without a finite '{}' value were ignored", skipped, m));
    }
    if (stats.likert) {
      const fs::path lf = study_dir / "likert.csv";
      if (fs::is_regular_file(lf)) {
        int skipped = 0;
        try {
          points["likert"] = load_likert(lf, &skipped);
          if (skipped > 0) warn(fmt::format("likert.csv: {} row(s) without a rating in 1-9 were ignored", skipped));
        } catch (const std::exception& e) {
          warn(fmt::format("per-subject Likert points skipped: {}", e.what()));
        }
      } else {
        warn("likert.csv not found: no per-subject points on panel (d)");
      }
    }
    // Only the subjects that the statistics used (stats.json "subjects"), so dots match the bars.
    auto keep_only = [](std::vector<SubjectPoint>& pts, const std::vector<std::string>& ids) {
      if (ids.empty()) return;
      const std::set<std::string> keep(ids.begin(), ids.end());
      std::erase_if(pts, [&](const SubjectPoint& p) { return !keep.count(p.subject); });
    };
    for (auto& [metric, pts] : points) keep_only(pts, metric == "likert" ? stats.likert_subjects : stats.subjects);
    for (const auto& [metric, pts] : points) {
      const auto& desc = metric == "likert" ? stats.likert->descriptives : stats.metrics[metric].descriptives;
      for (const auto& [cond, d] : desc) {
        double sum = 0;
        int n = 0;
        for (const auto& p : pts)
          if (p.condition == cond) sum += p.value, ++n;
        if (n == 0) continue;
        const double mean = sum / n;
        if (n != d.n || std::abs(mean - d.mean) > 1e-3 * std::max(1.0, std::abs(d.mean)))
          warn(fmt::format("{} {}: the raw CSV gives n = {}, mean = {} but stats.json has n = {}, mean = {} "
                           "(stale stats.json or excluded trials?)", metric, cond, n, fmt3(mean), d.n, fmt3(d.mean)));
      }
    }
  }

  // Preferences: stats.json counts, cross-checked with preferences.csv.
  std::map<std::string, int> prefs = stats.preferences;
  if (const fs::path pf = study_dir / "preferences.csv"; fs::is_regular_file(pf)) {
    try {
      const auto counted = load_preference_counts(pf);
      if (prefs.empty()) {
        prefs = counted;
      } else {
        auto nonzero = [](const std::map<std::string, int>& m) {
          std::map<std::string, int> out;
          for (const auto& [k, v] : m)
            if (v != 0) out[k] = v;
          return out;
        };
        if (nonzero(prefs) != nonzero(counted))
          warn("preferences.csv and stats.json disagree on the preferred-condition counts; stats.json is shown");
      }
    } catch (const std::exception& e) {
      warn(fmt::format("preferences.csv skipped: {}", e.what()));
    }
  }

  for (const auto& m : kMetrics)
    if (!stats.metrics.count(m)) warn(fmt::format("stats.json has no metric '{}': panel left empty", m));
  if (!stats.likert) warn("stats.json has no 'likert' section: panel (d) left empty");

  // ---- Specs --------------------------------------------------------------------------------
  json figures = json::array();
  for (const auto& p : panels) {
    const std::map<std::string, Descriptive>* desc = nullptr;
    if (p.metric == "likert" && stats.likert) desc = &stats.likert->descriptives;
    if (p.metric != "likert" && stats.metrics.count(p.metric)) desc = &stats.metrics[p.metric].descriptives;
    if (!desc || desc->empty()) continue;
    figures.push_back({{"id", p.id}, {"file", p.file},
                       {"spec", panel_spec(p, *desc, points[p.metric], p.metric == "likert")}});
  }

  const fs::path out_dir = study_dir / "report";
  fs::create_directories(out_dir);

  // ---- SVG figures in node (same bundles as the page) ---------------------------------------
  if (options.render_svg && !figures.empty()) {
    const std::optional<fs::path> node = resolve_node(options);
    if (!options.renderer && (!node || ::access(node->c_str(), X_OK) != 0)) {
      warn(fmt::format("node not found{}: the SVG figures were skipped (the HTML report is complete)",
                       node ? " at " + node->string() : " on PATH"));
    } else {
      const fs::path job_file = out_dir / ".render_job.json", result_file = out_dir / ".render_result.json";
      json job = {{"assets", assets.string()}, {"out_dir", out_dir.string()}, {"figures", figures},
                  {"result_file", result_file.string()}};
      write_file(job_file, job.dump());
      std::error_code ec;
      fs::remove(result_file, ec);
      for (const auto& f : figures) fs::remove(out_dir / f["file"].get<std::string>());
      const std::string err = options.renderer
                                  ? options.renderer->render(job_file)
                                  : run_node(*node, assets / "render_svg.cjs", job_file, out_dir / ".render_stderr.txt");
      fs::remove(job_file, ec);
      if (fs::is_regular_file(result_file)) {
        try {
          result.svg_from_templates = json::parse(read_file(result_file)).value("from_templates", 0);
        } catch (const std::exception&) {
          // a diagnostic only: the figures themselves are checked below
        }
        fs::remove(result_file, ec);
      }
      if (!err.empty()) {
        warn("SVG figures were not rendered: " + err);
      } else {
        for (const auto& f : figures) {
          const fs::path svg = out_dir / f["file"].get<std::string>();
          if (fs::is_regular_file(svg)) result.svgs.push_back(svg);
          else warn(fmt::format("SVG renderer did not write {}", svg.string()));
        }
        result.svg_rendered = result.svgs.size() == figures.size();
      }
    }
  }

  // ---- HTML ---------------------------------------------------------------------------------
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

  result.html = out_dir / "index.html";
  write_file(result.html, h);
  return result;
}

}  // namespace nudge::report
