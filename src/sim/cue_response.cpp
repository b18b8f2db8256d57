#include "nudge/sim/cue_response.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace nudge::sim {

CueResponseParams cue_response_params(const SubjectParams& p) noexcept {
  CueResponseParams c;
  c.detect_N = p.cue_detect_N;
  c.weber = p.force_weber;
  c.reaction_s = p.cue_reaction_s;
  c.adapt_s = p.cue_adapt_s;
  c.compensation = p.cue_compensation;
  return c;
}

CueResponse::CueResponse(const CueResponseParams& p, double dt_s) : p_(p) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("CueResponse: " + what); };
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) bad("dt_s must be > 0");
  if (!(p.detect_N > 0.0) || !std::isfinite(p.detect_N)) bad("detect_N must be > 0");
  if (!(p.weber >= 0.0) || !std::isfinite(p.weber)) bad("weber must be >= 0");
  if (!(p.adapt_s > 0.0) || !std::isfinite(p.adapt_s)) bad("adapt_s must be > 0");
  if (!(p.compensation >= 0.0 && p.compensation <= 1.0)) bad("compensation must be in [0, 1]");
  if (!(p.grip_lever_m > 0.0) || !std::isfinite(p.grip_lever_m)) bad("grip_lever_m must be > 0");
  if (!(p.reaction_s >= 0.0) || !std::isfinite(p.reaction_s)) bad("reaction_s must be >= 0");
  const long ticks = std::lround(p.reaction_s / dt_s);
  if (ticks > kHistory - 1)
    bad("reaction_s " + std::to_string(p.reaction_s) + " s exceeds the history of felt forces (" +
        std::to_string((kHistory - 1) * dt_s) + " s at this rate)");
  delay_ticks_ = static_cast<int>(ticks);
  // Forward-Euler step of the first-order compensation; capped at 1 (adapt_s below dt).
  gain_ = std::min(1.0, dt_s / p.adapt_s);
}

void CueResponse::step(const Wrench& felt, const Wrench& own, const bool driven[6], const CueIntent& intent) noexcept {
  // Record what is felt now.
  head_ = (head_ + 1) % kHistory;
  Felt& now = hist_[head_];
  count_ = std::min(count_ + 1, kHistory);
  const bool finite = felt.allFinite() && own.allFinite();
  now.load = finite ? Wrench(felt + comp_) : Wrench(comp_);
  for (int g = 0; g < 2; ++g) {
    const double lever = g == 0 ? 1.0 : p_.grip_lever_m;
    double felt2 = 0.0, own2 = 0.0;
    for (int j = 3 * g; j < 3 * g + 3; ++j)
      if (driven[j]) felt2 += felt[j] * felt[j], own2 += own[j] * own[j];
    // ‖felt‖ > max(detect·lever, weber·‖own‖): with felt2 below (1 − 1e-12)·(detect·lever)²
    // the rounded ‖felt‖ is below detect·lever and nothing is felt (no square roots on the
    // common tick; the exact test otherwise, and for magnitudes near under- or overflow).
    const double detect = p_.detect_N * lever;
    if (detect > 1e-100 && detect < 1e100 && felt2 < detect * detect * (1.0 - 1e-12)) {
      now.felt[g] = false;
      continue;
    }
    const double threshold = std::max(detect, p_.weber * std::sqrt(own2));
    now.felt[g] = finite && std::sqrt(felt2) > threshold;
  }

  // Respond to what was felt reaction_s ago (nothing before that much has been felt).
  if (count_ <= delay_ticks_) return;
  const Felt& then = hist_[(head_ - delay_ticks_ + kHistory) % kHistory];
  bool overriding = false;
  for (int j = 0; j < 6; ++j) {
    if (!driven[j]) {
      comp_[j] = 0.0;
      continue;
    }
    if (!then.felt[j < 3 ? 0 : 1]) continue;  // nothing felt: hold
    const double load = then.load[j];
    // The hand must push the way it wants to go: the load opposes the intended motion.
    const bool opposes = intent.hold_still ? load != 0.0 : intent.sign[j] != 0 && load * intent.sign[j] > 0.0;
    const double target = opposes ? p_.compensation * load : 0.0;
    comp_[j] += gain_ * (target - comp_[j]);
    overriding = overriding || (opposes && p_.compensation > 0.0);
  }
  if (overriding) ++override_ticks_;
}

}  // namespace nudge::sim
