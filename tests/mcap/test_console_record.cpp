// `nudge console --record` end to end, without a page connected (the server drains the
// loop's log itself, ConsoleSession::service): every tick offered, the file read back by the
// independent reader (tests/mcap/reader: @mcap/core with every CRC, Foxglove's ROS 2 decoder),
// the ticks of the guidance counter from 0 to the last written. Across restarts of the loop
// the numbering is ConsoleLogTap.* (tests/console). Timing-independent: the counts are the
// program's own, checked against each other and the file.
#include <gtest/gtest.h>

#include <string>

#include "mcap_cli_util.hpp"
#include "mcap_test_util.hpp"

namespace {
namespace fs = std::filesystem;
}

TEST(ConsoleRecord, EveryTickWithoutAPageReadBackByAnIndependentReader) {
  if (!mcap_test::have_reader()) GTEST_SKIP() << "needs node and `npm ci` in tests/mcap/reader (scripts/setup.sh)";
  const auto dir = mcap_test::scratch_dir("console_record");
  const fs::path file = dir / "console.mcap";
  const auto r = mcap_cli::run_nudge("console --no-token --port 0 --duration 2 --record '" + file.string() + "'", dir);
  if (r.err.find("not available in this build") != std::string::npos) GTEST_SKIP() << "no console in this build";
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  // "recording: FILE (zstd): N records written, D dropped, M missing ticks, K messages, B bytes"
  const std::string key = "recording: " + file.string() + " (zstd): ";
  const auto at = r.out.find(key);
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::uint64_t written = std::stoull(r.out.substr(at + key.size()));
  const auto d_at = r.out.find(" records written, ", at);
  const std::uint64_t dropped = std::stoull(r.out.substr(d_at + 18));
  EXPECT_GT(written, 200u);  // 2 s at 1 kHz on however loaded a machine
  EXPECT_NE(r.out.find("loop ticks " + std::to_string(written + dropped) + ","), std::string::npos)
      << "every tick of the loop offered to the recorder: " << r.out;
  if (dropped == 0) {
    EXPECT_NE(r.out.find(" 0 missing ticks"), std::string::npos) << r.out;
  }
  const auto m = mcap_test::read_with_mcap_core(file, "--decode 1 --pick 0," + std::to_string(written - 1));
  EXPECT_EQ(m["statistics"]["messageCount"].get<std::uint64_t>(), written * 9);  // the nine ROS 2 channels
  EXPECT_EQ(m["cdr"]["/joint_states"]["decoded"], written);
  EXPECT_EQ(m["cdr"]["/nudge/guidance"]["reencoded_differs"], 0);
  const auto& g = m["decoded"]["/nudge/guidance"];
  ASSERT_EQ(g.size(), 2u);
  const auto tick = mcap_cli::guidance_index("tick");
  EXPECT_EQ(g[0]["msg"]["data"][tick], 0.0);
  if (dropped == 0) {
    EXPECT_EQ(g[1]["msg"]["data"][tick].get<double>(), static_cast<double>(written - 1));
  }
  fs::remove_all(dir);
}
