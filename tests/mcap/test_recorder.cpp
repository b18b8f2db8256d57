// The off-real-time-thread recorder: the producer pushes TickRecords (fake clock, 1 kHz
// steps), the recorder thread (real) encodes and writes MCAP; @mcap/core reads the files.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <chrono>
#include <csignal>
#include <thread>

#include "mcap_test_util.hpp"
#include "nudge/mcap/recorder.hpp"

using namespace nudge::mcap;

namespace {

// Waits (bounded) for cond; false on timeout.
template <typename F>
bool wait_for(F&& cond, std::chrono::seconds limit = std::chrono::seconds(20)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!cond()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::yield();
  }
  return true;
}

// Pushes records [first, first+n) as fast as the ring drains: a push is attempted only when
// the ring has room, so a refused push would be a real drop.
void push_all(Recorder& rec, std::uint64_t first, std::uint64_t n, std::size_t capacity) {
  for (std::uint64_t i = first; i < first + n; ++i) {
    // pushed - written >= pushed - popped: room is certain when this is below capacity.
    ASSERT_TRUE(wait_for([&] { return i - rec.written() < capacity; })) << i;
    ASSERT_TRUE(rec.push(mcap_test::make_record(i))) << i;
  }
}

}  // namespace

// 60 s at 1 kHz of simulated time (60000 records; the consumer thread is real): every tick
// is in the file once, in order, 1 ms apart, on both channels; nothing is dropped; the
// summary lets a reader seek to 10..20 s.
TEST(McapRecorder, SixtySecondsAtOneKilohertzHaveNoGapAndNoDrop) {
  if (!mcap_test::have_reader()) GTEST_SKIP() << "needs node and `npm ci` in tests/mcap/reader (scripts/setup.sh)";
  const auto dir = mcap_test::scratch_dir("sixty");
  const auto file = dir / "sixty.mcap";
  RecorderOptions o;
  o.ring_capacity = 4096;
  o.writer.compression = Compression::kZstd;
  auto q = mcap_test::json_tick_channel("/nudge/tick");
  auto h = mcap_test::json_tick_channel("/nudge/cost");
  constexpr std::uint64_t kN = 60000;
  Recorder rec(file, {q, h}, o);
  push_all(rec, 0, kN, 4096);
  const RecorderReport r = rec.close();
  EXPECT_EQ(r.pushed, kN);
  EXPECT_EQ(r.dropped, 0u);
  EXPECT_EQ(r.written, kN);
  EXPECT_EQ(r.tick_gaps, 0u);
  EXPECT_EQ(r.writer.message_count, 2 * kN);

  // t_ns = 1 s + tick ms: 10 s..20 s of the recording is [11e9, 21e9].
  const auto j = mcap_test::read_with_mcap_core(file, "11000000000 21000000000");
  for (const char* topic : {"/nudge/tick", "/nudge/cost"}) {
    const auto& t = j["topics"][topic];
    EXPECT_EQ(t["count"], kN) << topic;
    EXPECT_EQ(t["ticks_consecutive"], true) << topic;
    EXPECT_EQ(t["first_tick"], 0) << topic;
    EXPECT_EQ(t["last_tick"], kN - 1) << topic;
    EXPECT_EQ(t["max_step_ns"], "1000000") << topic;  // no gap
    EXPECT_EQ(t["first_ns"], "1000000000") << topic;
    EXPECT_EQ(t["last_ns"], "60999000000") << topic;
    EXPECT_EQ(t["sequence_ok"], true) << topic;
    EXPECT_EQ(j["seek"][topic]["count"], 10001) << topic;
    EXPECT_EQ(j["seek"][topic]["first_ns"], "11000000000") << topic;
  }
  EXPECT_EQ(j["statistics"]["messageCount"], 2 * kN);
  EXPECT_EQ(j["statistics"]["schemaCount"], 1);  // one schema shared by both channels
  EXPECT_EQ(j["compressions"][0], "zstd");
  std::filesystem::remove_all(dir);
}

TEST(McapRecorder, Lz4RecordingReadsBack) {
  if (!mcap_test::have_reader()) GTEST_SKIP() << "needs node and `npm ci` in tests/mcap/reader (scripts/setup.sh)";
  const auto dir = mcap_test::scratch_dir("lz4");
  RecorderOptions o;
  o.ring_capacity = 1024;
  o.writer.compression = Compression::kLz4;
  o.writer.chunk_size_bytes = 64 * 1024;
  o.time_offset_ns = 1'700'000'000'000'000'000;  // steady -> epoch
  Recorder rec(dir / "l.mcap", {mcap_test::json_tick_channel("/t")}, o);
  push_all(rec, 0, 5000, 1024);
  const auto r = rec.close();
  EXPECT_EQ(r.dropped, 0u);
  const auto j = mcap_test::read_with_mcap_core(dir / "l.mcap");
  EXPECT_EQ(j["topics"]["/t"]["count"], 5000);
  EXPECT_EQ(j["topics"]["/t"]["first_ns"], "1700000001000000000");
  EXPECT_EQ(j["compressions"][0], "lz4");
  EXPECT_GT(j["chunks"].get<int>(), 1);
  std::filesystem::remove_all(dir);
}

// A recorder thread that cannot keep up (its encoder is held): the ring fills, push()
// refuses and counts every record it cannot take, and close() reports them and the gap.
TEST(McapRecorder, DropsAreCountedAndReported) {
  const auto dir = mcap_test::scratch_dir("drops");
  std::atomic<bool> entered{false}, release{false};
  RecordChannel c = mcap_test::json_tick_channel("/t");
  auto inner = c.encode;
  c.encode = [&, inner](const TickRecord& r, std::vector<std::uint8_t>& out) {
    if (r.tick == 0) {
      entered = true;
      while (!release) std::this_thread::yield();
    }
    return inner(r, out);
  };
  RecorderOptions o;
  o.ring_capacity = 8;
  Recorder rec(dir / "d.mcap", {c}, o);
  struct Unblock {  // a failed ASSERT must not leave ~Recorder joining a blocked encoder
    std::atomic<bool>& flag;
    ~Unblock() { flag = true; }
  } unblock{release};
  ASSERT_TRUE(rec.push(mcap_test::make_record(0)));
  ASSERT_TRUE(wait_for([&] { return entered.load(); }));  // record 0 is out of the ring
  for (std::uint64_t i = 1; i <= 8; ++i) EXPECT_TRUE(rec.push(mcap_test::make_record(i))) << i;
  for (std::uint64_t i = 9; i < 19; ++i) EXPECT_FALSE(rec.push(mcap_test::make_record(i))) << i;
  EXPECT_EQ(rec.dropped(), 10u);
  release = true;
  ASSERT_TRUE(wait_for([&] { return rec.written() == 9; }));
  EXPECT_TRUE(rec.push(mcap_test::make_record(19)));  // room again
  const auto r = rec.close();
  EXPECT_EQ(r.pushed, 10u);
  EXPECT_EQ(r.dropped, 10u);
  EXPECT_EQ(r.written, 10u);
  EXPECT_EQ(r.tick_gaps, 1u);
  EXPECT_EQ(r.missing_ticks, 10u);
  EXPECT_FALSE(rec.push(mcap_test::make_record(20)));  // closed: refused and counted
  EXPECT_EQ(rec.dropped(), 11u);
  if (mcap_test::have_reader()) {
    const auto j = mcap_test::read_with_mcap_core(dir / "d.mcap");
    EXPECT_EQ(j["topics"]["/t"]["count"], 10);
    EXPECT_EQ(j["topics"]["/t"]["ticks_consecutive"], false);
  }
  std::filesystem::remove_all(dir);
}

// The same slow recorder thread with push_waiting (a simulation's producer): the producer
// waits instead of dropping, so a ring of 8 takes 2000 records with no drop and no gap.
TEST(McapRecorder, PushWaitingAppliesBackPressureInsteadOfDropping) {
  const auto dir = mcap_test::scratch_dir("backpressure");
  RecordChannel c = mcap_test::json_tick_channel("/t");
  auto inner = c.encode;
  c.encode = [inner](const TickRecord& r, std::vector<std::uint8_t>& out) {
    if (r.tick % 100 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));  // slower than the producer
    return inner(r, out);
  };
  RecorderOptions o;
  o.ring_capacity = 8;
  Recorder rec(dir / "b.mcap", {c}, o);
  for (std::uint64_t i = 0; i < 2000; ++i)
    ASSERT_TRUE(rec.push_waiting(mcap_test::make_record(i))) << "record " << i << ", " << rec.written() << " written";
  const auto r = rec.close();
  EXPECT_EQ(r.pushed, 2000u);
  EXPECT_EQ(r.dropped, 0u);
  EXPECT_EQ(r.written, 2000u);
  EXPECT_EQ(r.missing_ticks, 0u);
  EXPECT_FALSE(rec.push_waiting(mcap_test::make_record(2000)));  // closed
  if (mcap_test::have_reader()) {
    const auto j = mcap_test::read_with_mcap_core(dir / "b.mcap");
    EXPECT_EQ(j["topics"]["/t"]["count"], 2000);
    EXPECT_EQ(j["topics"]["/t"]["ticks_consecutive"], true);
  }
  std::filesystem::remove_all(dir);
}

// A recorder that stops writing (a wedged encoder here) with the ring full: push_waiting
// gives up after max_stall instead of hanging its producer, and close() says why.
TEST(McapRecorder, PushWaitingGivesUpOnAStalledRecorder) {
  const auto dir = mcap_test::scratch_dir("stall");
  std::atomic<bool> entered{false}, release{false};
  RecordChannel c = mcap_test::json_tick_channel("/t");
  auto inner = c.encode;
  c.encode = [inner, &entered, &release](const TickRecord& r, std::vector<std::uint8_t>& out) {
    entered = true;
    while (!release.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return inner(r, out);
  };
  RecorderOptions o;
  o.ring_capacity = 2;
  Recorder rec(dir / "s.mcap", {c}, o);
  struct Unblock {  // a failed ASSERT must not leave ~Recorder joining a blocked encoder
    std::atomic<bool>& flag;
    ~Unblock() { flag = true; }
  } unblock{release};
  // The encoder holds record 0; records 1 and 2 fill the ring; record 3 waits, then gives up.
  ASSERT_TRUE(rec.push(mcap_test::make_record(0)));
  ASSERT_TRUE(wait_for([&] { return entered.load(); }));
  ASSERT_TRUE(rec.push_waiting(mcap_test::make_record(1), std::chrono::milliseconds(50)));
  ASSERT_TRUE(rec.push_waiting(mcap_test::make_record(2), std::chrono::milliseconds(50)));
  EXPECT_FALSE(rec.push_waiting(mcap_test::make_record(3), std::chrono::milliseconds(50)));
  EXPECT_TRUE(rec.failed());
  EXPECT_FALSE(rec.push_waiting(mcap_test::make_record(9), std::chrono::milliseconds(50)));  // stays failed
  release = true;
  try {
    rec.close();
    FAIL() << "a stalled recording closed without an error";
  } catch (const WriteError& e) {
    EXPECT_NE(std::string(e.what()).find("stalled"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("incomplete"), std::string::npos) << e.what();
  }
  EXPECT_EQ(rec.last_report().written, 3u);  // what was accepted is still written
  std::filesystem::remove_all(dir);
}

TEST(McapRecorder, SetupErrorsThrow) {
  const auto dir = mcap_test::scratch_dir("rsetup");
  EXPECT_THROW(Recorder(dir / "a.mcap", {}), std::invalid_argument);
  RecordChannel c = mcap_test::json_tick_channel("/t");
  c.encode = nullptr;
  EXPECT_THROW(Recorder(dir / "a.mcap", {c}), std::invalid_argument);
  EXPECT_THROW(Recorder("/nonexistent-nudge-dir/a.mcap", {mcap_test::json_tick_channel("/t")}), WriteError);
  std::filesystem::remove_all(dir);
}

// An encoder that throws, and a disk that fills: the recording fails loudly at close().
TEST(McapRecorder, FailuresMakeCloseThrowWithCounts) {
  const auto dir = mcap_test::scratch_dir("rfail");
  {
    RecordChannel c = mcap_test::json_tick_channel("/t");
    c.encode = [](const TickRecord& r, std::vector<std::uint8_t>& out) {
      if (r.tick == 5) throw std::runtime_error("encoder broke on tick 5");
      out.assign(2, '{');
      return true;
    };
    Recorder rec(dir / "e.mcap", {c});
    for (std::uint64_t i = 0; i < 10; ++i) ASSERT_TRUE(rec.push(mcap_test::make_record(i)));
    ASSERT_TRUE(wait_for([&] { return rec.failed(); }));
    try {
      rec.close();
      FAIL() << "no error";
    } catch (const WriteError& e) {
      EXPECT_NE(std::string(e.what()).find("encoder broke on tick 5"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("incomplete"), std::string::npos) << e.what();
    }
    EXPECT_EQ(rec.last_report().written, 5u);
  }
  {
    rlimit old{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
    auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit lim = old;
    lim.rlim_cur = 32 * 1024;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &lim), 0);
    RecorderOptions o;
    o.writer.compression = Compression::kNone;
    o.writer.chunk_size_bytes = 4096;
    Recorder rec(dir / "full.mcap", {mcap_test::json_tick_channel("/t")}, o);
    for (std::uint64_t i = 0; i < 2000; ++i) rec.push(mcap_test::make_record(i));
    EXPECT_THROW(rec.close(), WriteError);
    ::setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, old_handler);
  }
  std::filesystem::remove_all(dir);
}
