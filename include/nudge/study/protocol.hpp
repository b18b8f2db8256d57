#pragma once
// The experimental protocol of Sect. III-C: N subjects, each doing R repetitions of each of
// the four conditions. Conditions come in blocks (the R repetitions of one condition in a
// row, then its effectiveness rating); the block order is counterbalanced across subjects
// with a balanced Latin square (every condition appears in every position, and follows
// every other condition, equally often), rows assigned to subjects in a seeded random order.
// Every trial has its own seed, derived from the study seed, so a study is reproducible
// whatever the number of threads and can be resumed.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nudge/control/condition.hpp"

namespace nudge::study {

struct PlannedTrial {
  int index = 0;  // position in the subject's session, 0-based
  control::Condition condition;
  int repetition = 1;  // 1..R
  std::uint64_t trial_seed = 0;
};

struct SubjectPlan {
  std::string id;  // "S01"
  std::uint64_t subject_seed = 0;
  std::vector<control::Condition> block_order;
  std::vector<PlannedTrial> trials;
};

struct Protocol {
  std::uint64_t seed = 1;
  int repetitions = 2;
  std::vector<SubjectPlan> subjects;
};

// Throws std::invalid_argument when subjects < 1 or repetitions < 1.
Protocol make_protocol(int subjects, int repetitions, std::uint64_t seed);

// The balanced Latin square row used for a subject's block order (4 conditions).
std::vector<int> balanced_latin_row(int row, int n = 4);

nlohmann::json to_json(const Protocol& p);
Protocol protocol_from_json(const nlohmann::json& j);  // throws std::invalid_argument

// File-name stem of a trial: "S01_t03_S+PV_r2".
std::string trial_stem(const SubjectPlan& s, const PlannedTrial& t);

}  // namespace nudge::study
