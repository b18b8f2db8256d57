#pragma once
// Internals of the report module shared by its source files (not installed):
//   inputs.cpp    reading the study folder, units, per-subject points, cross-checks
//   specs.cpp     the Vega-Lite specs of the panels and their templates
//   renderer.cpp  node (render_svg.cjs): asset lookup, SvgRenderer, rendering a job
//   html.cpp      the self-contained page
//   report.cpp    write_report, which runs the four in turn
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nudge/report/report.hpp"

namespace nudge::report::detail {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- files (inputs.cpp)
std::string read_file(const fs::path& p);
void write_file(const fs::path& p, const std::string& text);

// ---- specs (specs.cpp)
struct Panel {
  std::string id, file, letter, metric, title, axis_title;
};
// Shared control in blue, teleoperation in red; position-velocity dark, velocity-velocity light.
extern const std::map<std::string, std::string> kConditionColours;
extern const std::map<std::string, std::string> kDefaultUnits;
// The conditions of `d` in the paper's order, then any others.
std::vector<std::string> ordered_conditions(const std::map<std::string, Descriptive>& d);
// The four Fig. 4 panels, axis titles in these units (time, length, angle).
std::vector<Panel> make_panels(std::map<std::string, std::string> units);
// One Fig. 4 panel: bars = mean, error bars = 95 % CI, faint dots = subject means.
json panel_spec(const Panel& panel, const std::map<std::string, Descriptive>& desc,
                const std::vector<SubjectPoint>& points, bool likert);
// write_report's figures for a study of `conditions`, with stand-in data of the same shape.
json figure_templates(const std::vector<std::string>& conditions, const ReportOptions& options);

// ---- inputs (inputs.cpp)
struct Inputs {
  StudyStats stats;
  std::map<std::string, std::string> units;
  json protocol;                                          // null when absent or unreadable
  std::map<std::string, std::vector<SubjectPoint>> points;  // by metric ("likert" for the ratings)
  std::map<std::string, int> preferences;
};
// Reads stats.json and the rest of the folder; problems that do not stop the report are
// appended to `warnings`.
Inputs load_inputs(const fs::path& study_dir, const ReportOptions& options, std::vector<std::string>& warnings);

// ---- node (renderer.cpp)
// Renders `figures` ([{id, file, spec}]) into out_dir with node (or options.renderer); fills
// result.svgs / svg_rendered / svg_from_templates and appends warnings.
void render_svgs(const json& figures, const fs::path& out_dir, const fs::path& assets, const ReportOptions& options,
                 ReportResult& result);

// ---- page (html.cpp)
std::string page_html(const fs::path& study_dir, const Inputs& in, const std::vector<Panel>& panels,
                      const json& figures, const ReportResult& result, const fs::path& assets,
                      const ReportOptions& options);

}  // namespace nudge::report::detail
