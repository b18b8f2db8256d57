// Sequence filtering, staleness, resume rules and cue fading with a fake clock.
#include <gtest/gtest.h>

#include <cmath>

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

TEST(StreamReceiver, AnotherSessionCannotTakeOverALiveStream) {
  LinkParams p;
  p.stale_after_s = 0.008;
  StreamReceiver r(p);
  Arrival a;
  ASSERT_TRUE(accepted(r.on_sample(1, 10, 0, a)));
  EXPECT_EQ(r.on_sample(2, 1, 1 * kMs, a), SampleVerdict::kForeign);
  EXPECT_TRUE(accepted(r.on_sample(1, 11, 2 * kMs, a)));
  // After the first sender has been silent longer than the staleness limit, a restarted
  // sender (new session, sequence from 1) is adopted.
  EXPECT_EQ(r.on_sample(2, 1, 2 * kMs + 9 * kMs, a), SampleVerdict::kNewSession);
  EXPECT_EQ(a.session, 2u);
  EXPECT_EQ(a.run, 1u);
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
