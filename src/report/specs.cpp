// The Vega-Lite specs of the Fig. 4 panels (one layered spec per panel) and the templates
// that SvgRenderer::prepare hands to node.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "internal.hpp"

namespace nudge::report::detail {

const std::map<std::string, std::string> kConditionColours = {
    {"S+PV", "#2166ac"}, {"S+VV", "#67a9cf"}, {"T+PV", "#b2182b"}, {"T+VV", "#ef8a62"}};

std::vector<std::string> ordered_conditions(const std::map<std::string, Descriptive>& d) {
  std::vector<std::string> out;
  for (const auto& c : kConditions)
    if (d.count(c)) out.push_back(c);
  for (const auto& [c, _] : d)
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  return out;
}


namespace {
json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
}  // namespace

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

}  // namespace nudge::report::detail
