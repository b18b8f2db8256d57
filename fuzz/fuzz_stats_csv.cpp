// Study CSV files (stats::read_trials / read_likert / read_preferences from a stream).
// Errors must be stats::InputError. Accepted rows carry finite numbers, known conditions,
// repetitions >= 1, ratings 1..9 and their source line; analyze() on accepted trials either
// throws InputError (too few subjects) or gives finite statistics.
#include <sstream>

#include "fuzz_common.hpp"
#include "nudge/stats/input.hpp"
#ifndef NUDGE_FUZZ_NO_ANALYZE
#include "nudge/stats/study.hpp"
#endif

namespace {

using namespace nudge;

void check_trials(const stats::Trials& t) {
  for (const auto& r : t.rows) {
    NUDGE_FUZZ_CHECK(r.condition >= 0 && r.condition < stats::kNumConditions, "condition index");
    NUDGE_FUZZ_CHECK(r.repetition >= 1, "repetition");
    NUDGE_FUZZ_CHECK(std::isfinite(r.time_s) && std::isfinite(r.length_m) && std::isfinite(r.angle_rad),
                     "non-finite trial value");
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
      NUDGE_FUZZ_CHECK(r.rating >= 1 && r.rating <= 9, "rating outside 1..9");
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

#ifdef NUDGE_FUZZ_STATS_TARGET
#ifdef NUDGE_LIBFUZZER
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return NUDGE_FUZZ_STATS_TARGET(data, size);
}
#endif
#endif
