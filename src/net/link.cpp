#include "nudge/net/link.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace nudge::net {

void LinkParams::validate() const {
  if (!(std::isfinite(stale_after_s) && stale_after_s > 0.0 && stale_after_s <= 10.0))
    throw std::invalid_argument("link: stale_after_s must be in (0, 10] s, got " + std::to_string(stale_after_s));
  if (resume_samples < 1 || resume_samples > 100000)
    throw std::invalid_argument("link: resume_samples must be in [1, 100000], got " + std::to_string(resume_samples));
  if (!(std::isfinite(cue_fade_s) && cue_fade_s > 0.0 && cue_fade_s <= 10.0))
    throw std::invalid_argument("link: cue_fade_s must be in (0, 10] s, got " + std::to_string(cue_fade_s));
  if (!(std::isfinite(handover_quiet_s) && handover_quiet_s >= 0.0 && handover_quiet_s <= 3600.0))
    throw std::invalid_argument("link: handover_quiet_s must be in [0, 3600] s, got " + std::to_string(handover_quiet_s));
  if (max_sequence_jump < 1 || max_sequence_jump > 1000000)
    throw std::invalid_argument("link: max_sequence_jump must be in [1, 1000000], got " +
                                std::to_string(max_sequence_jump));
  if (!(std::isfinite(sender_period_s) && sender_period_s >= 1e-5 && sender_period_s <= 1.0))
    throw std::invalid_argument("link: sender_period_s must be in [1e-5, 1] s, got " + std::to_string(sender_period_s));
  if (!(std::isfinite(alarm_hold_s) && alarm_hold_s > 0.0 && alarm_hold_s <= 3600.0))
    throw std::invalid_argument("link: alarm_hold_s must be in (0, 3600] s, got " + std::to_string(alarm_hold_s));
}

const char* to_string(SampleVerdict v) noexcept {
  switch (v) {
    case SampleVerdict::kAccepted: return "accepted";
    case SampleVerdict::kNewSession: return "new session";
    case SampleVerdict::kTakenOver: return "taken over";
    case SampleVerdict::kReleased: return "released";
    case SampleVerdict::kDuplicate: return "duplicate";
    case SampleVerdict::kReordered: return "reordered";
    case SampleVerdict::kForeign: return "foreign sender";
    case SampleVerdict::kJump: return "sequence jump";
    case SampleVerdict::kIgnored: return "ignored release";
  }
  return "?";
}

namespace {
std::int64_t to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }
}  // namespace

std::uint32_t link_alarms(const StreamStats& s, std::int64_t now_ns, const LinkParams& p) noexcept {
  const std::int64_t hold = to_ns(p.alarm_hold_s);
  auto recent = [&](std::int64_t t) { return t != 0 && now_ns - t <= hold; };
  std::uint32_t a = 0;
  if (recent(s.last_foreign_ns)) a |= kAlarmForeignSender;
  if (recent(s.last_jump_ns)) a |= kAlarmSequenceJump;
  if (recent(s.last_takeover_ns)) a |= kAlarmTakenOver;
  return a;
}

StreamReceiver::StreamReceiver(const LinkParams& p)
    : stale_ns_(to_ns(p.stale_after_s)),
      quiet_ns_(to_ns(p.handover_quiet_s)),
      period_ns_(to_ns(p.sender_period_s)),
      max_jump_(p.max_sequence_jump) {
  p.validate();
}

SampleVerdict StreamReceiver::bind(const SampleMeta& s, std::int64_t now_ns, SampleVerdict verdict,
                                   Arrival& arrival) noexcept {
  bound_ = true;
  session_ = s.session;
  source_ = s.source;
  run_ = 1;
  ++stats_.sessions;
  stats_.bound_session = s.session;
  last_seq_ = s.sequence;
  last_arrival_ns_ = now_ns;
  anchor_seq_ = s.sequence;
  anchor_ns_ = now_ns;
  ++stats_.accepted;
  arrival = Arrival{now_ns, run_, s.session, s.sequence, false};
  return verdict;
}

SampleVerdict StreamReceiver::on_sample(const SampleMeta& s, std::int64_t now_ns, Arrival& arrival) noexcept {
  if (!bound_) {
    // A free link: the first sender binds it. A release binds nothing (the last samples of a
    // sender that has just released arrive after its first release).
    if (s.handover == Handover::kRelease) {
      ++stats_.ignored;
      return SampleVerdict::kIgnored;
    }
    return bind(s, now_ns, SampleVerdict::kNewSession, arrival);
  }
  const std::int64_t silent_ns = now_ns - last_arrival_ns_;
  if (s.session != session_ || s.source != source_) {
    // A second sender must not take over a live stream, nor one that merely stalled: only
    // an explicit take-over, once the bound sender has been silent for handover_quiet_s.
    if (s.handover == Handover::kTakeOver && silent_ns >= quiet_ns_) {
      ++stats_.takeovers;
      stats_.last_takeover_ns = now_ns;
      return bind(s, now_ns, SampleVerdict::kTakenOver, arrival);
    }
    ++stats_.foreign;
    stats_.foreign_session = s.session;
    stats_.last_foreign_ns = now_ns;
    return SampleVerdict::kForeign;
  }
  if (s.sequence == last_seq_) {
    ++stats_.duplicates;
    return SampleVerdict::kDuplicate;
  }
  if (s.sequence < last_seq_) {
    ++stats_.reordered;
    return SampleVerdict::kReordered;
  }
  const std::uint64_t step = s.sequence - last_seq_;
  // A real sender counts one per tick: in the time since a reference sample it can have
  // advanced by elapsed / period; twice that plus the window absorbs arrival jitter. The
  // references: the last accepted sample, and the anchor (link.hpp; anchor_seq_ <= last_seq_).
  const auto ticks_since = [this](std::int64_t ns) {
    return ns > 0 ? static_cast<std::uint64_t>(ns / period_ns_) : std::uint64_t{0};
  };
  const auto possible = [this](std::uint64_t steps, std::uint64_t ticks) {
    return steps <= max_jump_ || steps - max_jump_ <= 2 * ticks;
  };
  const std::uint64_t anchor_ticks = ticks_since(now_ns - anchor_ns_);
  if (!possible(step, ticks_since(silent_ns)) && !possible(s.sequence - anchor_seq_, anchor_ticks)) {
    ++stats_.jumps;
    stats_.last_jump_ns = now_ns;
    return SampleVerdict::kJump;
  }
  if (now_ns - anchor_ns_ > kAnchorHorizonNs || s.sequence - anchor_seq_ > anchor_ticks) {
    anchor_seq_ = s.sequence;
    anchor_ns_ = now_ns;
  }
  const bool stale = silent_ns > stale_ns_;
  const std::uint64_t skipped = step - 1;
  stats_.lost += skipped;
  // The run counts samples that are both consecutive in sequence and timely: a skipped
  // number or a pause longer than the staleness limit breaks it.
  if (skipped == 0 && !stale) {
    ++run_;
  } else {
    ++stats_.gaps;
    run_ = 1;
  }
  last_seq_ = s.sequence;
  last_arrival_ns_ = now_ns;
  ++stats_.accepted;
  arrival = Arrival{now_ns, run_, s.session, s.sequence, false};
  if (s.handover == Handover::kRelease) {
    bound_ = false;
    ++stats_.releases;
    stats_.bound_session = 0;
    arrival.released = true;
    return SampleVerdict::kReleased;
  }
  return SampleVerdict::kAccepted;
}

CommandGate::CommandGate(const LinkParams& p)
    : stale_ns_(to_ns(p.stale_after_s)), resume_(static_cast<std::uint32_t>(p.resume_samples)) {
  p.validate();
}

bool CommandGate::update(bool have, const Arrival& latest, std::int64_t now_ns) noexcept {
  const bool fresh = have && now_ns - latest.arrival_ns <= stale_ns_;
  if (following_) {
    // Single losses are tolerated while the stream stays fresh; staleness or another
    // session stops the slave.
    if (!fresh || latest.session != session_ || latest.released) {
      following_ = false;
      ++stops_;
    }
  }
  if (!following_ && fresh && !latest.released && latest.run >= resume_) {
    following_ = true;
    session_ = latest.session;
    ++resumes_;
  }
  return following_;
}

CueFader::CueFader(const LinkParams& p, double dt_s)
    : stale_ns_(to_ns(p.stale_after_s)), resume_(static_cast<std::uint32_t>(p.resume_samples)) {
  p.validate();
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) throw std::invalid_argument("CueFader: dt_s must be > 0");
  step_ = dt_s / p.cue_fade_s;
}

double CueFader::update(bool have, const Arrival& latest, std::int64_t now_ns) noexcept {
  const bool fresh_now = have && now_ns - latest.arrival_ns <= stale_ns_;
  // Fade in again only once the stream is continuous, so a flickering link does not pulse.
  if (!fresh_now)
    fresh_ = false;
  else if (!fresh_ && latest.run >= resume_)
    fresh_ = true;
  gain_ += fresh_ ? step_ : -step_;
  gain_ = gain_ < 0.0 ? 0.0 : (gain_ > 1.0 ? 1.0 : gain_);
  return gain_;
}

}  // namespace nudge::net
