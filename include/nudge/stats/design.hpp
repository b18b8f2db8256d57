#pragma once
// The design of a within-subject study: its factors and levels, the cells (conditions: every
// combination of one level per factor) with their labels and colours, and the measures with
// units and direction, those of trials.csv (per trial) and those of likert.csv (per subject
// and condition). A design comes from a YAML file (load_design), from the condition labels
// of the data (infer_design), or is the paper's 2x2 (paper_design, the default).
// docs/statistics.md documents the file and the rules.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace nudge::stats {

struct Level {
  std::string name;   // as in the data ("S")
  std::string label;  // in sentences and legends ("shared control")
};

struct Factor {
  std::string name;   // "involvement"
  std::string label;  // in sentences ("human involvement in the control")
  std::vector<Level> levels;  // at least 2
};

struct Cell {
  std::string label;        // the condition's name in the data ("S+PV")
  std::vector<int> levels;  // one level index per factor
  std::string colour;       // "#2166ac"
};

enum class MeasureKind { kContinuous, kOrdinal };
enum class Better { kUnspecified, kLower, kHigher };

struct Measure {
  std::string name;    // CSV column
  std::string label;   // axis titles and captions ("Completion time")
  std::string phrase;  // in sentences ("task completion time")
  std::string unit;    // "s"; empty for a rating scale (shown as its range, "1-9")
  MeasureKind kind = MeasureKind::kContinuous;
  Better better = Better::kUnspecified;
  std::optional<double> min, max;  // accepted values (checked on input)
  bool integer = false;            // values must be integers (the ratings)
};

struct Design {
  std::string name;
  std::vector<Factor> factors;
  std::vector<Cell> cells;        // every combination of levels, the last factor varying fastest
  std::vector<Measure> measures;  // columns of trials.csv
  std::vector<Measure> ratings;   // columns of likert.csv
  std::string separator = "+";    // condition label = level names joined by it (the default)
  std::string conditions_noun = "conditions";  // "the four {noun}" in sentences
  std::string origin;             // "paper", "data" (inferred) or the design file

  bool is_paper() const { return origin == "paper"; }
  int num_cells() const { return static_cast<int>(cells.size()); }
  std::optional<int> cell_index(std::string_view label) const;
  std::vector<std::string> cell_labels() const;
  // Index of the cell with these levels (one per factor).
  int cell_of(const std::vector<int>& levels) const;
  // Every measure: trial measures first, then ratings.
  std::vector<const Measure*> all_measures() const;
};

// An effect of the factorial analysis: a non-empty set of factors (indices, ascending).
// effects() lists main effects first, then two-way interactions, ..., as afex orders them.
struct Effect {
  std::vector<int> factors;
  std::string name;  // factor names joined by ':' ("involvement:coupling")
};
std::vector<Effect> effects(const Design& design);

// The paper's 2x2: involvement (S shared control, T teleoperation) x coupling (PV, VV),
// conditions S+PV, S+VV, T+PV, T+VV with the paper's colours; time [s], length [m], angle [rad]
// (lower is better, >= 0); likert.csv's `likert` 1..9 (higher is better).
const Design& paper_design();

// Reads a design file (YAML, docs/statistics.md). Unknown keys, wrong types, duplicate or
// missing names throw config::ConfigError naming the key path.
Design load_design(const std::filesystem::path& file);
Design design_from_yaml(const std::string& text, const std::string& origin);

// The design the condition labels of the data imply, without a design file: the paper's
// when every label is one of its four; else, when every label splits at '+' into the same
// number k >= 2 of parts and the labels are exactly all combinations of the parts, k factors
// named factor1..factork; else one factor `condition` with one level per label. Levels are
// in natural order (digits compare as numbers). Measures and ratings are the paper's.
// Throws std::invalid_argument when the labels mix the paper's conditions with others (a
// typing error in a paper study must not become another design) or are fewer than 2.
Design infer_design(const std::vector<std::string>& labels);

// Checks a design built in code (names unique and non-empty, >= 2 levels per factor, cells
// complete, ranges sane); throws std::invalid_argument.
void validate(const Design& design);

nlohmann::json to_json(const Design& design);
std::string to_string(MeasureKind kind);
std::string to_string(Better better);

}  // namespace nudge::stats
