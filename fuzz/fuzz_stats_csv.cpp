// Study CSV files (stats::read_trials / read_likert / read_preferences from a stream).
// Errors must be stats::InputError. Accepted rows carry finite numbers or NA (NaN), conditions
// of the design (the paper's or the one the labels imply), repetitions >= 1, ratings 1..9 and
// their source line; analyze() on accepted trials either throws InputError (too few subjects)
// or gives finite statistics (null in JSON where undefined).
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "fuzz_common.hpp"
#include "nudge/config/reader.hpp"
#include "nudge/stats/design.hpp"
#include "nudge/stats/input.hpp"
#ifndef NUDGE_FUZZ_NO_ANALYZE
#include "nudge/stats/study.hpp"
#endif

namespace {

using namespace nudge;

void check_trials(const stats::Trials& t) {
  for (const auto& r : t.rows) {
    NUDGE_FUZZ_CHECK(r.condition >= 0 && r.condition < t.design.num_cells(), "condition index");
    NUDGE_FUZZ_CHECK(r.repetition >= 1, "repetition");
    NUDGE_FUZZ_CHECK(r.values.size() == t.design.measures.size(), "one value per measure");
    for (double v : r.values) NUDGE_FUZZ_CHECK(!std::isinf(v), "infinite trial value");
    NUDGE_FUZZ_CHECK(r.line >= 2, "line number");
    NUDGE_FUZZ_CHECK(!r.subject.empty(), "empty subject");
  }
#ifndef NUDGE_FUZZ_NO_ANALYZE
  if (t.rows.size() > 400) return;  // keep each input fast
  try {
    const stats::StudyStats s = stats::analyze(t);
    const std::string j = stats::to_json(s).dump();  // must serialise (finite or null numbers)
    NUDGE_FUZZ_CHECK(!j.empty(), "empty JSON");
    (void)stats::summary_text(s);
  } catch (const stats::InputError&) {
  }
#endif
}

}  // namespace

int nudge_fuzz_stats_trials(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(fuzz::as_string(data, size));
  try {
    check_trials(stats::read_trials(in, "trials.csv"));
  } catch (const stats::InputError&) {
  }
  return 0;
}

int nudge_fuzz_stats_likert(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(fuzz::as_string(data, size));
  try {
    const stats::Likert l = stats::read_likert(in, "likert.csv");
    for (const auto& r : l.rows) {
      NUDGE_FUZZ_CHECK(r.condition >= 0 && r.condition < stats::kNumConditions, "condition index");
      for (double v : r.values) NUDGE_FUZZ_CHECK(std::isnan(v) || (v >= 1 && v <= 9 && v == std::floor(v)), "rating outside 1..9");
      NUDGE_FUZZ_CHECK(r.line >= 2 && !r.subject.empty(), "line / subject");
    }
  } catch (const stats::InputError&) {
  }
  return 0;
}

int nudge_fuzz_stats_preferences(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(fuzz::as_string(data, size));
  try {
    const stats::Preferences p = stats::read_preferences(in, "preferences.csv");
    for (const auto& r : p.rows) {
      NUDGE_FUZZ_CHECK(r.preferred >= 0 && r.preferred < stats::kNumConditions, "condition index");
      NUDGE_FUZZ_CHECK(r.line >= 2 && !r.subject.empty(), "line / subject");
    }
  } catch (const stats::InputError&) {
  }
  return 0;
}

// Design files (stats::design_from_yaml): errors must be config::ConfigError; an accepted
// design is valid, and a small complete study of it (3 subjects) analyses to serialisable JSON.
int nudge_fuzz_stats_design(const std::uint8_t* data, std::size_t size) {
  std::optional<stats::Design> design;
  try {
    design = stats::design_from_yaml(fuzz::as_string(data, size), "design.yaml");
  } catch (const config::ConfigError&) {
    return 0;
  }
  stats::validate(*design);  // throws (a finding) if the reader let an invalid design through
  const auto& d = *design;
  for (int c = 0; c < d.num_cells(); ++c)
    NUDGE_FUZZ_CHECK(d.cell_index(d.cells[static_cast<size_t>(c)].label) == c, "cell labels unique");
#ifndef NUDGE_FUZZ_NO_ANALYZE
  if (d.num_cells() > 24 || d.measures.size() > 4) return 0;  // keep each input fast
  std::string csv = "subject,condition,repetition";
  for (const auto& m : d.measures) csv += "," + m.name;
  csv += "\n";
  int k = 0;
  for (const char* subj : {"A", "B", "C"})
    for (const auto& cell : d.cells) {
      csv += std::string(subj) + ",\"" + cell.label + "\",1";
      for (const auto& m : d.measures) {
        double v = 1 + (k++ * 7) % 5;
        if (m.min) v = std::max(v, *m.min);
        if (m.max) v = std::min(v, *m.max);
        csv += "," + std::to_string(m.integer ? std::round(v) : v);
      }
      csv += "\n";
    }
  try {
    std::istringstream in(csv);
    const stats::StudyStats s = stats::analyze(stats::read_trials(in, "trials.csv", d));
    NUDGE_FUZZ_CHECK(!stats::to_json(s).dump().empty(), "empty JSON");
    (void)stats::summary_text(s, stats::Style::kApa);
  } catch (const stats::InputError&) {
    // a label with a quote or a control character, a measure range that excludes 1..5
  }
#endif
  return 0;
}

#ifdef NUDGE_FUZZ_STATS_TARGET
#ifdef NUDGE_LIBFUZZER
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return NUDGE_FUZZ_STATS_TARGET(data, size);
}
#endif
#endif
