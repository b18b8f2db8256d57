#pragma once
// Safety logic of the master-slave link, free of any middleware so it can be tested with
// a fake clock and reused over DDS or the in-process channel model.
//
//   StreamReceiver  (receive thread)  one sender at a time: binds to the first sender
//                                     (session + writer) and refuses every other one, drops
//                                     duplicates, reordered samples and sequence jumps a real
//                                     sender cannot make; hands over only explicitly (release
//                                     by the bound sender, or a take-over request once the
//                                     bound sender has been silent for handover_quiet_s);
//                                     counts the current run of consecutive, timely samples;
//                                     stamps arrival with the local clock.
//   CommandGate     (slave tick)      follow commands only while they are fresh; start or
//                                     resume only after N consecutive in-sequence samples;
//                                     stop at once on a release.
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
  // One commander. A sample from another sender (another session, or the same session from
  // another DDS writer) is refused while a sender is bound. The bound sender hands over by
  // releasing the link; a new sender may take over (explicitly, Handover::kTakeOver) only
  // after the bound one has been silent this long, so never at a scheduling stall of a few ms.
  double handover_quiet_s = 0.5;
  // Sequence numbers advance by one per sender tick. A sample whose number is more than
  // max_sequence_jump + 2 x (time since the last accepted sample) / sender_period_s ahead
  // is refused: no real sender counts that fast (the factor 2 and the window absorb arrival
  // jitter), so a sample numbered 10^9 ahead cannot lock the real sender out. The same
  // bound from the anchor (StreamReceiver: the accepted sample of the last kAnchorHorizonNs
  // that ran most ahead of one per tick) also admits a sample: after a receiver stall the
  // last accepted samples can be a backlog, old when they arrive, and the live sample after
  // them is then far ahead of them though not of the stream.
  std::uint32_t max_sequence_jump = 100;
  double sender_period_s = 1e-3;
  double alarm_hold_s = 1.0;     // an alarm bit stays set this long after its last event
  void validate() const;         // throws std::invalid_argument
};

// What a sample asks of the link (OperatorCommand_.handover on the wire).
enum class Handover : std::uint8_t {
  kNone = 0,
  kRelease = 1,   // the sender ends its session: the slave stops and the link is free
  kTakeOver = 2,  // the sender asks to replace a bound sender that has gone silent
};

// Alarm bits (OperatorCommand_/SlaveState_ .link_alarms): set while the event is recent
// (LinkParams::alarm_hold_s), so that the other side sees them too.
enum LinkAlarm : std::uint32_t {
  kAlarmForeignSender = 1u << 0,   // samples from another sender were refused
  kAlarmSequenceJump = 1u << 1,    // samples with an impossible sequence jump were refused
  kAlarmNotCommander = 1u << 2,    // master: the slave follows another master
  kAlarmTakenOver = 1u << 3,       // the bound sender was replaced by a take-over
};

enum class SampleVerdict : std::uint8_t {
  kAccepted,      // newer than anything seen from the bound sender
  kNewSession,    // accepted: the link was free (first sample, or after a release); now bound
  kTakenOver,     // accepted: a take-over request replaced a bound sender silent long enough
  kReleased,      // accepted: the bound sender's release; the link is free again
  kDuplicate,     // same sequence number as the last accepted
  kReordered,     // older than the last accepted
  kForeign,       // another sender while one is bound (alarm)
  kJump,          // a sequence jump no real sender makes (alarm)
  kIgnored,       // a release while no sender is bound (its last samples after the release)
};

inline bool accepted(SampleVerdict v) {
  return v == SampleVerdict::kAccepted || v == SampleVerdict::kNewSession || v == SampleVerdict::kTakenOver ||
         v == SampleVerdict::kReleased;
}
const char* to_string(SampleVerdict v) noexcept;

struct StreamStats {
  std::uint64_t accepted = 0, duplicates = 0, reordered = 0, foreign = 0, gaps = 0, sessions = 0;
  std::uint64_t lost = 0;       // sequence numbers skipped inside a session
  std::uint64_t jumps = 0;      // refused: sequence jump beyond the window
  std::uint64_t takeovers = 0, releases = 0, ignored = 0;
  std::uint64_t bound_session = 0;    // the sender now bound (0: none)
  std::uint64_t foreign_session = 0;  // the last refused foreign sender's session
  std::int64_t last_foreign_ns = 0, last_jump_ns = 0, last_takeover_ns = 0;  // receiver clock (0: never)
};

// Alarm bits (LinkAlarm) of these statistics at now_ns.
std::uint32_t link_alarms(const StreamStats& s, std::int64_t now_ns, const LinkParams& p) noexcept;

// Who sent a sample: its session (random per run) and the DDS writer it came through
// (a hash of the writer's GUID; 0 where there is no writer, e.g. the channel model).
struct SampleMeta {
  std::uint64_t session = 0, sequence = 0, source = 0;
  Handover handover = Handover::kNone;
};

// Metadata attached to each accepted sample.
struct Arrival {
  std::int64_t arrival_ns = 0;  // receiver clock
  std::uint32_t run = 0;        // consecutive in-sequence, timely samples ending with this one
  std::uint64_t session = 0, sequence = 0;
  bool released = false;        // the sender released the link with this sample
};

class StreamReceiver {
 public:
  explicit StreamReceiver(const LinkParams& p = {});
  // One call per delivered sample. Fills `arrival` when the verdict is accepted.
  SampleVerdict on_sample(const SampleMeta& sample, std::int64_t now_ns, Arrival& arrival) noexcept;
  SampleVerdict on_sample(std::uint64_t session, std::uint64_t sequence, std::int64_t now_ns,
                          Arrival& arrival) noexcept {
    return on_sample(SampleMeta{session, sequence, 0, Handover::kNone}, now_ns, arrival);
  }
  const StreamStats& stats() const noexcept { return stats_; }
  bool bound() const noexcept { return bound_; }

 private:
  SampleVerdict bind(const SampleMeta& s, std::int64_t now_ns, SampleVerdict verdict, Arrival& arrival) noexcept;
  std::int64_t stale_ns_, quiet_ns_, period_ns_;
  std::uint64_t max_jump_;
  bool bound_ = false;
  std::uint64_t session_ = 0, source_ = 0, last_seq_ = 0;
  std::int64_t last_arrival_ns_ = 0;
  // The anchor of the sequence bound (LinkParams::max_sequence_jump): refreshed by an accepted
  // sample ahead of its one-per-tick extrapolation, or once it is older than the horizon. 1 s:
  // a receiver stall (a descheduled listener thread whose socket buffer overflowed) of up to
  // 1 s then costs no refused samples; the bound never gets looser than 2 s of ticks beyond
  // the stream, so a jump of 10^9 (or 10^4) stays refused.
  static constexpr std::int64_t kAnchorHorizonNs = 1'000'000'000;
  std::uint64_t anchor_seq_ = 0;
  std::int64_t anchor_ns_ = 0;
  std::uint32_t run_ = 0;
  StreamStats stats_;
};

class CommandGate {
 public:
  explicit CommandGate(const LinkParams& p = {});
  // Each slave tick: the latest accepted command's arrival (have = false if none yet).
  // Returns whether the slave may follow that command in this tick.
  // A released command stops the slave at once (no staleness wait).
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
