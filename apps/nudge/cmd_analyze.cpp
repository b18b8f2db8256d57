// `nudge analyze`: the statistical analysis of a within-subject study (docs/statistics.md).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "command.hpp"
#include "nudge/stats/study.hpp"

namespace {

struct AnalyzeOptions {
  std::string dir, trials, likert, preferences, json, design, style = "paper";
  bool quiet = false;
};

int run_analyze(const AnalyzeOptions& o) {
  namespace fs = std::filesystem;
  namespace st = nudge::stats;
  fs::path trials = o.trials, likert = o.likert, prefs = o.preferences, json = o.json, design_file = o.design;
  bool likert_optional = false;
  if (!o.dir.empty()) {
    const fs::path dir = o.dir;
    if (trials.empty()) trials = dir / "trials.csv";
    if (likert.empty()) likert = dir / "likert.csv", likert_optional = true;
    if (prefs.empty() && fs::exists(dir / "preferences.csv")) prefs = dir / "preferences.csv";
    if (json.empty()) json = dir / "stats.json";
    if (design_file.empty() && fs::exists(dir / "design.yaml")) design_file = dir / "design.yaml";
  }
  if (trials.empty()) throw std::runtime_error("give a study folder or --trials FILE");

  std::optional<st::Design> design;
  if (!design_file.empty()) design = st::load_design(design_file);
  const st::Trials t = st::read_trials(trials, design);
  std::optional<st::Likert> l;
  std::string note;
  if (!likert.empty() && t.design.ratings.empty()) {
    if (!likert_optional || fs::exists(likert))
      note = likert.string() + " not read: the design has no ratings";
  } else if (!likert.empty()) {
    if (likert_optional && !fs::exists(likert))
      note = likert.string() + " not found: the ratings were not analysed";
    else
      l = st::read_likert(likert, t.design);
  }
  std::optional<st::Preferences> p;
  if (!prefs.empty()) p = st::read_preferences(prefs, t.design);
  st::StudyStats stats = st::analyze(t, l, p);
  if (!note.empty()) stats.warnings.push_back(note);

  if (!json.empty()) {
    std::ofstream out(json);
    out << st::to_json(stats).dump(2) << "\n";
    out.close();
    if (!out) throw std::runtime_error("cannot write " + json.string());
  }
  const st::Style style = o.style == "apa" ? st::Style::kApa : st::Style::kPaper;
  if (!o.quiet) std::cout << st::summary_text(stats, style) << std::flush;
  if (!json.empty() && !o.quiet) std::cout << "wrote " << json.string() << "\n";
  return 0;
}

nudge::app::Registrar reg{
    "analyze", "Statistical analysis of a within-subject study (ANOVA, Friedman, post hoc) -> stats.json",
    [](CLI::App& sub) -> nudge::app::Runner {
      auto o = std::make_shared<AnalyzeOptions>();
      sub.add_option("dir", o->dir,
                     "Study folder with trials.csv, likert.csv, optional preferences.csv and design.yaml; "
                     "writes stats.json there");
      sub.add_option("--trials", o->trials, "trials.csv (subject,condition,repetition,<measures>)");
      sub.add_option("--likert", o->likert, "likert.csv (subject,condition,<ratings>)");
      sub.add_option("--preferences", o->preferences, "preferences.csv (subject,preferred)");
      sub.add_option("--design", o->design,
                     "Design file (YAML: factors, levels, conditions, measures; docs/statistics.md). "
                     "Default: DIR/design.yaml, else the design the condition labels imply");
      sub.add_option("--json", o->json, "Where to write stats.json");
      sub.add_option("--style", o->style, "Number style of the summary: paper (default) or apa")
          ->check(CLI::IsMember({"paper", "apa"}));
      return [o]() { o->quiet = nudge::app::quiet(); return run_analyze(*o); };
    }};

}  // namespace
