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
  if (!(std::isfinite(cue_fade_s) && cue_fade_s > 0.0))
    throw std::invalid_argument("link: cue_fade_s must be > 0, got " + std::to_string(cue_fade_s));
}

namespace {
std::int64_t to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }
}  // namespace

StreamReceiver::StreamReceiver(const LinkParams& p) : stale_ns_(to_ns(p.stale_after_s)) { p.validate(); }

SampleVerdict StreamReceiver::on_sample(std::uint64_t session, std::uint64_t sequence, std::int64_t now_ns,
                                        Arrival& arrival) noexcept {
  const bool stale = !have_ || now_ns - last_arrival_ns_ > stale_ns_;
  SampleVerdict verdict = SampleVerdict::kAccepted;
  if (!have_ || session != session_) {
    // A second sender must not take over a live stream; after the live one went quiet, a
    // new session (a restarted master or slave) is adopted and sequencing starts afresh.
    if (have_ && !stale) {
      ++stats_.foreign;
      return SampleVerdict::kForeign;
    }
    verdict = SampleVerdict::kNewSession;
    ++stats_.sessions;
    session_ = session;
    run_ = 1;
  } else if (sequence == last_seq_) {
    ++stats_.duplicates;
    return SampleVerdict::kDuplicate;
  } else if (sequence < last_seq_) {
    ++stats_.reordered;
    return SampleVerdict::kReordered;
  } else {
    const std::uint64_t skipped = sequence - last_seq_ - 1;
    stats_.lost += skipped;
    // The run counts samples that are both consecutive in sequence and timely: a skipped
    // number or a pause longer than the staleness limit breaks it.
    if (skipped == 0 && !stale) {
      ++run_;
    } else {
      ++stats_.gaps;
      run_ = 1;
    }
  }
  have_ = true;
  last_seq_ = sequence;
  last_arrival_ns_ = now_ns;
  ++stats_.accepted;
  arrival.arrival_ns = now_ns;
  arrival.run = run_;
  arrival.session = session;
  arrival.sequence = sequence;
  return verdict;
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
    if (!fresh || latest.session != session_) {
      following_ = false;
      ++stops_;
    }
  }
  if (!following_ && fresh && latest.run >= resume_) {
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
