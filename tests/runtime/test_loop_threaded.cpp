// The real loop on its own thread for ~2 s with the simulated master: ticks happen, stats
// are sane, snapshots and logs flow. Bounds are generous (loaded shared machine): timing is
// measured by `nudge loop` and the benchmarks, not asserted here.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "nudge/devices/backends.hpp"
#include "support/fakes.hpp"

using namespace nudge;
using namespace nudge::runtime;

TEST(ControlLoopThreaded, RunsAboutOneKilohertzForTwoSeconds) {
  auto m = model::viper850();
  auto ctl = control::make_controller(m, control::default_control_settings(), control::parse_condition("S+PV"));
  test::IntegratorSlave slave;
  slave.reset(test::kHome, test::object_in_front(m, test::kHome));
  devices::SimMasterDevice dev;
  dev.configure({});
  dev.activate();
  LoopConfig cfg;
  cfg.log_capacity = 1 << 12;
  ControlLoop loop(ctl, slave, dev, cfg);
  loop.start();
  EXPECT_TRUE(loop.running());
  EXPECT_THROW(loop.start(), std::logic_error);

  std::uint64_t logged = 0, last_tick = 0;
  bool order_ok = true, first = true;
  LoopSnapshot snap;
  int snapshots = 0;
  const auto t_end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (std::chrono::steady_clock::now() < t_end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    loop.drain_log([&](const LogRecord& r) {
      if (!first && r.tick != last_tick + 1) order_ok = false;
      first = false;
      last_tick = r.tick;
      ++logged;
    });
    if (loop.snapshot(snap)) ++snapshots;
  }
  loop.stop();
  EXPECT_FALSE(loop.running());
  loop.drain_log([&](const LogRecord&) { ++logged; });

  const auto c = loop.counters();
  const auto rep = timing_report(loop);
  std::printf("ticks %llu  period: %s\n  lateness: %s\n  compute: %s\n  overruns %llu skipped %llu\n",
              static_cast<unsigned long long>(c.ticks), to_string(rep.period).c_str(),
              to_string(rep.lateness).c_str(), to_string(rep.compute).c_str(),
              static_cast<unsigned long long>(c.overruns), static_cast<unsigned long long>(c.skipped_periods));
  EXPECT_GT(c.ticks, 500u);   // nominal 2000
  EXPECT_LT(c.ticks, 2100u);  // never faster than the period
  EXPECT_EQ(c.ticks + c.skipped_periods >= 500u, true);
  EXPECT_EQ(rep.period.count, c.ticks - 1);
  EXPECT_GE(rep.period.median_us, 900.0);
  EXPECT_LT(rep.period.median_us, 5000.0);
  EXPECT_LT(rep.compute.median_us, 1000.0);
  EXPECT_EQ(logged + c.log_drops, c.ticks);
  EXPECT_TRUE(order_ok || c.log_drops > 0);
  EXPECT_GT(snapshots, 10);
  EXPECT_EQ(c.watchdog_trips, 0u);  // the simulated master is always fresh
  EXPECT_EQ(c.check_rejections, 0u);
  EXPECT_EQ(loop.mode(), LoopMode::kRunning);
}
