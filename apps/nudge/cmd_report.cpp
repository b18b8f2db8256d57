// `nudge report DIR`: regenerates DIR/report/ (Fig. 4 HTML page + SVG figures) of a study folder.
#include <iostream>
#include <memory>

#include "command.hpp"

#ifdef NUDGE_HAVE_REPORT
#include "nudge/report/report.hpp"

namespace {

struct ReportCli {
  std::string dir, assets, node, title, style = "paper", rsvg;
  bool no_svg = false, no_points = false, no_tables = false, png = false, pdf = false;
  double alpha = 0.05;
};

nudge::app::Registrar reg{
    "report", "Regenerate the study report (Fig. 4 as HTML + SVG, tables as CSV + LaTeX) of a study folder",
    [](CLI::App& sub) {
      auto o = std::make_shared<ReportCli>();
      sub.add_option("dir", o->dir, "Study folder (with stats.json, trials.csv, ...)")
          ->required()
          ->check(CLI::ExistingDirectory);
      sub.add_flag("--no-svg", o->no_svg, "Skip the node SVG rendering (index.html and the tables are still written)");
      sub.add_flag("--no-points", o->no_points, "Do not draw the per-subject means");
      sub.add_option("--alpha", o->alpha, "Significance level of the sentences")->check(CLI::Range(0.0, 1.0));
      sub.add_option("--title", o->title, "Page title");
      sub.add_option("--assets", o->assets, "Folder with the vega bundles (default: build/install tree)");
      sub.add_option("--node", o->node, "node executable for the SVG figures (default: node on PATH)");
      sub.add_option("--style", o->style, "Number style of sentences and tables: paper (default) or apa")
          ->check(CLI::IsMember({"paper", "apa"}));
      sub.add_flag("--png", o->png, "Also write the figures as PNG (rsvg-convert, 3x zoom)");
      sub.add_flag("--pdf", o->pdf, "Also write the figures as PDF (rsvg-convert)");
      sub.add_option("--rsvg-convert", o->rsvg, "The rsvg-convert executable (default: the one on PATH)");
      sub.add_flag("--no-tables", o->no_tables, "Do not write the tables as CSV and LaTeX");
      return [o]() -> int {
        nudge::report::ReportOptions opts;
        opts.render_svg = !o->no_svg;
        opts.subject_points = !o->no_points;
        opts.alpha = o->alpha;
        if (!o->title.empty()) opts.title = o->title;
        opts.asset_dir = o->assets;
        opts.node = o->node;
        opts.style = o->style == "apa" ? nudge::report::Style::kApa : nudge::report::Style::kPaper;
        opts.png = o->png;
        opts.pdf = o->pdf;
        opts.rsvg_convert = o->rsvg;
        opts.export_tables = !o->no_tables;
        const auto r = nudge::report::write_report(o->dir, opts);
        for (const auto& w : r.warnings) std::cerr << "nudge report: warning: " << w << "\n";
        std::cout << r.html.string() << "\n";
        for (const auto& s : r.svgs) std::cout << s.string() << "\n";
        for (const auto& s : r.pngs) std::cout << s.string() << "\n";
        for (const auto& s : r.pdfs) std::cout << s.string() << "\n";
        return 0;
      };
    }};

}  // namespace
#endif
