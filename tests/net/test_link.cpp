// Sequence filtering, staleness, resume rules and cue fading with a fake clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "nudge/net/channel_model.hpp"
#include "nudge/net/link.hpp"
#include "nudge/net/mailbox.hpp"
#include "nudge/net/messages.hpp"

using namespace nudge::net;

namespace {
constexpr std::int64_t kMs = 1'000'000;
}

TEST(StreamReceiver, DropsDuplicatesAndReorderedSamples) {
  StreamReceiver r;
  Arrival a;
  EXPECT_EQ(r.on_sample(7, 1, 0, a), SampleVerdict::kNewSession);
  EXPECT_EQ(r.on_sample(7, 2, 1 * kMs, a), SampleVerdict::kAccepted);
  EXPECT_EQ(a.run, 2u);
  EXPECT_EQ(r.on_sample(7, 2, 1 * kMs, a), SampleVerdict::kDuplicate);
  EXPECT_EQ(r.on_sample(7, 4, 2 * kMs, a), SampleVerdict::kAccepted);
  EXPECT_EQ(a.run, 1u) << "a skipped number breaks the run";
  EXPECT_EQ(r.on_sample(7, 3, 2 * kMs, a), SampleVerdict::kReordered) << "3 arrived after 4";
  EXPECT_EQ(a.sequence, 4u) << "a dropped sample leaves the last accepted arrival untouched";
  EXPECT_EQ(r.stats().duplicates, 1u);
  EXPECT_EQ(r.stats().reordered, 1u);
  EXPECT_EQ(r.stats().lost, 1u);
  EXPECT_EQ(r.stats().accepted, 3u);
}

TEST(StreamReceiver, AnotherSessionIsRefusedEvenAfterTheFirstWentQuiet) {
  LinkParams p;
  p.stale_after_s = 0.008;
  StreamReceiver r(p);
  Arrival a;
  ASSERT_TRUE(accepted(r.on_sample(1, 10, 0, a)));
  EXPECT_EQ(r.on_sample(2, 1, 1 * kMs, a), SampleVerdict::kForeign);
  EXPECT_TRUE(accepted(r.on_sample(1, 11, 2 * kMs, a)));
  // A gap of a few ms (a stall) or even seconds: no take-over without an explicit request.
  EXPECT_EQ(r.on_sample(2, 1, 2 * kMs + 9 * kMs, a), SampleVerdict::kForeign);
  EXPECT_EQ(r.on_sample(2, 2, 5000 * kMs, a), SampleVerdict::kForeign);
  EXPECT_EQ(a.session, 1u) << "a refused sample leaves the last accepted arrival untouched";
  EXPECT_EQ(r.stats().foreign, 3u);
  EXPECT_EQ(r.stats().foreign_session, 2u);
  EXPECT_EQ(r.stats().sessions, 1u);
  EXPECT_EQ(r.stats().bound_session, 1u);
  // The first sender comes back after its gap: it is still the commander.
  EXPECT_TRUE(accepted(r.on_sample(1, 5000, 5001 * kMs, a)));
}

TEST(StreamReceiver, APauseBreaksTheRunEvenWithoutASequenceGap) {
  StreamReceiver r;  // stale after 8 ms
  Arrival a;
  for (int i = 1; i <= 5; ++i) r.on_sample(1, i, i * kMs, a);
  EXPECT_EQ(a.run, 5u);
  r.on_sample(1, 6, 5 * kMs + 20 * kMs, a);  // sender frozen for 20 ms, then continues
  EXPECT_EQ(a.run, 1u);
}

TEST(CommandGate, StartsOnlyAfterNConsecutiveSamplesAndStopsWhenStale) {
  LinkParams p;
  p.resume_samples = 10;
  p.stale_after_s = 0.008;
  StreamReceiver r(p);
  CommandGate g(p);
  Arrival a;
  bool have = false;
  std::int64_t t = 0;
  for (int i = 1; i <= 9; ++i, t += kMs) {
    have = accepted(r.on_sample(1, i, t, a)) || have;
    EXPECT_FALSE(g.update(have, a, t)) << "sample " << i;
  }
  r.on_sample(1, 10, t, a);
  EXPECT_TRUE(g.update(true, a, t));
  // Single losses (5 % link) do not stop it while the stream stays fresh.
  t += 2 * kMs;
  r.on_sample(1, 12, t, a);
  EXPECT_TRUE(g.update(true, a, t));
  // Silence: following until exactly the limit, stopped after it.
  const std::int64_t last = t;
  EXPECT_TRUE(g.update(true, a, last + 8 * kMs));
  EXPECT_FALSE(g.update(true, a, last + 8 * kMs + 1));
  EXPECT_EQ(g.stops(), 1u);
  // Back: one sample is not enough, N consecutive are.
  t = last + 50 * kMs;
  int resumed_at = -1;
  for (int i = 0; i < 12; ++i, t += kMs) {
    r.on_sample(1, 100 + i, t, a);
    if (g.update(true, a, t) && resumed_at < 0) resumed_at = i;
  }
  EXPECT_EQ(resumed_at, 9);
}

TEST(CommandGate, NeverFollowsWithoutAnySample) {
  CommandGate g;
  Arrival a;
  a.run = 1000;
  EXPECT_FALSE(g.update(false, a, 0));
}

TEST(CueFader, FadesOutWhenStaleAndBackInWhenContinuous) {
  LinkParams p;
  p.cue_fade_s = 0.05;
  p.resume_samples = 5;
  CueFader f(p, 1e-3);
  StreamReceiver r(p);
  Arrival a;
  std::int64_t t = 0;
  for (int i = 1; i <= 100; ++i, t += kMs) {
    r.on_sample(1, i, t, a);
    f.update(true, a, t);
  }
  EXPECT_DOUBLE_EQ(f.gain(), 1.0);
  // Link cut: within the staleness limit the gain stays; then it falls linearly to 0 in 50 ms.
  int zero_at = -1;
  for (int k = 1; k <= 100; ++k) {
    f.update(true, a, t + k * kMs);
    if (f.gain() == 0.0 && zero_at < 0) zero_at = k;
  }
  const int stale_ms = static_cast<int>(std::lround(p.stale_after_s * 1e3));
  EXPECT_GE(zero_at, stale_ms + 49);
  EXPECT_LE(zero_at, stale_ms + 51);
}

TEST(Mailbox, ReaderGetsTheNewestValueOnce) {
  Mailbox<int> m;
  int v = 0;
  EXPECT_FALSE(m.read(v));
  m.write(1);
  m.write(2);
  EXPECT_TRUE(m.read(v));
  EXPECT_EQ(v, 2);
  EXPECT_FALSE(m.read(v));
  m.write(3);
  EXPECT_TRUE(m.read(v));
  EXPECT_EQ(v, 3);
}

TEST(ChannelModel, LossRateDelayAndDeterminism) {
  ChannelModelParams p;
  p.delay_s = 0.020;
  p.loss = 0.05;
  p.seed = 42;
  ChannelModel<int> a(p), b(p);
  int got_a = 0, got_b = 0, late = 0;
  for (int i = 0; i < 20000; ++i) {
    const std::int64_t now = i * kMs;
    a.send(i, now);
    b.send(i, now);
    a.deliver(now, [&](int v) {
      ++got_a;
      if (now - v * kMs != 20 * kMs) ++late;
    });
    b.deliver(now, [&](int) { ++got_b; });
  }
  EXPECT_EQ(got_a, got_b) << "same seed, same losses";
  EXPECT_EQ(late, 0) << "every sample arrives exactly 20 ms after it was sent";
  const double loss = static_cast<double>(a.lost()) / a.sent();
  EXPECT_NEAR(loss, 0.05, 0.006);  // binomial SD at n = 20000: 0.0015
}

TEST(ChannelModel, JitterReordersAndReceiverDropsTheOldOnes) {
  ChannelModelParams p;
  p.delay_s = 0.010;
  p.jitter_s = 0.005;
  ChannelModel<std::uint64_t> c(p);
  StreamReceiver r;
  Arrival a;
  std::uint64_t last = 0;
  bool monotone = true;
  for (std::uint64_t i = 1; i <= 5000; ++i) {
    const std::int64_t now = static_cast<std::int64_t>(i) * kMs;
    c.send(i, now);
    c.deliver(now, [&](std::uint64_t s) {
      if (accepted(r.on_sample(9, s, now, a))) {
        monotone = monotone && s > last;
        last = s;
      }
    });
  }
  EXPECT_GT(r.stats().reordered, 100u) << "a 5 ms jitter at 1 kHz reorders samples";
  EXPECT_TRUE(monotone) << "accepted sequence numbers strictly increase";
}

TEST(InvalidReason, NonFiniteOrOutOfRangeMessagesAreRejectedWithAReason) {
  CommandMsg c;
  c.sequence = 1;
  EXPECT_EQ(invalid_reason(c), nullptr);
  CommandMsg bad = c;
  bad.master.xd[2] = std::nan("");
  ASSERT_NE(invalid_reason(bad), nullptr);
  EXPECT_STREQ(invalid_reason(bad), "non-finite handle velocity");
  bad = c;
  bad.energy_in_J[0] = -1.0;  // a negative "energy in" would fake a passivity budget
  EXPECT_NE(invalid_reason(bad), nullptr);
  bad = c;
  bad.sequence = 0;
  EXPECT_NE(invalid_reason(bad), nullptr);

  StateMsg s;
  s.sequence = 3;
  EXPECT_EQ(invalid_reason(s), nullptr);
  StateMsg sb = s;
  sb.base_T_object.linear()(0, 0) = INFINITY;
  EXPECT_NE(invalid_reason(sb), nullptr);
  sb = s;
  sb.cost = INFINITY;
  EXPECT_NE(invalid_reason(sb), nullptr);
  sb = s;
  sb.cue_dof = 7;
  EXPECT_NE(invalid_reason(sb), nullptr);
}

// ---------------------------------------------------------------------------- one commander

namespace {
SampleMeta from(std::uint64_t session, std::uint64_t seq, std::uint64_t source = 0, Handover h = Handover::kNone) {
  return SampleMeta{session, seq, source, h};
}
}  // namespace

// Issue 17's hijack: a peer copies the master's session (it read the commands) and sends with
// the sequence number jumped by 10^9. It comes through another DDS writer, so it is foreign;
// even from the same writer the jump is impossible. Either way the real master continues.
TEST(StreamReceiver, SessionCopyWithASequenceJumpIsRefusedAndTheRealMasterContinues) {
  StreamReceiver r;
  Arrival a;
  const std::uint64_t master_writer = 0xAAAA, rogue_writer = 0xBBBB;
  std::int64_t t = 0;
  for (std::uint64_t k = 1; k <= 50; ++k, t += kMs) ASSERT_TRUE(accepted(r.on_sample(from(7, k, master_writer), t, a)));
  EXPECT_EQ(r.on_sample(from(7, 50 + 1000000000ull, rogue_writer), t, a), SampleVerdict::kForeign);
  EXPECT_EQ(r.on_sample(from(7, 50 + 1000000000ull, master_writer), t, a), SampleVerdict::kJump);
  EXPECT_EQ(r.stats().jumps, 1u);
  EXPECT_EQ(r.stats().foreign, 1u);
  EXPECT_EQ(a.sequence, 50u);
  // The real master is not locked out ("reordered" before the fix): its next sample is taken.
  EXPECT_EQ(r.on_sample(from(7, 51, master_writer), t + kMs, a), SampleVerdict::kAccepted);
  EXPECT_EQ(a.sequence, 51u);
  EXPECT_EQ(a.run, 51u) << "the refused samples do not break the run";
  const std::uint32_t alarms = link_alarms(r.stats(), t + kMs, LinkParams{});
  EXPECT_TRUE(alarms & kAlarmForeignSender);
  EXPECT_TRUE(alarms & kAlarmSequenceJump);
  EXPECT_EQ(link_alarms(r.stats(), t + 2000 * kMs, LinkParams{}), 0u) << "alarm bits clear after alarm_hold_s";
}

// A sender that was silent (a cut link) has counted on meanwhile: its jump is within what
// its tick rate allows over the elapsed time, so it is taken.
TEST(StreamReceiver, AfterAGapTheSequenceMayAdvanceByTheElapsedTime) {
  LinkParams p;
  StreamReceiver r(p);
  Arrival a;
  ASSERT_TRUE(accepted(r.on_sample(from(3, 100), 0, a)));
  // 2 s later, 2000 ticks on: accepted (a gap, the run restarts).
  EXPECT_EQ(r.on_sample(from(3, 2100), 2000 * kMs, a), SampleVerdict::kAccepted);
  EXPECT_EQ(a.run, 1u);
  // The window: max_sequence_jump plus twice the elapsed ticks, no more.
  const std::uint64_t window = p.max_sequence_jump;
  EXPECT_EQ(r.on_sample(from(3, 2100 + window + 2 * 10 + 1), 2010 * kMs, a), SampleVerdict::kJump);
  EXPECT_EQ(r.on_sample(from(3, 2100 + window + 2 * 10), 2010 * kMs, a), SampleVerdict::kAccepted);
}

// A receiver stall (its listener thread descheduled, its socket buffer full): the samples of
// the first 64 ms of a 300 ms stall wait in the buffer, the rest are dropped; when the
// thread runs again it takes the backlog within a millisecond, then the live samples, far
// ahead of the backlog though not of the stream. They are taken (netns_outsiders saw such
// false jumps of a real master under load), and a jump beyond the stream still is not.
TEST(StreamReceiver, AfterAReceiverStallTheLiveSamplesBehindABacklogAreTaken) {
  LinkParams p;
  StreamReceiver r(p);
  Arrival a;
  std::uint64_t seq = 0;
  for (int k = 0; k < 500; ++k) ASSERT_TRUE(accepted(r.on_sample(from(3, ++seq), k * kMs, a)));  // seq 500 at 499 ms
  const std::int64_t resume = 800 * kMs;  // the stall: 500 ms .. 800 ms
  for (int k = 0; k < 64; ++k)  // the backlog: samples of 500..563 ms, all taken at 800 ms
    ASSERT_TRUE(accepted(r.on_sample(from(3, ++seq), resume + k * 10000, a))) << "backlog sample " << seq;
  // The live sample of 800 ms: 237 ahead of the backlog's last, taken within 1 ms of it.
  EXPECT_EQ(r.on_sample(from(3, 801), resume + kMs, a), SampleVerdict::kAccepted);
  EXPECT_EQ(r.stats().jumps, 0u);
  for (std::uint64_t q = 802; q < 900; ++q) ASSERT_TRUE(accepted(r.on_sample(from(3, q), resume + (q - 800) * kMs, a)));
  // Still refused: 10^9 ahead, and 10^4 ahead (more than the stream has run since any sample).
  const std::int64_t t = resume + 100 * kMs;
  EXPECT_EQ(r.on_sample(from(3, 1000000000ull), t, a), SampleVerdict::kJump);
  EXPECT_EQ(r.on_sample(from(3, 900 + 10000), t, a), SampleVerdict::kJump);
  EXPECT_EQ(r.stats().jumps, 2u);
  EXPECT_EQ(r.on_sample(from(3, 900), t, a), SampleVerdict::kAccepted) << "the real sender continues";
}

TEST(StreamReceiver, ReleaseFreesTheLinkForTheNextMasterAndStopsTheGate) {
  LinkParams p;
  p.resume_samples = 5;
  StreamReceiver r(p);
  CommandGate g(p);
  Arrival a;
  std::int64_t t = 0;
  for (std::uint64_t k = 1; k <= 10; ++k, t += kMs) {
    r.on_sample(from(1, k), t, a);
    g.update(true, a, t);
  }
  ASSERT_TRUE(g.following());
  EXPECT_EQ(r.on_sample(from(2, 1), t, a), SampleVerdict::kForeign) << "B waits while A commands";
  EXPECT_EQ(r.on_sample(from(1, 11, 0, Handover::kRelease), t, a), SampleVerdict::kReleased);
  EXPECT_TRUE(a.released);
  EXPECT_FALSE(g.update(true, a, t)) << "a release stops the slave at once, not after the staleness limit";
  EXPECT_EQ(g.stops(), 1u);
  EXPECT_FALSE(r.bound());
  // A's remaining release samples bind nothing; B binds, and needs N consecutive samples.
  EXPECT_EQ(r.on_sample(from(1, 12, 0, Handover::kRelease), t + kMs, a), SampleVerdict::kIgnored);
  int resumed_at = -1;
  for (std::uint64_t k = 2; k <= 10; ++k) {
    t += kMs;
    const SampleVerdict v = r.on_sample(from(2, k), t, a);
    EXPECT_EQ(v, k == 2 ? SampleVerdict::kNewSession : SampleVerdict::kAccepted);
    if (g.update(true, a, t) && resumed_at < 0) resumed_at = static_cast<int>(k);
  }
  EXPECT_EQ(resumed_at, 6);
  EXPECT_EQ(r.stats().releases, 1u);
  EXPECT_EQ(r.stats().sessions, 2u);
  EXPECT_EQ(r.on_sample(from(1, 13), t, a), SampleVerdict::kForeign) << "now A is the other sender";
}

TEST(StreamReceiver, TakeOverOnlyWhenAskedAndOnlyAfterTheBoundSenderWasQuiet) {
  LinkParams p;  // handover_quiet_s = 0.5
  StreamReceiver r(p);
  Arrival a;
  std::int64_t t = 0;
  for (std::uint64_t k = 1; k <= 10; ++k, t += kMs) r.on_sample(from(1, k), t, a);
  const std::int64_t last = t - kMs;
  // B asks while A is live, and after a stall far longer than the staleness limit.
  EXPECT_EQ(r.on_sample(from(2, 1, 0, Handover::kTakeOver), t, a), SampleVerdict::kForeign);
  EXPECT_EQ(r.on_sample(from(2, 2, 0, Handover::kTakeOver), last + 100 * kMs, a), SampleVerdict::kForeign);
  EXPECT_EQ(r.on_sample(from(2, 3, 0, Handover::kTakeOver), last + 499 * kMs, a), SampleVerdict::kForeign);
  // Without asking, never.
  EXPECT_EQ(r.on_sample(from(2, 4), last + 600 * kMs, a), SampleVerdict::kForeign);
  // Asked, and A silent for 0.5 s: taken over.
  EXPECT_EQ(r.on_sample(from(2, 5, 0, Handover::kTakeOver), last + 500 * kMs, a), SampleVerdict::kTakenOver);
  EXPECT_EQ(a.session, 2u);
  EXPECT_EQ(a.run, 1u);
  EXPECT_EQ(r.stats().takeovers, 1u);
  EXPECT_TRUE(link_alarms(r.stats(), last + 600 * kMs, p) & kAlarmTakenOver);
  // A comes back: now A is the foreign one.
  EXPECT_EQ(r.on_sample(from(1, 600), last + 600 * kMs, a), SampleVerdict::kForeign);
}

// Property test of the session and sequence logic: random streams from four senders (two
// sessions sharing a writer, a copied session through another writer), random sequence
// steps from -3 to 10^9, random arrival gaps, random release and take-over requests. Each
// verdict is checked against the rules stated in link.hpp, from the receiver's own history.
TEST(StreamReceiverProperty, OneSenderAtATimeAndOnlyPossibleSequenceSteps) {
  struct Sender {
    std::uint64_t session, source, seq;
  };
  std::uint64_t total = 0, accepted_n = 0, handovers = 0, jumps_refused = 0;
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    std::mt19937_64 rng(seed);
    LinkParams p;
    p.handover_quiet_s = 0.05;
    StreamReceiver r(p);
    Sender senders[4] = {{1, 10, 0}, {2, 10, 0}, {1, 20, 0}, {3, 30, 0}};  // #2 copies #0's session
    bool bound = false;
    std::uint64_t b_session = 0, b_source = 0, b_seq = 0, anchor_seq = 0;
    std::int64_t b_arrival = 0, anchor_t = 0, t = 0;
    // link.hpp's bound: possible from the last accepted sample or from the anchor.
    const auto ticks = [](std::int64_t ns) { return ns > 0 ? static_cast<std::uint64_t>(ns / 1000000) : 0u; };
    const auto possible = [&](std::uint64_t seq) {
      const auto from = [&](std::uint64_t ref, std::int64_t ref_t) {
        return seq - ref <= p.max_sequence_jump || seq - ref - p.max_sequence_jump <= 2 * ticks(t - ref_t);
      };
      return from(b_seq, b_arrival) || from(anchor_seq, anchor_t);
    };
    for (int e = 0; e < 4000; ++e) {
      const int i = static_cast<int>(rng() % 4);
      const std::uint64_t kind = rng() % 100;
      std::int64_t step = static_cast<std::int64_t>(rng() % 4);
      if (kind < 3) step = -static_cast<std::int64_t>(rng() % 3);
      if (kind >= 97) step = 1000000000;
      senders[i].seq = static_cast<std::uint64_t>(std::max<std::int64_t>(1, static_cast<std::int64_t>(senders[i].seq) + step));
      const Handover h = kind % 37 == 0 ? Handover::kRelease : (kind % 11 == 0 ? Handover::kTakeOver : Handover::kNone);
      t += static_cast<std::int64_t>(rng() % 3000) * 1000;  // 0..3 ms
      if (rng() % 200 == 0) t += 80 * kMs;                  // now and then a long silence
      const SampleMeta m{senders[i].session, senders[i].seq, senders[i].source, h};
      Arrival a;
      const SampleVerdict v = r.on_sample(m, t, a);
      ++total;
      const bool same = bound && m.session == b_session && m.source == b_source;
      switch (v) {
        case SampleVerdict::kNewSession:
          ASSERT_FALSE(bound) << "bound on a link that was not free";
          ASSERT_NE(h, Handover::kRelease);
          break;
        case SampleVerdict::kTakenOver:
          ASSERT_TRUE(bound && !same && h == Handover::kTakeOver) << "take-over without a request";
          ASSERT_GE(t - b_arrival, static_cast<std::int64_t>(p.handover_quiet_s * 1e9)) << "take-over of a live sender";
          ++handovers;
          break;
        case SampleVerdict::kAccepted:
        case SampleVerdict::kReleased: {
          ASSERT_TRUE(same) << "accepted a sample of another sender";
          ASSERT_GT(m.sequence, b_seq);
          ASSERT_TRUE(possible(m.sequence)) << "accepted an impossible jump";
          ASSERT_LE(m.sequence - b_seq, p.max_sequence_jump + 2 * ticks(t - b_arrival) + 2 * 1000 + 2)
              << "never looser than the 1 s anchor horizon allows";
          ASSERT_EQ(v == SampleVerdict::kReleased, h == Handover::kRelease);
          break;
        }
        case SampleVerdict::kForeign:
          ASSERT_TRUE(bound && !same);
          ASSERT_FALSE(h == Handover::kTakeOver && t - b_arrival >= static_cast<std::int64_t>(p.handover_quiet_s * 1e9))
              << "a due take-over was refused";
          break;
        case SampleVerdict::kJump:
          ASSERT_TRUE(same && m.sequence > b_seq);
          ASSERT_FALSE(possible(m.sequence)) << "refused a possible step";
          ++jumps_refused;
          break;
        case SampleVerdict::kDuplicate: ASSERT_TRUE(same && m.sequence == b_seq); break;
        case SampleVerdict::kReordered: ASSERT_TRUE(same && m.sequence < b_seq); break;
        case SampleVerdict::kIgnored: ASSERT_TRUE(!bound && h == Handover::kRelease); break;
      }
      if (accepted(v)) {
        ++accepted_n;
        ASSERT_EQ(a.session, m.session);
        ASSERT_EQ(a.sequence, m.sequence);
        ASSERT_EQ(a.arrival_ns, t);
        bound = v != SampleVerdict::kReleased;
        const bool rebind = v == SampleVerdict::kNewSession || v == SampleVerdict::kTakenOver;
        if (rebind || t - anchor_t > 1000000000 || m.sequence - anchor_seq > ticks(t - anchor_t)) {
          anchor_seq = m.sequence;
          anchor_t = t;
        }
        b_session = m.session;
        b_source = m.source;
        b_seq = m.sequence;
        b_arrival = t;
      }
      ASSERT_EQ(r.bound(), bound);
    }
    const StreamStats& s = r.stats();
    ASSERT_EQ(s.accepted + s.duplicates + s.reordered + s.foreign + s.jumps + s.ignored, 4000u) << "every sample counted once";
  }
  // The generator reaches every branch (otherwise the test proves little).
  EXPECT_GT(accepted_n, total / 10);
  EXPECT_GT(handovers, 10u);
  EXPECT_GT(jumps_refused, 100u);
}

TEST(CommandGate, NeverStartsOnAReleasedCommand) {
  LinkParams p;
  p.resume_samples = 1;
  CommandGate g(p);
  Arrival a;
  a.run = 100;
  a.session = 1;
  a.released = true;
  EXPECT_FALSE(g.update(true, a, 0));
}
