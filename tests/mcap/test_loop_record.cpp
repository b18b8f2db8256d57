// `nudge loop --record FILE.mcap` end to end: a few seconds of the real 1 kHz loop recorded
// to MCAP, read back by the independent reader (tests/mcap/reader: @mcap/core with every CRC,
// Foxglove's ROS 2 decoder on every message). Timing-independent: on a loaded machine ticks
// may be late or records dropped, so the test checks the accounting (every drained record
// written or counted as dropped; the file holds exactly the written ones) and asks for no
// missing tick only when nothing was dropped. A bad --record path fails before the loop runs.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <tuple>

#include "mcap_cli_util.hpp"
#include "mcap_test_util.hpp"
#include "nudge/mcap/ros2_channels.hpp"

namespace {

using mcap_cli::Result;
using mcap_cli::run_nudge;
using mcap_cli::guidance_index;

nlohmann::json load_json(const std::filesystem::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

constexpr int kTopics = 9;  // mcap::ros2_channels

}  // namespace

class LoopRecord : public ::testing::TestWithParam<std::pair<std::string, std::string>> {};

TEST_P(LoopRecord, EveryDrainedTickIsWrittenOrCountedAndReadsBack) {
  if (!mcap_test::have_reader()) GTEST_SKIP() << "needs node and `npm ci` in tests/mcap/reader (scripts/setup.sh)";
  const auto [compression, seconds] = GetParam();
  const auto dir = mcap_test::scratch_dir("loop_record_" + compression);
  const auto file = dir / "run.mcap", json = dir / "run.json";
  const Result r = run_nudge("loop --duration " + seconds + " --record '" + file.string() + "' --record-compression " +
                                 compression + " --json '" + json.string() + "'",
                             dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("recording: " + file.string() + " (" + compression + "): "), std::string::npos) << r.out;
  const auto j = load_json(json);
  const auto& rec = j["record"];
  const auto ticks = j["ticks"].get<std::uint64_t>(), log_drops = j["log_drops"].get<std::uint64_t>();
  const auto records = rec["records"].get<std::uint64_t>(), written = rec["written"].get<std::uint64_t>(),
             dropped = rec["dropped"].get<std::uint64_t>();
  EXPECT_EQ(rec["error"], "");
  EXPECT_EQ(rec["compression"], compression);
  EXPECT_EQ(records, j["log_records"].get<std::uint64_t>());
  EXPECT_EQ(ticks, records + log_drops);  // every tick drained from the log, or counted lost there
  EXPECT_EQ(written + dropped, records);
  EXPECT_EQ(rec["pushed"].get<std::uint64_t>(), written);
  EXPECT_GT(written, 100u);  // a 1 s run on however loaded a machine
  if (dropped == 0 && log_drops == 0) {
    EXPECT_EQ(rec["missing_ticks"], 0);
    EXPECT_EQ(written, ticks);
  }
  EXPECT_EQ(rec["messages"].get<std::uint64_t>(), written * kTopics);
  EXPECT_EQ(rec["bytes"].get<std::uint64_t>(), std::filesystem::file_size(file));
  EXPECT_NE(r.out.find(std::to_string(written) + " records written, " + std::to_string(dropped) + " dropped, " +
                       rec["missing_ticks"].dump() + " missing ticks"),
            std::string::npos)
      << r.out;

  const auto m = mcap_test::read_with_mcap_core(file, "--decode 2");  // throws on a bad CRC
  EXPECT_EQ(m["statistics"]["messageCount"].get<std::uint64_t>(), written * kTopics);
  EXPECT_EQ(m["indexedCount"].get<std::uint64_t>(), written * kTopics);
  EXPECT_EQ(m["compressions"], nlohmann::json::array({compression == "none" ? "" : compression}));
  ASSERT_EQ(m["cdr"].size(), static_cast<std::size_t>(kTopics));
  for (const auto& [topic, c] : m["cdr"].items()) {
    EXPECT_EQ(c["decoded"].get<std::uint64_t>(), written) << topic;
    EXPECT_EQ(c["reencoded_differs"], 0) << topic;
    EXPECT_EQ(m["topics"][topic]["sequence_ok"], true) << topic;
  }
  // The first tick: tick 0, the model's 6 joint names, stamps equal to the log times.
  const auto& js = m["decoded"]["/joint_states"][0];
  EXPECT_EQ(js["msg"]["name"].size(), 6u);
  EXPECT_EQ(js["msg"]["position"].size(), 6u);
  EXPECT_EQ(js["msg"]["velocity"].size(), 6u);
  const auto& st = js["msg"]["header"]["stamp"];
  EXPECT_EQ(std::to_string(st["sec"].get<std::int64_t>() * 1'000'000'000 + st["nanosec"].get<std::int64_t>()),
            js["log_ns"].get<std::string>());
  const auto& g = m["decoded"]["/nudge/guidance"][0]["msg"]["data"];
  ASSERT_EQ(g.size(), nudge::mcap::kGuidanceFields.size());
  EXPECT_EQ(g[guidance_index("tick")].get<double>(), 0.0);
  EXPECT_EQ(g[guidance_index("n_joints")].get<double>(), 6.0);
  // /tf: the loop knows both poses, so base -> tool and base -> object, equal to the pose topics.
  const auto& tf = m["decoded"]["/tf"][0];
  EXPECT_EQ(tf["log_ns"], js["log_ns"]);
  ASSERT_EQ(tf["msg"]["transforms"].size(), 2u) << tf.dump();
  for (const auto& [i, child, topic] : {std::tuple{0, "tool", "/nudge/tool/pose"}, std::tuple{1, "object", "/nudge/object/pose"}}) {
    const auto& t = tf["msg"]["transforms"][i];
    const auto& pose = m["decoded"][topic][0]["msg"];
    EXPECT_EQ(t["header"], pose["header"]) << child;
    EXPECT_EQ(t["header"]["frame_id"], "base");
    EXPECT_EQ(t["child_frame_id"], child);
    EXPECT_EQ(t["transform"]["translation"], pose["pose"]["position"]) << child;
    EXPECT_EQ(t["transform"]["rotation"], pose["pose"]["orientation"]) << child;
    EXPECT_TRUE(t["transform"]["rotation"]["w"].is_number()) << child;
  }
  // Epoch log times: after 2020 and within the run.
  EXPECT_GT(std::stoull(m["statistics"]["start_ns"].get<std::string>()), 1'577'836'800'000'000'000ull);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Compressions, LoopRecord,
                         ::testing::Values(std::pair<std::string, std::string>{"zstd", "3"},
                                           std::pair<std::string, std::string>{"lz4", "1"},
                                           std::pair<std::string, std::string>{"none", "1"}),
                         [](const auto& p) { return p.param.first; });

TEST(LoopRecordErrors, ABadPathFailsBeforeTheLoopStarts) {
  const auto dir = mcap_test::scratch_dir("loop_record_bad");
  std::ofstream(dir / "plain_file") << "x";
  for (const auto& [path, reason] : std::vector<std::pair<std::string, std::string>>{
           {(dir / "no_such_folder" / "run.mcap").string(), "No such file or directory"},
           {(dir / "plain_file" / "run.mcap").string(), "Not a directory"}}) {
    const Result r = run_nudge("loop --duration 30 --record '" + path + "'", dir);
    EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("nudge loop: error: --record " + path + ": cannot write the recording"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("period:"), std::string::npos) << "the loop ran: " << r.out;
    EXPECT_EQ(r.out.find("nudge loop: 30 s"), std::string::npos) << "the loop started: " << r.out;
  }
  const Result r =
      run_nudge("loop --duration 1 --record '" + (dir / "x.mcap").string() + "' --record-compression gzip", dir);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("--record-compression"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.mcap"));
  std::filesystem::remove_all(dir);
}
