// `nudge analyze`: the paper's statistical analysis of a study (docs/statistics.md).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "command.hpp"
#include "nudge/stats/study.hpp"

namespace {

struct AnalyzeOptions {
  std::string dir, trials, likert, preferences, json;
  bool quiet = false;
};

int run_analyze(const AnalyzeOptions& o) {
  namespace fs = std::filesystem;
  namespace st = nudge::stats;
  fs::path trials = o.trials, likert = o.likert, prefs = o.preferences, json = o.json;
  if (!o.dir.empty()) {
    const fs::path dir = o.dir;
    if (trials.empty()) trials = dir / "trials.csv";
    if (likert.empty()) likert = dir / "likert.csv";
    if (prefs.empty() && fs::exists(dir / "preferences.csv")) prefs = dir / "preferences.csv";
    if (json.empty()) json = dir / "stats.json";
  }
  if (trials.empty()) throw std::runtime_error("give a study folder or --trials FILE");

  const st::Trials t = st::read_trials(trials);
  std::optional<st::Likert> l;
  if (!likert.empty()) l = st::read_likert(likert);
  std::optional<st::Preferences> p;
  if (!prefs.empty()) p = st::read_preferences(prefs);
  const st::StudyStats stats = st::analyze(t, l, p);

  if (!json.empty()) {
    std::ofstream out(json);
    out << st::to_json(stats).dump(2) << "\n";
    out.close();
    if (!out) throw std::runtime_error("cannot write " + json.string());
  }
  if (!o.quiet) std::cout << st::summary_text(stats) << std::flush;
  if (!json.empty() && !o.quiet) std::cout << "wrote " << json.string() << "\n";
  return 0;
}

nudge::app::Registrar reg{
    "analyze", "Statistical analysis of a study (ANOVA, Friedman, post hoc) -> stats.json",
    [](CLI::App& sub) -> nudge::app::Runner {
      auto o = std::make_shared<AnalyzeOptions>();
      sub.add_option("dir", o->dir,
                     "Study folder with trials.csv, likert.csv, optional preferences.csv; "
                     "writes stats.json there");
      sub.add_option("--trials", o->trials, "trials.csv (subject,condition,repetition,time,length,angle)");
      sub.add_option("--likert", o->likert, "likert.csv (subject,condition,likert)");
      sub.add_option("--preferences", o->preferences, "preferences.csv (subject,preferred)");
      sub.add_option("--json", o->json, "Where to write stats.json");
      return [o]() { o->quiet = nudge::app::quiet(); return run_analyze(*o); };
    }};

}  // namespace
