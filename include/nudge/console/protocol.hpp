#pragma once
// The console's WebSocket protocol (JSON text frames), docs/console.md.
//
// Client -> server messages are parsed by parse_client_message(), which accepts only a
// closed set of message types with every field type-checked, finite and in range. Anything
// else (oversized frame, bad JSON, unknown type, missing/extra-typed field, NaN/Inf or
// out-of-range number) is rejected with a reason and never reaches the robot. Parsing is
// done on the WebSocket thread, never in the 1 kHz tick.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

namespace nudge::console {

inline constexpr std::size_t kMaxClientMessageBytes = 4096;
inline constexpr std::size_t kMaxSubjectIdChars = 32;

// One sample of the browser's virtual master: six normalised axes in the master frame
// (x forward, y left, z up, rx, ry, rz), each in [-1, 1]; the server scales them to a
// handle displacement (PV) or velocity (VV).
struct InputMsg {
  std::uint64_t seq = 0;
  std::array<double, 6> axes{};
  bool clutch = false;
  bool gripper_close = false;
};
struct RequestControlMsg {};
struct ReleaseControlMsg {};
struct PingMsg {
  double client_time_ms = 0.0;
};
// Study protocol (commander only).
struct StudyBeginMsg {
  std::string subject;  // [A-Za-z0-9_-]{1,32}
};
struct TrainingMsg {  // start/stop an unrecorded practice run in the current condition
  bool start = true;
};
struct TrialStartMsg {};
struct TrialStopMsg {};    // experimenter aborts the running trial (recorded as not completed)
struct ResetRobotMsg {};   // back to the home pose (not during a trial)
struct AcknowledgeMsg {};  // the operator releases a latched stop (slave stall or fault) after checking the robot
// Any connected client (watchers too) may stop the robot: the loop brakes to rest and stays
// stopped, a running trial is aborted, until the commander resumes.
struct StopMsg {};
struct ResumeMsg {};       // commander only: releases a stop pressed from a page
// Explicit, logged pre-emption: the sender becomes the commander whoever held control (the
// old commander's input goes neutral; a running trial is aborted).
struct TakeControlMsg {};
struct LikertMsg {
  std::string condition;  // "S+PV" ...
  int value = 0;          // bipolar nine-point scale, -4..+4
};
struct PreferenceMsg {
  std::string condition;
};

using ClientMessage = std::variant<InputMsg, RequestControlMsg, ReleaseControlMsg, PingMsg, StudyBeginMsg,
                                   TrainingMsg, TrialStartMsg, TrialStopMsg, ResetRobotMsg, LikertMsg,
                                   PreferenceMsg, AcknowledgeMsg, StopMsg, ResumeMsg, TakeControlMsg>;

enum class RejectReason {
  kOversized,
  kBadJson,
  kNotObject,
  kUnknownType,
  kBadField,     // missing field or wrong JSON type
  kNonFinite,    // NaN / Inf (JSON has no literal for them, but huge exponents overflow)
  kOutOfRange,
  kDuplicateKey,  // an object with a key given twice (JSON parsers disagree on which wins)
  kCount
};
std::string_view to_string(RejectReason r);

struct ParseResult {
  std::optional<ClientMessage> message;
  RejectReason reason = RejectReason::kBadJson;  // valid only when !message
  std::string detail;                              // human-readable, for the log
};

ParseResult parse_client_message(std::string_view text);

// Thread-safe counters of dropped messages, by reason.
class DropCounters {
 public:
  void count(RejectReason r) noexcept { c_[static_cast<std::size_t>(r)].fetch_add(1, std::memory_order_relaxed); }
  std::uint64_t get(RejectReason r) const noexcept { return c_[static_cast<std::size_t>(r)].load(std::memory_order_relaxed); }
  std::uint64_t total() const noexcept;

 private:
  std::array<std::atomic<std::uint64_t>, static_cast<std::size_t>(RejectReason::kCount)> c_{};
};

// Whether the subject id is acceptable as a CSV field and a file name.
bool valid_subject_id(std::string_view id);

}  // namespace nudge::console
