// A latched slave stall in the console: the loop stops and stays stopped until the operator
// acknowledges from the page ("acknowledge"), which the loop refuses while the slave is still
// silent. The session's loop runs on its own thread in real time.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "nudge/console/session.hpp"
#include "nudge/sim/kinematic_slave.hpp"
#include "support/fakes.hpp"

using namespace nudge;
using nlohmann::json;

namespace {

// Polls the session's state (as the server does) until `pred` holds or `timeout_s` passes.
template <typename Pred>
json wait_for(console::ConsoleSession& s, Pred pred, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  json j;
  while (std::chrono::steady_clock::now() < end) {
    j = json::parse(s.make_state());
    if (pred(j)) return j;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return j;
}

}  // namespace

TEST(ConsoleAcknowledge, LatchedStallNeedsTheOperatorAndALiveSlave) {
  console::SessionOptions so;
  so.input = console::InputKind::kBrowser;
  so.condition = "T+VV";
  // The kinematic slave, frozen on demand (its state no longer advances, clock included: a
  // slave whose controller hangs). The session owns it; the test keeps a pointer.
  auto slave = std::make_unique<test::StallableSlave>(so.scene);
  test::StallableSlave* const stallable = slave.get();
  console::ConsoleSession session(so, std::move(slave));

  EXPECT_EQ(session.handle(console::AcknowledgeMsg{}), "nothing to acknowledge: the loop is not latched");
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the loop ticks (no input yet)

  stallable->stall = test::StallableSlave::kFrozen;
  json st = wait_for(session, [](const json& j) { return j["mode"] == "slave_stall"; }, 5.0);
  ASSERT_EQ(st["mode"], "slave_stall") << st.dump();
  EXPECT_EQ(st["stall"], "heartbeat");

  // Still silent: the acknowledgement is taken but refused; the stop holds.
  EXPECT_EQ(session.handle(console::AcknowledgeMsg{}), "");
  // (the loop takes the acknowledgement on one of its next ticks)
  const auto refused_by = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (std::chrono::steady_clock::now() < refused_by) {
    session.make_state();  // reads the loop's newest snapshot
    if (session.last_snapshot().counters.acks_refused >= 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_GE(session.last_snapshot().counters.acks_refused, 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(json::parse(session.make_state())["mode"], "slave_stall");

  // Alive again: nothing moves by itself until the operator acknowledges.
  stallable->stall = test::StallableSlave::kNone;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(json::parse(session.make_state())["mode"], "slave_stall");
  EXPECT_EQ(session.handle(console::AcknowledgeMsg{}), "");
  // The loop refuses an acknowledgement whose tick finds the heartbeat stale; on a loaded
  // machine a late tick can do that although the slave is alive, and the operator presses
  // again: so does the test, within a bound.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  for (;;) {
    st = wait_for(session, [](const json& j) { return j["mode"] != "slave_stall"; }, 0.3);
    if (st["mode"] != "slave_stall" || std::chrono::steady_clock::now() > end) break;
    if (session.handle(console::AcknowledgeMsg{}) != "") break;
  }
  EXPECT_NE(st["mode"], "slave_stall") << st.dump();
  EXPECT_GE(session.last_snapshot().counters.acks_accepted, 1u);
}
