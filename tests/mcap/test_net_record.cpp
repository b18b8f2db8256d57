// `nudge slave --record` and `nudge master --record` end to end: the two programs over
// loopback DDS for a couple of seconds, both recording; each file read back by the
// independent reader (tests/mcap/reader: @mcap/core with every CRC, Foxglove's ROS 2 decoder
// on every message). Timing-independent: on a loaded machine ticks may be late or records
// dropped, so the test checks the accounting (every tick offered, written or counted as
// dropped; the file holds exactly the written ones, every channel once per record), asks
// for no missing tick only when nothing was dropped, and compares the last recorded joints
// with the summaries' (exactly: the same doubles). A bad --record path fails before the
// network is set up.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "mcap_cli_util.hpp"
#include "mcap_test_util.hpp"
#include "nudge/mcap/node_fill.hpp"

namespace {

namespace fs = std::filesystem;
using mcap_cli::slurp;

constexpr std::size_t kTopics = 10;  // the nine ROS 2 channels and /nudge/cue_wrench

nlohmann::json load_json(const fs::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

int run_shell(const std::string& script) {
  const std::string cmd = "timeout -k 5 120 bash -c '" + script + "' < /dev/null > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The accounting of one side's recording, and the file read back; returns the reader's JSON.
nlohmann::json check_side(const std::string& side, const nlohmann::json& summary, const fs::path& file,
                          const std::string& err) {
  SCOPED_TRACE(side);
  const auto& rec = summary.at("recording");
  const auto ticks = summary.at("ticks").get<std::uint64_t>();
  const auto records = rec["records"].get<std::uint64_t>(), written = rec["written"].get<std::uint64_t>(),
             dropped = rec["dropped"].get<std::uint64_t>();
  EXPECT_EQ(rec["error"], "");
  EXPECT_EQ(rec["path"], file.string());
  EXPECT_EQ(records, ticks);  // every tick offered to the recorder
  EXPECT_EQ(written + dropped, records);
  EXPECT_EQ(rec["pushed"].get<std::uint64_t>(), written);
  EXPECT_GT(written, 200u);  // a couple of seconds on however loaded a machine
  if (dropped == 0) {
    EXPECT_EQ(rec["missing_ticks"], 0);
    EXPECT_EQ(rec["tick_gaps"], 0);
  }
  EXPECT_EQ(rec["messages"].get<std::uint64_t>(), written * kTopics);
  EXPECT_EQ(rec["bytes"].get<std::uint64_t>(), fs::file_size(file));
  EXPECT_NE(err.find("recording: " + file.string() + " (zstd): " + std::to_string(written) + " records written, " +
                     std::to_string(dropped) + " dropped, " + rec["missing_ticks"].dump() + " missing ticks"),
            std::string::npos)
      << err;
  const std::string pick = "--decode 1 --pick 0," + std::to_string(written - 1);
  const auto m = mcap_test::read_with_mcap_core(file, pick);  // throws on a bad CRC
  EXPECT_EQ(m["statistics"]["messageCount"].get<std::uint64_t>(), written * kTopics);
  EXPECT_EQ(m["indexedCount"].get<std::uint64_t>(), written * kTopics);
  EXPECT_EQ(m["cdr"].size(), kTopics);
  for (const char* t : {"/joint_states", "/nudge/joint_command", "/nudge/master/pose", "/nudge/master/twist",
                        "/nudge/master/wrench", "/nudge/tool/pose", "/nudge/object/pose", "/nudge/guidance", "/tf",
                        "/nudge/cue_wrench"}) {
    EXPECT_EQ(m["topics"][t]["count"], written) << t;
    EXPECT_EQ(m["topics"][t]["sequence_ok"], true) << t;
    EXPECT_EQ(m["cdr"][t]["decoded"], written) << t;
    EXPECT_EQ(m["cdr"][t]["reencoded_differs"], 0) << t;
  }
  // The guidance's tick counter: 0 first, the last written record's last.
  const auto& g = m["decoded"]["/nudge/guidance"];
  EXPECT_EQ(g.size(), 2u);
  const auto tick = mcap_cli::guidance_index("tick");
  EXPECT_EQ(g[0]["msg"]["data"][tick], 0.0);
  if (dropped == 0) {
    EXPECT_EQ(g[1]["msg"]["data"][tick].get<double>(), static_cast<double>(written - 1));
  }
  EXPECT_TRUE(g[1]["msg"]["data"][mcap_cli::guidance_index("mode")].is_null());  // NaN: unavailable on both sides
  return m;
}

}  // namespace

TEST(NetRecord, SlaveAndMasterRecordEveryTickOverLoopback) {
  if (!mcap_test::have_reader()) GTEST_SKIP() << "needs node and `npm ci` in tests/mcap/reader (scripts/setup.sh)";
  const auto dir = mcap_test::scratch_dir("net_record");
  const std::string bin = NUDGE_BINARY, d = dir.string();
  const std::string net = "--domain " + std::to_string(::getpid() % 200 + 21) + " --partition net_record_" +
                          std::to_string(::getpid()) + " --iface lo --peer 127.0.0.1 --wait-peer 20";
  const int rc = run_shell(
      "\"" + bin + "\" slave " + net + " --duration 12 --exit-idle 0.5 --record " + d + "/slave.mcap --summary " + d +
      "/slave.json > " + d + "/slave.out 2> " + d + "/slave.err & S=$!; \"" + bin + "\" master " + net +
      " --device sim --duration 2 --record " + d + "/master.mcap --summary " + d + "/master.json > " + d +
      "/master.out 2> " + d + "/master.err; echo $? > " + d + "/master.rc; wait $S; echo $? > " + d + "/slave.rc");
  const std::string slave_err = slurp(dir / "slave.err"), master_err = slurp(dir / "master.err");
  if (slave_err.find("built without DDS") != std::string::npos) GTEST_SKIP() << "nudge built without DDS";
  ASSERT_EQ(rc, 0) << slave_err << master_err;
  ASSERT_EQ(slurp(dir / "slave.rc"), "0\n") << slave_err;
  const std::string mrc = slurp(dir / "master.rc");
  ASSERT_TRUE(mrc == "0\n" || mrc == "1\n") << mrc << master_err;  // 1: not lifted in 2 s, a clean run

  // The slave: the device wrench unavailable (NaN, marked), /tf as the live one (base ->
  // flange, flange -> tool), the last recorded joints the summary's final ones.
  const auto sj = load_json(dir / "slave.json");
  const auto s = check_side("slave", sj, dir / "slave.mcap", slave_err);
  EXPECT_EQ(s["channels"]["/nudge/master/wrench"]["metadata"]["unavailable"], "wrench");
  EXPECT_TRUE(s["decoded"]["/nudge/master/wrench"][1]["msg"]["wrench"]["force"]["x"].is_null());
  EXPECT_EQ(s["channels"]["/nudge/guidance"]["metadata"]["unavailable"], "mode,compute_s");
  const auto& tf = s["decoded"]["/tf"][1]["msg"]["transforms"];
  ASSERT_GE(tf.size(), 2u) << tf.dump();
  EXPECT_EQ(tf[0]["child_frame_id"], "flange");
  bool flange_tool = false;
  for (const auto& t : tf) flange_tool |= t["header"]["frame_id"] == "flange" && t["child_frame_id"] == "tool";
  EXPECT_TRUE(flange_tool) << tf.dump();
  const auto& sq = s["decoded"]["/joint_states"][1]["msg"]["position"];
  if (sj["recording"]["dropped"] == 0) {
    EXPECT_EQ(sq, sj["final"]["q_rad"]);
  }
  // It followed the master: a finite handle pose in the last record.
  EXPECT_TRUE(s["decoded"]["/nudge/master/pose"][1]["msg"]["pose"]["position"]["x"].is_number());

  // The master: its own device wrench, the slave's joints as last received.
  const auto mj = load_json(dir / "master.json");
  const auto m = check_side("master", mj, dir / "master.mcap", master_err);
  EXPECT_EQ(m["channels"]["/nudge/master/wrench"]["metadata"].count("unavailable"), 0u);
  EXPECT_TRUE(m["decoded"]["/nudge/master/wrench"][1]["msg"]["wrench"]["force"]["x"].is_number());
  EXPECT_EQ(m["channels"]["/nudge/guidance"]["metadata"]["unavailable"],
            "mode,slave_status,task_status,distance_m,table_contact,compute_s");
  const auto& mq = m["decoded"]["/joint_states"][1]["msg"]["position"];
  ASSERT_TRUE(mj["last_state"].contains("q_rad")) << mj.dump();
  if (mj["recording"]["dropped"] == 0) {
    EXPECT_EQ(mq, mj["last_state"]["q_rad"]);
  }
  ASSERT_EQ(mq.size(), sq.size());
  for (std::size_t i = 0; i < mq.size(); ++i) {
    ASSERT_TRUE(mq[i].is_number()) << mq.dump();
    EXPECT_LT(std::abs(mq[i].get<double>()), 2 * M_PI);  // a joint angle, not garbage
  }
  fs::remove_all(dir);
}

TEST(NetRecord, ABadPathFailsBeforeTheNetwork) {
  const auto dir = mcap_test::scratch_dir("net_record_bad");
  for (const std::string side : {"slave", "master"}) {
    const std::string path = (dir / "no_such_folder" / "x.mcap").string();
    const auto r = mcap_cli::run_nudge(side + " --domain 199 --iface lo --peer 127.0.0.1 --duration 30 --record '" +
                                           path + "'",
                                       dir);
    if (r.err.find("built without DDS") != std::string::npos) GTEST_SKIP() << "nudge built without DDS";
    EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("nudge " + side + ": error: --record " + path + ": cannot write the recording"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("No such file or directory"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("waiting for a"), std::string::npos) << "the network was set up: " << r.err;
  }
  std::filesystem::remove_all(dir);
}
