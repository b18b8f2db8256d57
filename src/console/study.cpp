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
  // Williams square for n = 4: row r = (0, 1, 3, 2) + r mod 4.
  static constexpr std::array<int, 4> kFirstRow{0, 1, 3, 2};
  std::mt19937_64 rng(seed);
  std::array<int, 4> letters{0, 1, 2, 3}, rows{0, 1, 2, 3};
  // Fisher-Yates with our own index draws: std::shuffle's use of the engine is unspecified,
  // so it could differ between standard libraries.
  auto shuffle = [&rng](std::array<int, 4>& a) {
    for (int i = 3; i > 0; --i) {
      const int j = static_cast<int>(rng() % static_cast<std::uint64_t>(i + 1));
      std::swap(a[static_cast<std::size_t>(i)], a[static_cast<std::size_t>(j)]);
    }
  };
  shuffle(letters);
  shuffle(rows);
  const int row = rows[static_cast<std::size_t>(((subject_index % 4) + 4) % 4)];
  std::array<std::string, 4> out;
  for (std::size_t pos = 0; pos < 4; ++pos) {
    const int letter = (kFirstRow[pos] + row) % 4;
    out[pos] = control::to_string(control::kPaperConditions[static_cast<std::size_t>(letters[static_cast<std::size_t>(letter)])]);
  }
  return out;
}

namespace {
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
  fs::create_directories(opt_.dir / "logs");
  const fs::path proto = opt_.dir / "protocol.json";
  if (fs::exists(proto)) {
    std::ifstream in(proto);
    json j = json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object())
      throw std::runtime_error("study: " + proto.string() + " is not valid JSON");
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
  const fs::path tmp = opt_.dir / "protocol.json.tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) throw std::runtime_error("study: cannot write " + tmp.string());
  }
  fs::rename(tmp, opt_.dir / "protocol.json");
}

void StudySession::append_line(const std::string& file, const std::string& header, const std::string& line) const {
  const fs::path p = opt_.dir / file;
  const bool fresh = !fs::exists(p) || fs::file_size(p) == 0;
  if (!fresh) {
    std::ifstream in(p);
    std::string first;
    std::getline(in, first);
    if (first != header)
      throw std::runtime_error("study: " + p.string() + " has an unexpected header: " + first);
  }
  std::ofstream out(p, std::ios::app);
  if (fresh) out << header << "\n";
  out << line << "\n";
  out.flush();
  if (!out) throw std::runtime_error("study: cannot write " + p.string());
}

bool StudySession::subject_known(const std::string& id) const {
  return std::any_of(subjects_.begin(), subjects_.end(), [&](const SubjectEntry& e) { return e.id == id; });
}

std::string StudySession::begin(const std::string& subject) {
  if (phase_ != StudyPhase::kNone && phase_ != StudyPhase::kDone) return "a subject's session is in progress";
  if (!valid_subject_id(subject)) return "subject id must be 1-32 characters of A-Z a-z 0-9 _ -";
  if (subject_known(subject)) return "subject " + subject + " is already in this study folder";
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
    append_line("trials.csv", "subject,condition,repetition,time,length,angle,order_position,log",
                fmt::format("{},{},{},{:.4f},{:.4f},{:.4f},{},{}", subject_, current_condition(), rep_, m.time_s,
                            m.length_m, m.angle_rad, index_ + 1, log_name));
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
    append_line("likert.csv", "subject,condition,likert", fmt::format("{},{},{}", subject_, condition, value + 5));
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
    append_line("preferences.csv", "subject,preferred", fmt::format("{},{}", subject_, condition));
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
      return fmt::format("Condition {} ({}/4): practise with training runs, then start trial {}/{}.", c, index_ + 1,
                         rep_, opt_.repetitions);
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
