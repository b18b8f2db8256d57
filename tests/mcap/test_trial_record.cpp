// `nudge trial --record FILE.mcap` end to end: one simulated trial recorded, read back by
// the independent reader (every CRC, every message decoded and re-encoded): every tick of
// the trial is in the file once, 1 ms apart on every topic (the trial's own tick count:
// its simulated time / dt, and its 1 kHz log's rows), and the decoded values of a few
// ticks equal the log's. A bad path fails before the trial runs.
#include <gtest/gtest.h>

#include "mcap_cli_util.hpp"
#include "mcap_test_util.hpp"

namespace fs = std::filesystem;
using mcap_cli::Result;
using mcap_cli::run_nudge;

TEST(TrialRecord, EveryTickIsRecordedWithTheLogsValues) {
  if (!mcap_test::have_reader()) GTEST_SKIP() << "needs node and `npm ci` in tests/mcap/reader (scripts/setup.sh)";
  const auto dir = mcap_test::scratch_dir("trial_record");
  const fs::path file = dir / "trial.mcap";
  const Result r = run_nudge("trial --condition S+VV --subject-seed 4 --trial-seed 2 --out '" + dir.string() +
                                 "' --record '" + file.string() + "' --record-compression zstd",
                             dir);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.out << r.err;  // 3: not lifted in time, still recorded
  const auto result = nlohmann::json::parse(r.out);
  const auto ticks = static_cast<std::size_t>(std::llround(result["sim_time_s"].get<double>() / 0.001));
  ASSERT_GT(ticks, 1000u);
  const mcap_cli::Csv csv = mcap_cli::read_csv(dir / "trial_S_VV_s4_t2.csv");
  EXPECT_EQ(csv.rows.size(), ticks);  // the log has every tick too
  EXPECT_NE(r.err.find("recording: " + file.string() + " (zstd): " + std::to_string(ticks) +
                       " records written, 0 dropped, 0 missing ticks, " + std::to_string(11 * ticks) + " messages"),
            std::string::npos)
      << r.err;

  const std::size_t n = ticks;
  const std::string picks = "0,1," + std::to_string(n / 2) + "," + std::to_string(n - 1);
  const auto m = mcap_test::read_with_mcap_core(file, "--decode 0 --pick " + picks);
  EXPECT_EQ(m["compressions"], nlohmann::json::array({"zstd"}));
  ASSERT_EQ(m["topics"].size(), 11u);
  for (const auto& [topic, t] : m["topics"].items()) {
    EXPECT_EQ(t["count"].get<std::size_t>(), n) << topic;
    EXPECT_EQ(t["first_ns"], "0") << topic;
    EXPECT_EQ(t["last_ns"], std::to_string((n - 1) * 1'000'000)) << topic;
    EXPECT_EQ(t["max_step_ns"], "1000000") << topic << ": a gap";
    EXPECT_EQ(t["sequence_ok"], true) << topic;
    EXPECT_EQ(m["cdr"][topic]["decoded"].get<std::size_t>(), n) << topic;
    EXPECT_EQ(m["cdr"][topic]["reencoded_differs"], 0) << topic;
  }
  const auto phases = mcap_cli::split(m["channels"]["/nudge/trial"]["metadata"]["phases"]);
  const auto events = mcap_cli::split(m["channels"]["/nudge/trial"]["metadata"]["events"]);
  for (std::size_t k : {std::size_t{0}, std::size_t{1}, n / 2, n - 1}) mcap_cli::expect_row(m, csv, k, phases, events);
  EXPECT_EQ(mcap_cli::at(m["decoded"], "/nudge/guidance", n - 1)["msg"]["data"][mcap_cli::guidance_index("tick")],
            static_cast<double>(n - 1));
  fs::remove_all(dir);
}

TEST(TrialRecord, ABadPathFailsBeforeTheTrialRuns) {
  const auto dir = mcap_test::scratch_dir("trial_record_bad");
  const std::string path = (dir / "no_such_folder" / "t.mcap").string();
  const Result r = run_nudge("trial --condition S+PV --record '" + path + "'", dir);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("nudge trial: error: --record " + path + ": cannot write the recording"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("No such file or directory"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "") << "the trial ran";
  fs::remove_all(dir);
}
