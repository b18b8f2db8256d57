#pragma once
// Study data files read by the statistics module: trials.csv, likert.csv, preferences.csv,
// for any within-subject design (nudge/stats/design.hpp). Formats and the handling of bad
// input are documented in docs/statistics.md.
#include <array>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "nudge/stats/design.hpp"

namespace nudge::stats {

// The four conditions of the paper (involvement S/T before '+', coupling PV/VV after), the
// cells of paper_design() in its order.
inline constexpr std::array<std::string_view, 4> kConditions{"S+PV", "S+VV", "T+PV", "T+VV"};
inline constexpr int kNumConditions = 4;

// Index of a label in kConditions (the paper's design), or nullopt for an unknown label.
std::optional<int> condition_index(std::string_view label);

// Bad input: the message reads "file:line: what is wrong" (line 1 is the header; the line is
// left out only for problems of the file as a whole, e.g. "file: cannot open").
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TrialRow {
  std::string subject;
  int condition = 0;           // index into design.cells
  int repetition = 0;          // >= 1
  std::vector<double> values;  // one per design.measures; NaN where the file says NA
  int line = 0;                // line in the source file
};
struct Trials {
  std::string source;  // file name used in messages
  Design design;
  std::vector<TrialRow> rows;
};

struct LikertRow {
  std::string subject;
  int condition = 0;
  std::vector<double> values;  // one per design.ratings (integers in their scale); NaN: NA
  int line = 0;
};
struct Likert {
  std::string source;
  Design design;
  std::vector<LikertRow> rows;
};

struct PreferenceRow {
  std::string subject;
  int preferred = 0;  // index into design.cells
  int line = 0;
};
struct Preferences {
  std::string source;
  Design design;
  std::vector<PreferenceRow> rows;
};

// Each reader validates every cell (see docs/statistics.md) and throws InputError. Without a
// design, read_trials infers it from the condition labels (infer_design); likert.csv and
// preferences.csv are read against the design given (the trials' design, or the paper's).
Trials read_trials(const std::filesystem::path& path, const std::optional<Design>& design = std::nullopt);
Likert read_likert(const std::filesystem::path& path, const Design& design = paper_design());
Preferences read_preferences(const std::filesystem::path& path, const Design& design = paper_design());

// The same, from a stream; `source` names it in messages.
Trials read_trials(std::istream& in, const std::string& source, const std::optional<Design>& design = std::nullopt);
Likert read_likert(std::istream& in, const std::string& source, const Design& design = paper_design());
Preferences read_preferences(std::istream& in, const std::string& source, const Design& design = paper_design());

}  // namespace nudge::stats
