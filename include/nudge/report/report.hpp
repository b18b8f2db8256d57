#pragma once
// The study report: Fig. 4 of the paper (for any within-subject design: one panel per measure)
// as a self-contained HTML page plus figure and table files.
//
//   study_dir/report/index.html        charts (Vega-Lite, inlined), sentences, tables
//   study_dir/report/fig4a_time.svg    ... one per measure: fig4<letter>_<measure>.svg
//                                      (+ .png, .pdf on request, via rsvg-convert)
//   study_dir/report/tables/*.csv|tex  every table as CSV and as LaTeX (booktabs)
//   study_dir/report/tables.tex        all LaTeX tables in one file
//
// The charts are Vega-Lite specs rendered in the browser by the inlined vega/vega-lite/vega-embed
// bundles; the SVG files are rendered by the same bundles in node (web/report/render_svg.cjs).
// render_figures() renders any Vega-Lite specs the same way (e.g. sweep figures).
#include <sys/types.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "nudge/report/format.hpp"
#include "nudge/report/study_data.hpp"

namespace nudge::report {

class SvgRenderer;

struct ReportOptions {
  /// Folder holding vega.min.js, vega-lite.min.js, vega-embed.min.js and render_svg.cjs.
  /// Empty: $NUDGE_REPORT_ASSETS, then the build tree, then <exe>/../share/nudge/report, then the
  /// install prefix.
  std::filesystem::path asset_dir;
  /// node executable for the SVG figures. Empty: $NUDGE_NODE, then `node` on PATH.
  std::filesystem::path node;
  bool render_svg = true;       ///< false: only index.html
  bool subject_points = true;   ///< faint per-subject means on every panel
  double alpha = 0.05;          ///< significance level of the sentences
  std::string title = "Study report";
  /// Axis units by metric; defaults s, m, rad. protocol.json {"units": {"time": "s", ...}} overrides
  /// the defaults, and these (if set) override protocol.json.
  std::map<std::string, std::string> units;
  /// A node process started earlier (SvgRenderer::start); null: write_report starts one.
  std::shared_ptr<SvgRenderer> renderer;
  /// Number style of sentences and tables: the paper's (default) or APA 7.
  Style style = Style::kPaper;
  /// Every table also as report/tables/<id>.csv (unrounded numbers) and <id>.tex (booktabs),
  /// and all LaTeX tables in report/tables.tex.
  bool export_tables = true;
  /// The SVG figures also as PNG (3x zoom, about 288 dpi) and/or PDF (vector), by rsvg-convert.
  bool png = false, pdf = false;
  /// rsvg-convert for png/pdf. Empty: $NUDGE_RSVG_CONVERT, then rsvg-convert on PATH.
  std::filesystem::path rsvg_convert;
};

/// node with render_svg.cjs, started ahead of write_report so that node's start-up, loading
/// the chart bundles and (prepare) compiling the figures (≈ 0.3 s of CPU here,
/// docs/performance.md) overlap other work, such as a study's trials. It waits on a pipe for
/// the job file; one destroyed unused is told to exit without rendering (and reaped).
class SvgRenderer {
 public:
  /// Starts node (as write_report would find it) on the bundles of find_asset_dir(options).
  /// Returns null, with the reason in `why`, when node or the bundles are missing.
  static std::shared_ptr<SvgRenderer> start(const ReportOptions& options, std::string* why = nullptr);
  ~SvgRenderer();
  SvgRenderer(const SvgRenderer&) = delete;
  SvgRenderer& operator=(const SvgRenderer&) = delete;
  /// Hands node the figures write_report will make for a study of `conditions` (in the units
  /// of `options`), with stand-in data: node compiles and renders them once while it waits.
  /// A real figure with the same spec then skips the Vega-Lite compilation and runs on warm
  /// code; any other figure is compiled as usual. Same SVG bytes either way. "" on success,
  /// else the reason (the renderer still works, unprepared).
  std::string prepare(const std::vector<std::string>& conditions, const ReportOptions& options = {});
  /// Renders the job (render_svg.cjs's JOB.json) and waits for node; "" on success, else the
  /// reason. A renderer renders once: a second call is an error.
  std::string render(const std::filesystem::path& job);

 private:
  SvgRenderer() = default;
  std::string finish(bool cancelled);
  pid_t pid_ = -1;
  int job_fd_ = -1;  // write end of node's stdin
  std::filesystem::path node_, err_file_, prepare_file_;
};

struct ReportResult {
  std::filesystem::path html;
  std::vector<std::filesystem::path> svgs;  ///< empty when node was missing or failed
  std::vector<std::filesystem::path> pngs, pdfs;  ///< when requested and rsvg-convert worked
  std::vector<std::filesystem::path> tables;      ///< CSV and LaTeX files
  bool svg_rendered = false;
  int svg_from_templates = 0;               ///< figures node rendered from prepared templates
  std::vector<std::string> warnings;        ///< also shown on the page
};

/// Reads study_dir/stats.json (+ trials.csv, likert.csv, preferences.csv, protocol.json when
/// present) and writes study_dir/report/. Throws std::runtime_error with a clear message if
/// stats.json is missing or malformed or the chart bundles cannot be found.
ReportResult write_report(const std::filesystem::path& study_dir, const ReportOptions& options = {});

/// Folder of the chart bundles that write_report would use; throws listing the searched places.
std::filesystem::path find_asset_dir(const ReportOptions& options = {});

/// One figure for render_figures: its file name in the output folder (".svg") and its
/// Vega-Lite spec as JSON text (data inline or in top-level "datasets").
struct FigureJob {
  std::string file;
  std::string vega_lite;
};
struct RenderResult {
  std::vector<std::filesystem::path> svgs, pngs, pdfs;
  int from_templates = 0;
  std::vector<std::string> warnings;  ///< node or rsvg-convert missing or failing, a file not written
};
/// Renders Vega-Lite specs to SVG files in out_dir with node and the report's bundles (as
/// write_report does: options.asset_dir, options.node, options.renderer), then to PNG/PDF when
/// options.png / options.pdf. Problems are warnings; only missing bundles throw
/// (std::runtime_error, as find_asset_dir). A spec that is not valid JSON throws
/// std::invalid_argument.
RenderResult render_figures(const std::vector<FigureJob>& figures, const std::filesystem::path& out_dir,
                            const ReportOptions& options = {});

/// Converts SVG files to "png" or "pdf" beside them with rsvg-convert (options.rsvg_convert,
/// $NUDGE_RSVG_CONVERT, PATH), all conversions in parallel. Returns the files written; a
/// missing rsvg-convert or a failed conversion is a warning.
std::vector<std::filesystem::path> convert_svgs(const std::vector<std::filesystem::path>& svgs, const std::string& format,
                                                const ReportOptions& options, std::vector<std::string>& warnings);

/// The sentences of the results section (plain UTF-8 text, no markup), in the paper's words,
/// for a continuous measure (Shapiro-Wilk, factorial and one-way ANOVA, post hoc, and the
/// non-parametric counterpart when normality is rejected) and for an ordinal one (Friedman,
/// Wilcoxon, ART). Exposed for tests and other front ends.
std::string metric_sentences(const std::string& metric, const MetricStats& stats, double alpha,
                             const DesignInfo& design = paper_design_info(), Style style = Style::kPaper);
std::string rank_sentences(const std::string& metric, const MetricStats& stats, double alpha,
                           const DesignInfo& design = paper_design_info(), Style style = Style::kPaper);
std::string likert_sentences(const MetricStats& stats, double alpha, const DesignInfo& design = paper_design_info(),
                             Style style = Style::kPaper);

}  // namespace nudge::report
