#pragma once
// The study protocol for real subjects (paper Sect. III-C), run from the browser:
//   subject id -> counterbalanced condition order -> per condition: training runs (not
//   recorded), `repetitions` recorded trials, the nine-point bipolar Likert question on its
//   effectiveness -> at the end the preferred condition.
// It writes the same study folder as the virtual study, so `nudge analyze DIR` reads it:
//   protocol.json, trials.csv (subject,condition,repetition,time,length,angle,...),
//   likert.csv (subject,condition,likert), preferences.csv (subject,preferred), logs/.
// Several subjects (several console sessions, one after the other) append to one folder;
// protocol.json keeps the subjects and their orders so the counterbalancing continues across
// sessions. The folder is written through study::StudyFolder: one console at a time (a second
// one on the same folder is refused with a clear error), every file replaced atomically.
//
// Order: study::block_order, the virtual study's balanced Latin square (Williams design):
// subject n (0-based, in order of arrival in the folder) takes row n mod 4 of its group's
// seeded row order, so every four consecutive subjects see each condition once in each
// position and each condition follows every other once.
//
// Resuming: begin() with the id of a subject already in the folder (a console that crashed
// or was stopped mid-session) continues that subject where the tables say it stopped: the
// recorded trials and answers are kept, the next trial of the condition in progress (or its
// Likert question, or the preference) comes next. A trial that was running is redone.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace nudge::study {
class StudyFolder;
}

namespace nudge::console {

// study::block_order as condition names.
std::array<std::string, 4> counterbalanced_order(std::uint64_t seed, int subject_index);

enum class StudyPhase { kNone, kReady, kTraining, kTrial, kLikert, kPreference, kDone };
const char* to_string(StudyPhase p);

struct TrialMetricsResult {
  double time_s = 0.0;     // completion time: first motion of the arm -> block lifted
  double length_m = 0.0;   // path length of the gripper (TCP)
  double angle_rad = 0.0;  // accumulated rotation of the gripper
};

struct StudyOptions {
  std::filesystem::path dir;
  std::uint64_t seed = 2018;
  int repetitions = 2;
};

class StudySession {
 public:
  // Creates the folder (and logs/) if needed and locks it; reads protocol.json if present
  // (its seed and repetitions win over the options so the design stays consistent). Throws
  // std::runtime_error on an unreadable or inconsistent folder, or one another process is
  // writing.
  explicit StudySession(StudyOptions options);
  ~StudySession();

  // Each returns "" on success or a message for the operator (nothing changes then).
  // begin() with a known subject resumes it (see above); resumed() then says so.
  std::string begin(const std::string& subject);
  std::string start_training();
  std::string stop_training();
  std::string start_trial();
  // The running trial ended with the block lifted: recorded, repetition advanced.
  std::string finish_trial(const TrialMetricsResult& m, const std::string& log_name);
  // The experimenter stopped the running trial: logged as aborted, the repetition is redone.
  std::string abort_trial(const std::string& log_name);
  std::string answer_likert(const std::string& condition, int value);
  std::string answer_preference(const std::string& condition);

  StudyPhase phase() const { return phase_; }
  const std::string& subject() const { return subject_; }
  const std::array<std::string, 4>& order() const { return order_; }
  int condition_index() const { return index_; }           // into order()
  int repetition() const { return rep_; }                  // 1-based, of the next/current trial
  int repetitions() const { return opt_.repetitions; }
  std::uint64_t seed() const { return opt_.seed; }
  std::string current_condition() const;                   // "" before begin()
  std::string message() const;                             // what to do next, for the UI
  bool resumed() const { return resumed_; }                // the current subject was resumed
  const std::filesystem::path& dir() const { return opt_.dir; }
  // File name (under logs/) for the current trial's log.
  std::string trial_log_name(bool training) const;

 private:
  void write_protocol() const;
  bool subject_known(const std::string& id) const;
  std::string resume(const std::string& subject);

  StudyOptions opt_;
  std::unique_ptr<study::StudyFolder> folder_;
  struct SubjectEntry {
    std::string id;
    std::array<std::string, 4> order;
    std::string started;
  };
  std::vector<SubjectEntry> subjects_;
  StudyPhase phase_ = StudyPhase::kNone;
  std::string subject_;
  std::array<std::string, 4> order_{};
  int index_ = 0, rep_ = 1, training_runs_ = 0, aborted_ = 0;
  bool resumed_ = false;
};

}  // namespace nudge::console
