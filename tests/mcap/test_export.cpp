// `nudge export --mcap STUDY_DIR` end to end: a small real study (3 subjects, 1 repetition,
// logs at 10 Hz) exported, each file read back by the independent reader (@mcap/core with
// every CRC, Foxglove's ROS 2 decoder on every message), and the decoded values compared
// with the CSV log's, parsed here on their own (not with nudge's reader). Bad input (no
// folder, a study without logs, a truncated log, --out FILE.mcap) fails with the file named
// and leaves no .mcap or temporary behind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "mcap_cli_util.hpp"
#include "mcap_test_util.hpp"

namespace {

namespace fs = std::filesystem;
using mcap_cli::Result;
using mcap_cli::run_nudge;
using mcap_cli::slurp;
using mcap_cli::split;

class StudyExport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(mcap_test::scratch_dir("export"));
    const Result r = run_nudge("study -q --subjects 3 --repetitions 1 --seed 5 --threads 2 --log-decimation 100 "
                               "--no-report --out '" + (*dir_ / "st").string() + "'",
                               *dir_);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* StudyExport::dir_ = nullptr;

}  // namespace

TEST_F(StudyExport, EveryTrialLogBecomesAFileWhoseMessagesAreTheLogsValues) {
  if (!mcap_test::have_reader()) GTEST_SKIP() << "needs node and `npm ci` in tests/mcap/reader (scripts/setup.sh)";
  const fs::path st = *dir_ / "st", out = *dir_ / "mcap";
  const Result r = run_nudge("export --mcap '" + st.string() + "' --out '" + out.string() + "' --compression lz4", *dir_);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::vector<fs::path> logs;
  for (const auto& e : fs::directory_iterator(st / "logs")) logs.push_back(e.path());
  ASSERT_EQ(logs.size(), 12u);  // 3 subjects x 4 conditions
  EXPECT_NE(r.out.find("nudge export: 12 trial logs -> " + out.string()), std::string::npos) << r.out;
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(out)) files += e.path().extension() == ".mcap" ? 1 : 100;
  EXPECT_EQ(files, 12u) << "one .mcap per log and nothing else (no temporary left)";

  std::sort(logs.begin(), logs.end());
  for (const fs::path& log : {logs.front(), logs.back()}) {
    SCOPED_TRACE(log.string());
    const mcap_cli::Csv csv = mcap_cli::read_csv(log);
    const std::size_t n = csv.rows.size();
    ASSERT_GT(n, 10u);
    const auto m = mcap_test::read_with_mcap_core(out / (log.stem().string() + ".mcap"), "--decode 1000000");
    EXPECT_EQ(m["compressions"], nlohmann::json::array({"lz4"}));
    ASSERT_EQ(m["cdr"].size(), 11u);
    for (const auto& [topic, c] : m["cdr"].items()) {
      EXPECT_EQ(c["decoded"].get<std::size_t>(), n) << topic;
      EXPECT_EQ(c["reencoded_differs"], 0) << topic;
    }
    EXPECT_EQ(m["statistics"]["messageCount"].get<std::size_t>(), 11 * n);
    // Metadata and the protocol as an attachment.
    EXPECT_EQ(m["metadata"]["nudge_trial"]["stem"], log.stem().string());
    EXPECT_EQ(m["metadata"]["nudge_trial"]["log_decimation"], "100");
    EXPECT_EQ(m["metadata"]["nudge_trial"]["subject"], log.stem().string().substr(0, 3));
    EXPECT_EQ(m["metadata"]["nudge_study"]["seed"], "5");
    EXPECT_EQ(m["indexedMetadata"].size(), 2u);
    EXPECT_EQ(m["attachments"]["protocol.json"]["text"], slurp(st / "protocol.json"));
    const auto phases = split(m["channels"]["/nudge/trial"]["metadata"]["phases"]);
    const auto events = split(m["channels"]["/nudge/trial"]["metadata"]["events"]);

    for (std::size_t k : {std::size_t{0}, n / 3, n / 2, n - 1}) mcap_cli::expect_row(m, csv, k, phases, events);
    // The last row ends the trial (held or timeout), as in the log.
    EXPECT_EQ(events.at(mcap_cli::at(m["decoded"], "/nudge/trial", n - 1)["msg"]["data"][1].get<std::size_t>()), csv.str(n - 1, "event"));
  }
}

TEST_F(StudyExport, BadInputFailsNamingTheFileAndWritesNothingPartial) {
  const fs::path st = *dir_ / "st";
  // No such folder.
  const fs::path missing = *dir_ / "no_such_study";
  Result r = run_nudge("export --mcap '" + missing.string() + "'", *dir_);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("nudge export: error: " + missing.string() + ": no such folder"), std::string::npos) << r.err;
  // A folder that is not a study.
  r = run_nudge("export --mcap '" + (st / "logs").string() + "'", *dir_);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find((st / "logs" / "protocol.json").string() + ": missing"), std::string::npos) << r.err;
  // A study without logs (as --no-logs leaves it).
  const fs::path nologs = *dir_ / "nologs";
  fs::create_directories(nologs / "trials");
  fs::copy_file(st / "protocol.json", nologs / "protocol.json");
  r = run_nudge("export --mcap '" + nologs.string() + "'", *dir_);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find((nologs / "logs").string() + ": no trial logs"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--no-logs"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(nologs / "mcap")) << "nothing created for a study without logs";
  // A truncated log (a study killed while writing one by hand, a copy cut short).
  const fs::path cut = *dir_ / "cut";
  fs::create_directories(cut / "logs");
  fs::copy_file(st / "protocol.json", cut / "protocol.json");
  std::vector<fs::path> logs;
  for (const auto& e : fs::directory_iterator(st / "logs")) logs.push_back(e.path());
  std::sort(logs.begin(), logs.end());
  const std::string text = slurp(logs[0]);
  std::size_t third = 0;
  for (int i = 0; i < 3; ++i) third = text.find('\n', third) + 1;
  const fs::path bad = cut / "logs" / logs[0].filename();
  std::ofstream(bad, std::ios::binary) << text.substr(0, third + 25);  // 3 lines and a piece of line 4
  r = run_nudge("export --mcap '" + cut.string() + "'", *dir_);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find(bad.string() + ":4: the line has no end"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(cut / "mcap")) << "no .mcap and no temporary for a failed log";
  // A malformed cell.
  std::string word = text;
  word.replace(third, word.find(',', third) - third, "1e");
  std::ofstream(bad, std::ios::binary | std::ios::trunc) << word;
  r = run_nudge("export --mcap '" + cut.string() + "'", *dir_);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find(bad.string() + ":4: column 1: '1e' is not a number"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(cut / "mcap"));
  // --out names a folder.
  r = run_nudge("export --mcap '" + st.string() + "' --out '" + (*dir_ / "x.mcap").string() + "'", *dir_);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("names a folder"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(*dir_ / "x.mcap"));
}
