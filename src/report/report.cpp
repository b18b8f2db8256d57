// write_report: reads the study folder (inputs.cpp), builds the panels' specs (specs.cpp),
// renders the SVG figures in node (renderer.cpp) and writes the page (html.cpp).
#include "nudge/report/report.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "internal.hpp"

namespace nudge::report {

using namespace detail;

ReportResult write_report(const fs::path& study_dir, const ReportOptions& options) {
  if (!fs::is_directory(study_dir))
    throw std::runtime_error(fmt::format("report: {} is not a study folder (not a directory)", study_dir.string()));
  const fs::path stats_file = study_dir / "stats.json";
  if (!fs::is_regular_file(stats_file))
    throw std::runtime_error(fmt::format("report: {} not found: run the statistics step on this study first",
                                         stats_file.string()));
  const fs::path assets = find_asset_dir(options);  // fail early, before writing anything
  ReportResult result;
  Inputs in = load_inputs(study_dir, options, result.warnings);
  StudyStats& stats = in.stats;
  const std::vector<Panel> panels = make_panels(in.units);
  auto& points = in.points;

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

  if (options.render_svg && !figures.empty()) render_svgs(figures, out_dir, assets, options, result);

  result.html = out_dir / "index.html";
  write_file(result.html, page_html(study_dir, in, panels, figures, result, assets, options));
  return result;
}

}  // namespace nudge::report
