#pragma once
// studies.csv: one row per study (docs/sweep.md lists every column). Numbers are written in
// their shortest exact form (std::to_chars), so the same study gives the same bytes wherever
// it ran; a statistic that could not be computed is an empty cell (NA in R, NaN in pandas).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nudge/sweep/spec.hpp"

namespace nudge::sweep {

// The columns: study, point, replicate, seed, one per factor, autonomy_dof, then the results.
std::vector<std::string> columns(const SweepPlan& plan);
std::string header_line(const SweepPlan& plan);  // with '\n'

// The row of `study` (with '\n') from the study's stats.json content and the text of its
// trials.csv (empty for synthetic studies: their trial-level columns are empty).
std::string row_line(const SweepPlan& plan, long study, const nlohmann::json& stats, const std::string& trials_csv);

// One RFC 4180 line split into fields (quotes removed). Throws std::runtime_error.
std::vector<std::string> split_csv_line(const std::string& line);

// The paper's effects whose power `nudge power` estimates (Sect. III-D, IV), with the
// direction the paper found.
struct PaperEffect {
  std::string id;          // "time.involvement"
  std::string label;       // "completion time: shared control faster"
  std::string p_column;    // "time_involvement_p"
  std::string dir_column;  // "time_involvement_diff" (S - T, PV - VV, ...)
  int paper_sign;          // sign of dir_column in the paper's result
  std::string es_column;   // standardised effect size column ("time_involvement_dz", "likert_kendall_W")
};
const std::vector<PaperEffect>& paper_effects();

}  // namespace nudge::sweep
