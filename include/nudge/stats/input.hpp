#pragma once
// Study data files read by the statistics module: trials.csv, likert.csv, preferences.csv.
// Formats and the handling of bad input are documented in docs/statistics.md.
#include <array>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace nudge::stats {

// The four conditions of the paper (involvement S/T before '+', coupling PV/VV after), in the
// order used everywhere in this module (arrays indexed by condition use this order).
inline constexpr std::array<std::string_view, 4> kConditions{"S+PV", "S+VV", "T+PV", "T+VV"};
inline constexpr int kNumConditions = 4;

// Index of a condition label in kConditions, or nullopt for an unknown label.
std::optional<int> condition_index(std::string_view label);

// Bad input: the message reads "file:line: what is wrong" (line 1 is the header; the line is
// left out only for problems of the file as a whole, e.g. "file: cannot open").
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TrialRow {
  std::string subject;
  int condition = 0;   // index into kConditions
  int repetition = 0;  // >= 1
  double time_s = 0, length_m = 0, angle_rad = 0;
  int line = 0;        // line in the source file
};
struct Trials {
  std::string source;  // file name used in messages
  std::vector<TrialRow> rows;
};

struct LikertRow {
  std::string subject;
  int condition = 0;
  int rating = 0;  // 1..9
  int line = 0;
};
struct Likert {
  std::string source;
  std::vector<LikertRow> rows;
};

struct PreferenceRow {
  std::string subject;
  int preferred = 0;  // index into kConditions
  int line = 0;
};
struct Preferences {
  std::string source;
  std::vector<PreferenceRow> rows;
};

// Each reader validates every cell (see docs/statistics.md) and throws InputError.
Trials read_trials(const std::filesystem::path& path);
Likert read_likert(const std::filesystem::path& path);
Preferences read_preferences(const std::filesystem::path& path);

// The same, from a stream; `source` names it in messages.
Trials read_trials(std::istream& in, const std::string& source);
Likert read_likert(std::istream& in, const std::string& source);
Preferences read_preferences(std::istream& in, const std::string& source);

}  // namespace nudge::stats
