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

#include "mcap_test_util.hpp"
#include "nudge/mcap/ros2_channels.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int exit_code = -1;
  std::string out, err;
};

Result run_nudge(const std::string& args, const fs::path& dir) {
  const auto err = dir / "stderr.txt";
  const std::string cmd =
      "timeout 300 '" + std::string(NUDGE_BINARY) + "' " + args + " < /dev/null 2> '" + err.string() + "'";
  Result r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream f(err);
  r.err.assign(std::istreambuf_iterator<char>(f), {});
  return r;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

// The CSV as column name -> cells, one per row (a plain split: the log has no quoting).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::size_t col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw std::runtime_error("no column " + name);
  }
  double num(std::size_t row, const std::string& name) const { return std::stod(rows[row][col(name)]); }
  const std::string& str(std::size_t row, const std::string& name) const { return rows[row][col(name)]; }
};

Csv read_csv(const fs::path& p) {
  Csv c;
  std::istringstream in(slurp(p));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::size_t b = 0;
    for (;;) {
      const auto e = line.find(',', b);
      cells.push_back(line.substr(b, e == std::string::npos ? std::string::npos : e - b));
      if (e == std::string::npos) break;
      b = e + 1;
    }
    if (c.header.empty()) c.header = cells;
    else c.rows.push_back(cells);
  }
  return c;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  std::string x;
  while (std::getline(ss, x, ',')) v.push_back(x);
  if (!s.empty() && s.back() == ',') v.push_back("");
  return v;
}

std::size_t guidance_index(std::string_view field) {
  const auto& f = nudge::mcap::kGuidanceFields;
  return static_cast<std::size_t>(std::find(f.begin(), f.end(), field) - f.begin());
}

constexpr double kTol = 1e-9;  // the CSV's 9 decimals against the decoded doubles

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
    const Csv csv = read_csv(log);
    const std::size_t n = csv.rows.size();
    ASSERT_GT(n, 10u);
    const auto m = mcap_test::read_with_mcap_core(out / (log.stem().string() + ".mcap"), "--decode 1000000");
    EXPECT_EQ(m["compressions"], nlohmann::json::array({"lz4"}));
    ASSERT_EQ(m["cdr"].size(), 10u);
    for (const auto& [topic, c] : m["cdr"].items()) {
      EXPECT_EQ(c["decoded"].get<std::size_t>(), n) << topic;
      EXPECT_EQ(c["reencoded_differs"], 0) << topic;
    }
    EXPECT_EQ(m["statistics"]["messageCount"].get<std::size_t>(), 10 * n);
    // Metadata and the protocol as an attachment.
    EXPECT_EQ(m["metadata"]["nudge_trial"]["stem"], log.stem().string());
    EXPECT_EQ(m["metadata"]["nudge_trial"]["log_decimation"], "100");
    EXPECT_EQ(m["metadata"]["nudge_trial"]["subject"], log.stem().string().substr(0, 3));
    EXPECT_EQ(m["metadata"]["nudge_study"]["seed"], "5");
    EXPECT_EQ(m["indexedMetadata"].size(), 2u);
    EXPECT_EQ(m["attachments"]["protocol.json"]["text"], slurp(st / "protocol.json"));
    const auto phases = split(m["channels"]["/nudge/trial"]["metadata"]["phases"]);
    const auto events = split(m["channels"]["/nudge/trial"]["metadata"]["events"]);

    const auto& d = m["decoded"];
    for (std::size_t k : {std::size_t{0}, n / 3, n / 2, n - 1}) {
      SCOPED_TRACE("row " + std::to_string(k));
      const auto t_ns = std::llround(csv.num(k, "t_s") * 1e9);
      const auto& js = d["/joint_states"][k];
      EXPECT_EQ(js["log_ns"], std::to_string(t_ns));
      EXPECT_EQ(js["msg"]["header"]["stamp"]["sec"].get<std::int64_t>() * 1'000'000'000 +
                    js["msg"]["header"]["stamp"]["nanosec"].get<std::int64_t>(),
                t_ns);
      ASSERT_EQ(js["msg"]["position"].size(), 6u);
      EXPECT_EQ(js["msg"]["velocity"].size(), 0u);  // not in the log
      const auto& cmd = d["/nudge/joint_command"][k]["msg"]["data"];
      for (int i = 0; i < 6; ++i) {
        EXPECT_NEAR(js["msg"]["position"][i].get<double>(), csv.num(k, "q" + std::to_string(i + 1)), kTol);
        EXPECT_NEAR(cmd[i].get<double>(), csv.num(k, "qd_cmd" + std::to_string(i + 1)), kTol);
      }
      const char* lin[3] = {"x", "y", "z"};
      const auto& tw = d["/nudge/master/twist"][k]["msg"]["twist"];
      const auto& wr = d["/nudge/master/wrench"][k]["msg"]["wrench"];
      const auto& hw = d["/nudge/operator/hand_wrench"][k]["msg"]["wrench"];
      const auto& mp = d["/nudge/master/pose"][k]["msg"]["pose"]["position"];
      const auto& tp = d["/nudge/tool/pose"][k]["msg"]["pose"];
      const auto& op = d["/nudge/object/pose"][k]["msg"]["pose"];
      for (int i = 0; i < 3; ++i) {
        const std::string a = lin[i];
        EXPECT_NEAR(tw["linear"][a].get<double>(), csv.num(k, "master_d" + a), kTol);
        EXPECT_NEAR(tw["angular"][a].get<double>(), csv.num(k, "master_dr" + a), kTol);
        EXPECT_NEAR(wr["force"][a].get<double>(), csv.num(k, "tau_master_" + a), kTol);
        EXPECT_NEAR(wr["torque"][a].get<double>(), csv.num(k, "tau_master_r" + a), kTol);
        EXPECT_NEAR(hw["force"][a].get<double>(), csv.num(k, "tau_hand_" + a), kTol);
        EXPECT_NEAR(hw["torque"][a].get<double>(), csv.num(k, "tau_hand_r" + a), kTol);
        EXPECT_NEAR(mp[a].get<double>(), csv.num(k, "master_" + a), kTol);
        EXPECT_NEAR(tp["position"][a].get<double>(), csv.num(k, "tool_" + a), kTol);
        EXPECT_NEAR(tp["orientation"][a].get<double>(), csv.num(k, "tool_q" + a), kTol);
        EXPECT_NEAR(op["position"][a].get<double>(), csv.num(k, "obj_" + a), kTol);
      }
      EXPECT_NEAR(tp["orientation"]["w"].get<double>(), csv.num(k, "tool_qw"), kTol);
      EXPECT_TRUE(op["orientation"]["w"].is_null()) << "NaN (JSON null): the log has no object orientation";
      const auto& g = d["/nudge/guidance"][k]["msg"]["data"];
      for (int i = 0; i < 6; ++i) {
        EXPECT_NEAR(g[guidance_index("lambda_" + std::to_string(i))].get<double>(),
                    csv.num(k, "lambda" + std::to_string(i + 1)), kTol);
        EXPECT_NEAR(g[guidance_index("cue_" + std::to_string(i))].get<double>(),
                    csv.num(k, "cue" + std::to_string(i + 1)), kTol);
      }
      EXPECT_NEAR(g[guidance_index("cost_H")].get<double>(), csv.num(k, "cost_h"), kTol);
      EXPECT_NEAR(g[guidance_index("distance_m")].get<double>(), csv.num(k, "distance_m"), kTol);
      EXPECT_NEAR(g[guidance_index("gripper_opening_m")].get<double>(), csv.num(k, "opening_m"), kTol);
      EXPECT_EQ(g[guidance_index("close_gripper")].get<double>(), csv.num(k, "close_cmd"));
      EXPECT_EQ(g[guidance_index("object_grasped")].get<double>(), csv.num(k, "grasped"));
      EXPECT_EQ(g[guidance_index("tick")].get<double>(), std::round(csv.num(k, "t_s") * 1000.0));
      EXPECT_TRUE(g[guidance_index("mode")].is_null()) << "NaN: no loop mode in a trial log";
      const auto& tr = d["/nudge/trial"][k]["msg"]["data"];
      EXPECT_EQ(phases.at(tr[0].get<std::size_t>()), csv.str(k, "phase"));
      const std::string ev = events.at(tr[1].get<std::size_t>());
      EXPECT_EQ(ev == "none" ? "" : ev, csv.str(k, "event"));
      EXPECT_EQ(tr[2].get<double>(), csv.num(k, "clutch"));
      EXPECT_NEAR(tr[3].get<double>(), csv.num(k, "task_error_rad"), kTol);
    }
    // The last row ends the trial (held or timeout), as in the log.
    EXPECT_EQ(events.at(d["/nudge/trial"][n - 1]["msg"]["data"][1].get<std::size_t>()), csv.str(n - 1, "event"));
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
  EXPECT_FALSE(fs::exists(nologs / "mcap" )&& !fs::is_empty(nologs / "mcap"));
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
