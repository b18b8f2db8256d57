#include "nudge/console/study.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>

#include "nudge/console/protocol.hpp"
#include "nudge/control/condition.hpp"
#include "nudge/study/folder.hpp"

namespace nudge::console {

namespace fs = std::filesystem;
using nlohmann::json;

const char* to_string(StudyPhase p) {
  switch (p) {
    case StudyPhase::kNone: return "none";
    case StudyPhase::kReady: return "ready";
    case StudyPhase::kTraining: return "training";
    case StudyPhase::kTrial: return "trial";
    case StudyPhase::kLikert: return "likert";
    case StudyPhase::kPreference: return "preference";
    case StudyPhase::kDone: return "done";
  }
  return "?";
}

std::array<std::string, 4> counterbalanced_order(std::uint64_t seed, int subject_index) {
  const std::array<int, 4> order = study::block_order(seed, subject_index);
  std::array<std::string, 4> out;
  for (std::size_t pos = 0; pos < 4; ++pos)
    out[pos] = control::to_string(control::kPaperConditions[static_cast<std::size_t>(order[pos])]);
  return out;
}

namespace {
constexpr const char* kTrialsHeader = "subject,condition,repetition,time,length,angle,order_position,log";
constexpr const char* kLikertHeader = "subject,condition,likert";
constexpr const char* kPreferencesHeader = "subject,preferred";

// The first n comma-separated fields of a table row.
std::vector<std::string> fields(const std::string& row, std::size_t n) {
  std::vector<std::string> f;
  std::size_t start = 0;
  while (f.size() < n) {
    const std::size_t comma = row.find(',', start);
    f.push_back(row.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return f;
}

std::string now_iso() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}
}  // namespace

StudySession::StudySession(StudyOptions options) : opt_(std::move(options)) {
  if (opt_.dir.empty()) throw std::runtime_error("study: no output folder");
  if (opt_.repetitions < 1 || opt_.repetitions > 20) throw std::runtime_error("study: repetitions must be 1..20");
  folder_ = std::make_unique<study::StudyFolder>(opt_.dir);  // throws if another console writes it
  fs::create_directories(opt_.dir / "logs");
  const fs::path proto = opt_.dir / "protocol.json";
  if (folder_->has_protocol()) {
    json j;
    try {
      j = folder_->read_protocol();
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("study: ") + e.what());
    }
    try {
      if (j.contains("seed")) opt_.seed = j.at("seed").get<std::uint64_t>();
      if (j.contains("repetitions")) opt_.repetitions = j.at("repetitions").get<int>();
      if (j.contains("subjects"))
        for (const auto& s : j.at("subjects")) {
          SubjectEntry e;
          e.id = s.at("id").get<std::string>();
          const auto ord = s.at("order").get<std::vector<std::string>>();
          if (ord.size() != 4) throw std::runtime_error("order must have 4 conditions");
          std::copy(ord.begin(), ord.end(), e.order.begin());
          e.started = s.value("started", "");
          subjects_.push_back(std::move(e));
        }
    } catch (const std::exception& e) {
      throw std::runtime_error("study: " + proto.string() + ": " + e.what());
    }
  }
  write_protocol();
}

void StudySession::write_protocol() const {
  json subs = json::array();
  for (const auto& s : subjects_) subs.push_back({{"id", s.id}, {"order", s.order}, {"started", s.started}});
  json conds = json::array();
  for (const auto& c : control::kPaperConditions) conds.push_back(control::to_string(c));
  json j{{"source", "nudge console"},
         {"kind", "human"},
         {"conditions", conds},
         {"repetitions", opt_.repetitions},
         {"seed", opt_.seed},
         {"design", "balanced Latin square over conditions (blocks), row = subject index mod 4"},
         {"metrics", {{"time", "s, first arm motion to block lifted"},
                      {"length", "m, gripper path length"},
                      {"angle", "rad, accumulated gripper rotation"}}},
         {"likert", "bipolar nine-point scale -4..+4, effectiveness, asked after each condition"},
         {"subjects", subs}};
  folder_->write_protocol(j);
}

StudySession::~StudySession() = default;

bool StudySession::subject_known(const std::string& id) const {
  return std::any_of(subjects_.begin(), subjects_.end(), [&](const SubjectEntry& e) { return e.id == id; });
}

std::string StudySession::begin(const std::string& subject) {
  if (phase_ != StudyPhase::kNone && phase_ != StudyPhase::kDone) return "a subject's session is in progress";
  if (!valid_subject_id(subject)) return "subject id must be 1-32 characters of A-Z a-z 0-9 _ -";
  if (subject_known(subject)) return resume(subject);
  resumed_ = false;
  SubjectEntry e{subject, counterbalanced_order(opt_.seed, static_cast<int>(subjects_.size())), now_iso()};
  subjects_.push_back(e);
  try {
    write_protocol();
  } catch (const std::exception& ex) {
    subjects_.pop_back();
    return ex.what();
  }
  subject_ = subject;
  order_ = e.order;
  index_ = 0;
  rep_ = 1;
  training_runs_ = 0;
  aborted_ = 0;
  phase_ = StudyPhase::kReady;
  return "";
}

std::string StudySession::resume(const std::string& subject) {
  const auto it =
      std::find_if(subjects_.begin(), subjects_.end(), [&](const SubjectEntry& e) { return e.id == subject; });
  std::array<int, 4> trials_done{}, answered{};
  bool preferred = false;
  try {
    for (const std::string& row : folder_->read_rows("trials.csv", kTrialsHeader)) {
      const auto f = fields(row, 2);
      if (f.size() < 2 || f[0] != subject) continue;
      const auto pos = std::find(it->order.begin(), it->order.end(), f[1]);
      if (pos == it->order.end()) return "trials.csv has a condition " + f[1] + " not in " + subject + "'s order";
      ++trials_done[static_cast<std::size_t>(pos - it->order.begin())];
    }
    for (const std::string& row : folder_->read_rows("likert.csv", kLikertHeader)) {
      const auto f = fields(row, 2);
      if (f.size() < 2 || f[0] != subject) continue;
      const auto pos = std::find(it->order.begin(), it->order.end(), f[1]);
      if (pos == it->order.end()) return "likert.csv has a condition " + f[1] + " not in " + subject + "'s order";
      ++answered[static_cast<std::size_t>(pos - it->order.begin())];
    }
    for (const std::string& row : folder_->read_rows("preferences.csv", kPreferencesHeader))
      if (fields(row, 1).front() == subject) preferred = true;
  } catch (const std::exception& e) {
    return e.what();
  }
  if (preferred) return "subject " + subject + " has completed the study in this folder";
  // Conditions are done in order: the first one without its Likert answer is in progress.
  int c = 0;
  while (c < 4 && answered[static_cast<std::size_t>(c)] > 0) ++c;
  for (int k = c + 1; k < 4; ++k)
    if (answered[static_cast<std::size_t>(k)] > 0 || trials_done[static_cast<std::size_t>(k)] > 0)
      return "the tables of " + subject + " do not follow the protocol's order: resume by hand";
  subject_ = subject;
  order_ = it->order;
  training_runs_ = 0;
  aborted_ = 0;
  resumed_ = true;
  if (c == 4) {
    index_ = 3;
    rep_ = opt_.repetitions;
    phase_ = StudyPhase::kPreference;
    return "";
  }
  index_ = c;
  const int done = trials_done[static_cast<std::size_t>(c)];
  if (done >= opt_.repetitions) {
    rep_ = opt_.repetitions;
    phase_ = StudyPhase::kLikert;
  } else {
    rep_ = done + 1;
    phase_ = StudyPhase::kReady;
  }
  return "";
}

std::string StudySession::current_condition() const {
  if (phase_ == StudyPhase::kNone) return "";
  return order_[static_cast<std::size_t>(std::min(index_, 3))];
}

std::string StudySession::start_training() {
  if (phase_ != StudyPhase::kReady) return "training can start only between trials";
  phase_ = StudyPhase::kTraining;
  ++training_runs_;
  return "";
}
std::string StudySession::stop_training() {
  if (phase_ != StudyPhase::kTraining) return "no training run in progress";
  phase_ = StudyPhase::kReady;
  return "";
}
std::string StudySession::start_trial() {
  if (phase_ != StudyPhase::kReady) return "a trial can start only when ready";
  phase_ = StudyPhase::kTrial;
  return "";
}

std::string StudySession::trial_log_name(bool training) const {
  std::string c = current_condition();
  std::replace(c.begin(), c.end(), '+', '_');
  if (training) return fmt::format("{}_{}_training{}.csv", subject_, c, training_runs_);
  return fmt::format("{}_{}_rep{}{}.csv", subject_, c, rep_, aborted_ ? fmt::format("_try{}", aborted_ + 1) : "");
}

std::string StudySession::finish_trial(const TrialMetricsResult& m, const std::string& log_name) {
  if (phase_ != StudyPhase::kTrial) return "no trial in progress";
  try {
    folder_->append_row("trials.csv", kTrialsHeader,
                        fmt::format("{},{},{},{:.4f},{:.4f},{:.4f},{},{}", subject_, current_condition(), rep_,
                                    m.time_s, m.length_m, m.angle_rad, index_ + 1, log_name));
  } catch (const std::exception& e) {
    return e.what();
  }
  aborted_ = 0;
  if (rep_ < opt_.repetitions) {
    ++rep_;
    phase_ = StudyPhase::kReady;
  } else {
    phase_ = StudyPhase::kLikert;
  }
  return "";
}

std::string StudySession::abort_trial(const std::string&) {
  if (phase_ != StudyPhase::kTrial) return "no trial in progress";
  ++aborted_;
  phase_ = StudyPhase::kReady;
  return "";
}

std::string StudySession::answer_likert(const std::string& condition, int value) {
  if (phase_ != StudyPhase::kLikert) return "no question pending";
  if (condition != current_condition()) return "the answer is for " + condition + ", the question is about " +
                                               current_condition();
  if (value < -4 || value > 4) return "answer must be within -4..+4";
  try {
    // Shown as the bipolar -4..+4; stored 1..9 (5 = neutral) as the virtual study and
    // `nudge analyze` use.
    folder_->append_row("likert.csv", kLikertHeader, fmt::format("{},{},{}", subject_, condition, value + 5));
  } catch (const std::exception& e) {
    return e.what();
  }
  if (index_ < 3) {
    ++index_;
    rep_ = 1;
    training_runs_ = 0;
    phase_ = StudyPhase::kReady;
  } else {
    phase_ = StudyPhase::kPreference;
  }
  return "";
}

std::string StudySession::answer_preference(const std::string& condition) {
  if (phase_ != StudyPhase::kPreference) return "no preference question pending";
  if (std::find(order_.begin(), order_.end(), condition) == order_.end()) return "unknown condition " + condition;
  try {
    folder_->append_row("preferences.csv", kPreferencesHeader, fmt::format("{},{}", subject_, condition));
  } catch (const std::exception& e) {
    return e.what();
  }
  phase_ = StudyPhase::kDone;
  return "";
}

std::string StudySession::message() const {
  const std::string c = current_condition();
  switch (phase_) {
    case StudyPhase::kNone: return "Enter a subject id and press Begin.";
    case StudyPhase::kReady:
      return fmt::format("{}Condition {} ({}/4): practise with training runs, then start trial {}/{}.",
                         resumed_ ? fmt::format("Subject {} resumed. ", subject_) : "", c, index_ + 1, rep_,
                         opt_.repetitions);
    case StudyPhase::kTraining: return fmt::format("Training in {}: not recorded. Stop training when ready.", c);
    case StudyPhase::kTrial:
      return fmt::format("Trial {}/{} in {}: grasp the block and lift it.", rep_, opt_.repetitions, c);
    case StudyPhase::kLikert: return fmt::format("Rate the effectiveness of {}.", c);
    case StudyPhase::kPreference: return "Which condition was the most effective?";
    case StudyPhase::kDone: return fmt::format("Subject {} done. Thank you! Enter the next subject id.", subject_);
  }
  return "";
}

}  // namespace nudge::console
