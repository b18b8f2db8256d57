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

  // Units: defaults < stats.json "units" < protocol.json "units" < options.
  auto& units = in.units;
  units = kDefaultUnits;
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


  // Per-subject points, cross-checked against the descriptives of stats.json.
  auto& points = in.points;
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

  for (const auto& m : kMetrics)
    if (!stats.metrics.count(m)) warn(fmt::format("stats.json has no metric '{}': panel left empty", m));
  if (!stats.likert) warn("stats.json has no 'likert' section: panel (d) left empty");

  return in;
}

}  // namespace nudge::report::detail
