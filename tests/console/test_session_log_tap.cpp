// `nudge console --record`'s source: ConsoleSession::set_log_tap sees every tick of the
// loop's log, in order, numbered on across the loop's restarts (a robot reset, the study's
// condition changes), drained by service() without a page connected. The loop runs on its
// own thread in real time: the test waits for counts (bounded), never for a fixed time.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <thread>
#include <unistd.h>
#include <vector>

#include "nudge/console/session.hpp"
#include "nudge/sim/kinematic_slave.hpp"

using namespace nudge;

namespace {

struct Tapped {
  std::uint64_t tick, loop_tick;
  std::int64_t t_ns;
};

// Services the session (as the server does without a page) until the tap has n records.
bool serve_until(console::ConsoleSession& s, const std::vector<Tapped>& got, std::size_t n, double timeout_s = 20.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (got.size() < n) {
    if (std::chrono::steady_clock::now() > end) return false;
    s.service();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace

TEST(ConsoleLogTap, EveryTickInOrderNumberedOnAcrossTheLoopsRestarts) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("nudge_log_tap_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  console::SessionOptions so;
  so.input = console::InputKind::kBrowser;
  so.study_dir = dir;
  auto slave = std::make_unique<sim::KinematicSlave>(so.scene);
  console::ConsoleSession session(so, std::move(slave));
  std::vector<Tapped> got;
  got.reserve(1 << 16);
  session.set_log_tap([&](const runtime::LogRecord& r, std::uint64_t tick) { got.push_back({tick, r.tick, r.t_ns}); });

  ASSERT_TRUE(serve_until(session, got, 200));
  ASSERT_EQ(session.handle(console::ResetRobotMsg{}), "");  // restart_home: the loop's count restarts
  ASSERT_TRUE(serve_until(session, got, got.size() + 200));
  console::StudyBeginMsg begin;
  begin.subject = "s01";
  ASSERT_EQ(session.handle(begin), "");                     // rebuild: a new loop (the first condition)
  ASSERT_TRUE(serve_until(session, got, got.size() + 200));
  session.stop_loop();

  int restarts = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].tick, i) << "the tap's ticks run on, one per record, with no gap";
    if (i == 0) continue;
    if (got[i].loop_tick != got[i - 1].loop_tick + 1) {
      ++restarts;
      EXPECT_LT(got[i].loop_tick, got[i - 1].loop_tick) << "within a run the loop's own ticks are consecutive";
    }
    EXPECT_GE(got[i].t_ns, got[i - 1].t_ns) << "in time order";
  }
  EXPECT_GE(restarts, 2) << "the reset and the new loop of the study both restarted the loop's count";
  std::filesystem::remove_all(dir);
}
