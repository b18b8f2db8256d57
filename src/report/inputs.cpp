// Reading a study folder for the report: stats.json, units (defaults < stats.json <
// protocol.json < options), per-subject points from the CSVs and their cross-checks against
// stats.json, preference counts.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "internal.hpp"
#include "nudge/report/format.hpp"

namespace nudge::report::detail {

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


Inputs load_inputs(const fs::path& study_dir, const ReportOptions& options, std::vector<std::string>& warnings) {
  const fs::path stats_file = study_dir / "stats.json";
  Inputs in;
  in.stats = load_stats(stats_file);
  StudyStats& stats = in.stats;
  auto warn = [&](std::string w) { warnings.push_back(std::move(w)); };

  const DesignInfo& design = stats.design;

  // Units: the design's < stats.json "units" < protocol.json "units" < options.
  auto& units = in.units;
  for (const auto& m : design.measures)
    if (!m.unit.empty()) units[m.name] = m.unit;
  for (const auto& [k, v] : stats.units) units[k] = v;
  json& protocol = in.protocol;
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

  // The panels of each source file, for the messages: "(a)-(c)", "(d)".
  const std::vector<Panel> panels = make_panels(design, units);
  auto panel_range = [&](const std::string& source) {
    std::vector<std::string> letters;
    for (std::size_t i = 0; i < panels.size(); ++i)
      if (design.measures[i].source == source && stats.metrics.count(design.measures[i].name))
        letters.push_back(panels[i].letter);
    if (letters.empty()) return std::string();
    return letters.size() == 1 ? fmt::format("panel ({})", letters[0])
                               : fmt::format("panels ({})-({})", letters.front(), letters.back());
  };

  // Per-subject points, cross-checked against the descriptives of stats.json.
  auto& points = in.points;
  if (options.subject_points) {
    const fs::path trials = study_dir / "trials.csv", lf = study_dir / "likert.csv";
    bool trials_missing = false, likert_missing = false;
    for (const auto& m : design.measures) {
      if (!stats.metrics.count(m.name)) continue;
      const bool rating = m.source == "ratings";
      const fs::path file = rating ? lf : trials;
      if (!fs::is_regular_file(file)) {
        (rating ? likert_missing : trials_missing) = true;
        continue;
      }
      int skipped = 0;
      try {
        points[m.name] = rating ? load_likert(file, &skipped, m.name, m.min.value_or(-1e300), m.max.value_or(1e300), design)
                                : load_trial_subject_means(file, m.name, &skipped, design);
      } catch (const std::exception& e) {
        warn(fmt::format("per-subject points of '{}' skipped: {}", m.name, e.what()));
        continue;
      }
      if (skipped > 0 && rating)
        warn(fmt::format("{}: {} row(s) without a rating of '{}' in {}-{} were ignored", file.filename().string(), skipped,
                         m.name, m.min ? fmt::format("{}", *m.min) : "?", m.max ? fmt::format("{}", *m.max) : "?"));
      else if (skipped > 0)
        warn(fmt::format("{}: {} row(s) without a finite '{}' value were ignored", file.filename().string(), skipped,
                         m.name));
    }
    if (trials_missing) warn("trials.csv not found: no per-subject points on " + panel_range("trials"));
    if (likert_missing) warn("likert.csv not found: no per-subject points on " + panel_range("ratings"));
    // Only the subjects that the statistics used (stats.json "subjects"), so dots match the bars.
    auto keep_only = [](std::vector<SubjectPoint>& pts, const std::vector<std::string>& ids) {
      if (ids.empty()) return;
      const std::set<std::string> keep(ids.begin(), ids.end());
      std::erase_if(pts, [&](const SubjectPoint& p) { return !keep.count(p.subject); });
    };
    for (auto& [metric, pts] : points) {
      const MetricStats& ms = stats.metrics[metric];
      const MeasureInfo* info = design.measure(metric);
      const bool rating = info && info->source == "ratings";
      keep_only(pts, rating || !ms.subjects.empty() ? ms.subjects : stats.subjects);
    }
    for (const auto& [metric, pts] : points) {
      for (const auto& [cond, d] : stats.metrics[metric].descriptives) {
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
  auto& prefs = in.preferences;
  prefs = stats.preferences;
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

  for (std::size_t i = 0; i < design.measures.size(); ++i)
    if (!stats.metrics.count(design.measures[i].name))
      warn(fmt::format("stats.json has no metric '{}': panel ({}) left empty", design.measures[i].name,
                       panels[i].letter));

  return in;
}

}  // namespace nudge::report::detail
