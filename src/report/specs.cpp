// The Vega-Lite specs of the panels (one layered spec per measure) and the templates that
// SvgRenderer::prepare hands to node.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "internal.hpp"

namespace nudge::report::detail {

namespace {

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// Integral values as JSON integers (the specs of the paper's panels stay as they were).
json whole(double v) { return v == std::floor(v) && std::fabs(v) < 1e15 ? json(static_cast<long long>(v)) : json(v); }

std::string scale_text(double v) { return v == std::floor(v) ? fmt::format("{:.0f}", v) : fmt::format("{}", v); }

}  // namespace

std::vector<Panel> make_panels(const DesignInfo& design, const std::map<std::string, std::string>& units) {
  std::vector<Panel> out;
  for (std::size_t i = 0; i < design.measures.size(); ++i) {
    const MeasureInfo& m = design.measures[i];
    Panel p;
    p.letter = i < 26 ? std::string(1, static_cast<char>('a' + i)) : fmt::format("{}", i + 1);
    p.id = "fig4" + p.letter;
    p.file = fmt::format("fig4{}_{}.svg", p.letter, m.name);
    p.metric = m.name;
    const std::string label = m.label.empty() ? m.name : m.label;
    p.title = fmt::format("({}) {}", p.letter, label);
    auto u = units.find(m.name);
    const std::string unit = u != units.end() ? u->second : m.unit;
    if (m.source == "ratings" || (m.kind == "ordinal" && m.min && m.max)) {
      p.min = m.min;
      p.max = m.max;
    }
    if (!unit.empty()) p.axis_title = fmt::format("{} [{}]", label, unit);
    else if (m.min && m.max) p.axis_title = fmt::format("{} [{}-{}]", label, scale_text(*m.min), scale_text(*m.max));
    else p.axis_title = label;
    out.push_back(std::move(p));
  }
  return out;
}

json panel_spec(const Panel& panel, const DesignInfo& design, const std::map<std::string, Descriptive>& desc,
                const std::vector<SubjectPoint>& points) {
  // The design's conditions in its order, then any others stats.json names.
  std::vector<std::string> conds;
  for (const auto& c : design.conditions)
    if (desc.count(c.label)) conds.push_back(c.label);
  for (const auto& [c, _] : desc)
    if (std::find(conds.begin(), conds.end(), c) == conds.end()) conds.push_back(c);
  json means = json::array();
  for (const auto& c : conds) {
    const auto& d = desc.at(c);
    means.push_back({{"condition", c}, {"mean", finite_or_null(d.mean)}, {"lo", finite_or_null(d.ci95_lower)},
                     {"hi", finite_or_null(d.ci95_upper)}, {"sd", finite_or_null(d.sd)}, {"n", d.n}});
  }
  json colours = json::array();
  for (const auto& c : conds) colours.push_back(design.colour(c));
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
  // 200 px for up to 4 conditions (the paper's panels), 45 px per condition beyond.
  const double width_px = std::max(200.0, 45.0 * n_cond), bar_px = std::round(0.62 * width_px / n_cond);
  const bool scaled = panel.min && panel.max;  // a rating scale: fixed ends, bars from its minimum
  json y_scale = scaled ? json{{"domain", {whole(*panel.min), whole(*panel.max)}}, {"nice", false}} : json{{"zero", true}};
  json y_axis = {{"title", panel.axis_title}, {"grid", true}, {"tickCount", 6}};
  if (scaled && *panel.max - *panel.min <= 12 && *panel.min == std::floor(*panel.min)) {
    json values = json::array();
    for (double v = *panel.min; v <= *panel.max; v += 1) values.push_back(whole(v));
    y_axis["values"] = values;
  }
  json tick_values = json::array();
  for (std::size_t i = 0; i < conds.size(); ++i) tick_values.push_back(i);
  // Vega expression: an array literal of the names (JSON strings are valid expression strings).
  const std::string label_expr = json(conds).dump() + "[datum.value]";
  json x_axis = {{"title", "Condition"}, {"values", tick_values}, {"labelExpr", label_expr},
                 {"grid", false}, {"labelFontWeight", "bold"}, {"labelFontSize", 11}};
  std::size_t longest = 0;
  for (const auto& c : conds) longest = std::max(longest, c.size());
  if (conds.size() > 6 || longest > 7) {  // long or many labels: slanted, and every one shown
    x_axis["labelAngle"] = -35;
    x_axis["labelOverlap"] = false;
  }
  const json x = {{"field", "pos"}, {"type", "quantitative"},
                  {"scale", {{"domain", {-0.6, n_cond - 0.4}}, {"nice", false}, {"zero", false}}},
                  {"axis", x_axis}};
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
  if (scaled) bar["encoding"]["y2"] = {{"datum", whole(*panel.min)}};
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

DesignInfo design_for(const std::vector<std::string>& conditions) {
  std::vector<std::string> sorted = conditions;
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::string> paper(kConditions.begin(), kConditions.end());
  std::sort(paper.begin(), paper.end());
  if (sorted == paper) return paper_design_info();
  // One factor with these levels and the paper's measures (as the statistics module infers).
  DesignInfo d = paper_design_info();
  d.origin = "data";
  d.conditions_noun = "conditions";
  d.factors = {{"condition", "condition", {}}};
  d.conditions.clear();
  static const char* const kTableau10[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                           "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};
  for (std::size_t i = 0; i < conditions.size(); ++i) {
    d.factors[0].levels.push_back({conditions[i], conditions[i]});
    d.conditions.push_back({conditions[i], {conditions[i]}, kTableau10[i % 10]});
  }
  return d;
}

// write_report's figures for a study of `conditions`, with stand-in data of the same shape
// (every condition, one subject): the templates that SvgRenderer::prepare hands to node.
json figure_templates(const std::vector<std::string>& conditions, const ReportOptions& options) {
  const DesignInfo design = design_for(conditions);
  std::map<std::string, std::string> units;
  for (const auto& m : design.measures) units[m.name] = m.unit;
  for (const auto& [k, v] : options.units) units[k] = v;
  std::map<std::string, Descriptive> desc;
  std::vector<SubjectPoint> points;
  for (const auto& c : conditions) {
    desc[c] = Descriptive{.mean = 1.0, .sd = 0.5, .ci95_lower = 0.5, .ci95_upper = 1.5, .n = 1};
    if (options.subject_points) points.push_back({"S01", c, 1.0});
  }
  json figures = json::array();
  for (const auto& p : make_panels(design, units))
    figures.push_back({{"id", p.id}, {"spec", panel_spec(p, design, desc, points)}});
  return figures;
}

}  // namespace nudge::report::detail
