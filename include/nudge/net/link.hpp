#pragma once
// Safety logic of the master-slave link, free of any middleware so it can be tested with
// a fake clock and reused over DDS or the in-process channel model.
//
//   StreamReceiver  (receive thread)  drops duplicates, reordered samples and foreign
//                                     sessions; counts the current run of consecutive,
//                                     timely samples; stamps arrival with the local clock.
//   CommandGate     (slave tick)      follow commands only while they are fresh; start or
//                                     resume only after N consecutive in-sequence samples.
//   CueFader        (master tick)     fade the rendered cues to zero while the slave's
//                                     state is stale, back in after it is fresh again.
//
// Freshness is judged on the receiver's own clock (time since the last accepted sample):
// the hosts' clocks are not synchronised, and a constant transport delay must not count as
// staleness (a 100 ms link is slow, not dead).
#include <cstdint>

namespace nudge::net {

struct LinkParams {
  // No accepted sample for this long: the stream is stale. 5 ms + 1 tick of quantisation +
  // the 3 ms stop ramp keeps the slave's stop within 10 ms of the last command, and needs
  // 5 consecutive losses at 1 kHz (p = 3e-7 per tick at 5 % random loss) to trip.
  double stale_after_s = 0.005;
  int resume_samples = 10;       // N consecutive in-sequence samples needed to (re)start
  double cue_fade_s = 0.05;      // master: cue fade-out / fade-in time
  void validate() const;         // throws std::invalid_argument
};

enum class SampleVerdict : std::uint8_t {
  kAccepted,      // newer than anything seen in this session
  kNewSession,    // accepted: first sample, or a new session after the old one went stale
  kDuplicate,     // same sequence number as the last accepted
  kReordered,     // older than the last accepted
  kForeign,       // another session while the current one is still fresh (two senders)
};

inline bool accepted(SampleVerdict v) { return v == SampleVerdict::kAccepted || v == SampleVerdict::kNewSession; }

struct StreamStats {
  std::uint64_t accepted = 0, duplicates = 0, reordered = 0, foreign = 0, gaps = 0, sessions = 0;
  std::uint64_t lost = 0;  // sequence numbers skipped inside a session
};

// Metadata attached to each accepted sample.
struct Arrival {
  std::int64_t arrival_ns = 0;  // receiver clock
  std::uint32_t run = 0;        // consecutive in-sequence, timely samples ending with this one
  std::uint64_t session = 0, sequence = 0;
};

class StreamReceiver {
 public:
  explicit StreamReceiver(const LinkParams& p = {});
  // One call per delivered sample. Fills `arrival` when the verdict is accepted.
  SampleVerdict on_sample(std::uint64_t session, std::uint64_t sequence, std::int64_t now_ns,
                          Arrival& arrival) noexcept;
  const StreamStats& stats() const noexcept { return stats_; }

 private:
  std::int64_t stale_ns_;
  bool have_ = false;
  std::uint64_t session_ = 0, last_seq_ = 0;
  std::int64_t last_arrival_ns_ = 0;
  std::uint32_t run_ = 0;
  StreamStats stats_;
};

class CommandGate {
 public:
  explicit CommandGate(const LinkParams& p = {});
  // Each slave tick: the latest accepted command's arrival (have = false if none yet).
  // Returns whether the slave may follow that command in this tick.
  bool update(bool have, const Arrival& latest, std::int64_t now_ns) noexcept;
  bool following() const noexcept { return following_; }
  std::uint64_t stops() const noexcept { return stops_; }    // Following -> Waiting transitions
  std::uint64_t resumes() const noexcept { return resumes_; }

 private:
  std::int64_t stale_ns_;
  std::uint32_t resume_;
  bool following_ = false;
  std::uint64_t session_ = 0;
  std::uint64_t stops_ = 0, resumes_ = 0;
};

class CueFader {
 public:
  explicit CueFader(const LinkParams& p = {}, double dt_s = 1e-3);
  // Each master tick; returns the gain in [0, 1] applied to the received cues.
  double update(bool have, const Arrival& latest, std::int64_t now_ns) noexcept;
  double gain() const noexcept { return gain_; }
  bool fresh() const noexcept { return fresh_; }

 private:
  std::int64_t stale_ns_;
  std::uint32_t resume_;
  double step_;
  double gain_ = 0.0;
  bool fresh_ = false;
};

}  // namespace nudge::net
