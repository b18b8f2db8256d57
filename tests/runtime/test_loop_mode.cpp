// The loop's mode state machine on its own (runtime::next_mode): a pure function of one
// tick's inputs, so every transition is checked without a clock, a device or a slave.
#include <gtest/gtest.h>

#include "nudge/runtime/loop_mode.hpp"

using namespace nudge::runtime;

namespace {
constexpr nudge::hw::TimeNs kMs = 1'000'000;

ModeInput fresh_at(nudge::hw::TimeNs t, bool needs_neutral = false, bool neutral = false) {
  ModeInput in;
  in.now_ns = t;
  in.fresh = true;
  in.needs_neutral = needs_neutral;
  in.handle_neutral = neutral;
  return in;
}
}  // namespace

TEST(LoopMode, FreshInputRampsInThenRuns) {
  ModeState s;  // kWaitingForInput
  ModeTransition t = next_mode(s, fresh_at(10 * kMs), 0.5);
  EXPECT_EQ(t.next.mode, LoopMode::kResuming);  // VV: no neutral needed
  EXPECT_EQ(t.next.gain, 0.0);
  EXPECT_EQ(t.next.ramp_start_ns, 10 * kMs);
  EXPECT_FALSE(t.watchdog_trip);
  t = next_mode(t.next, fresh_at(260 * kMs), 0.5);  // 0.25 s into the 0.5 s ramp
  EXPECT_EQ(t.next.mode, LoopMode::kResuming);
  EXPECT_DOUBLE_EQ(t.next.gain, 0.5);
  t = next_mode(t.next, fresh_at(510 * kMs), 0.5);
  EXPECT_EQ(t.next.mode, LoopMode::kRunning);
  EXPECT_EQ(t.next.gain, 1.0);
  // Without a ramp the input is taken at once.
  t = next_mode(ModeState{}, fresh_at(0), 0.0);
  EXPECT_EQ(t.next.mode, LoopMode::kRunning);
  EXPECT_EQ(t.next.gain, 1.0);
}

TEST(LoopMode, PositionCouplingWaitsForANeutralHandle) {
  ModeTransition t = next_mode(ModeState{}, fresh_at(0, true, false), 0.5);
  EXPECT_EQ(t.next.mode, LoopMode::kWaitingForNeutral);
  EXPECT_EQ(t.next.gain, 0.0);
  t = next_mode(t.next, fresh_at(kMs, true, false), 0.5);
  EXPECT_EQ(t.next.mode, LoopMode::kWaitingForNeutral);
  t = next_mode(t.next, fresh_at(2 * kMs, true, true), 0.5);
  EXPECT_EQ(t.next.mode, LoopMode::kResuming);
}

TEST(LoopMode, StaleInputTripsTheWatchdogFromEveryEngagedOrWaitingMode) {
  for (LoopMode m : {LoopMode::kRunning, LoopMode::kResuming, LoopMode::kWaitingForNeutral}) {
    ModeState s;
    s.mode = m;
    s.gain = 1.0;
    ModeInput stale;
    stale.now_ns = kMs;
    const ModeTransition t = next_mode(s, stale, 0.5);
    EXPECT_EQ(t.next.mode, LoopMode::kWatchdogStop) << to_string(m);
    EXPECT_TRUE(t.watchdog_trip) << to_string(m);
    EXPECT_EQ(t.next.gain, 0.0);
  }
  // Not yet engaged, or paused: no trip counted (paused goes to the watchdog stop all the same).
  ModeState w;
  ModeInput stale;
  EXPECT_FALSE(next_mode(w, stale, 0.5).watchdog_trip);
  EXPECT_EQ(next_mode(w, stale, 0.5).next.mode, LoopMode::kWaitingForInput);
  ModeState p;
  p.mode = LoopMode::kPaused;
  EXPECT_EQ(next_mode(p, stale, 0.5).next.mode, LoopMode::kWatchdogStop);
  EXPECT_FALSE(next_mode(p, stale, 0.5).watchdog_trip);
}

TEST(LoopMode, PauseAndItsRelease) {
  ModeState s;
  s.mode = LoopMode::kRunning;
  s.gain = 1.0;
  ModeInput in = fresh_at(kMs);
  in.pause = true;
  ModeTransition t = next_mode(s, in, 0.5);
  EXPECT_EQ(t.next.mode, LoopMode::kPaused);
  EXPECT_EQ(t.next.gain, 0.0);
  t = next_mode(t.next, fresh_at(2 * kMs), 0.5);  // released: the resume rules apply
  EXPECT_EQ(t.next.mode, LoopMode::kResuming);
  EXPECT_EQ(t.next.gain, 0.0);
}

TEST(LoopMode, LatchedModesPassThroughUnchanged) {
  for (LoopMode m : {LoopMode::kFault, LoopMode::kSlaveStall}) {
    ModeState s;
    s.mode = m;
    for (bool fresh : {false, true}) {
      ModeInput in = fresh_at(kMs, true, true);
      in.fresh = fresh;
      const ModeTransition t = next_mode(s, in, 0.5);
      EXPECT_EQ(t.next.mode, m);
      EXPECT_FALSE(t.watchdog_trip);
      EXPECT_EQ(t.next.gain, 0.0);
    }
  }
}
