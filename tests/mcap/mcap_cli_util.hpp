#pragma once
// Helpers of the MCAP command-line tests: running `nudge`, reading a trial log CSV on its
// own (a plain split, not nudge's reader), and comparing one decoded row of a trial
// recording (`nudge export --mcap`, `nudge trial --record`) with the log's row.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "nudge/mcap/ros2_channels.hpp"

namespace mcap_cli {

namespace fs = std::filesystem;

struct Result {
  int exit_code = -1;
  std::string out, err;
};

inline Result run_nudge(const std::string& args, const fs::path& dir) {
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

inline std::string slurp(const fs::path& p) {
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

inline Csv read_csv(const fs::path& p) {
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

inline std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  std::string x;
  while (std::getline(ss, x, ',')) v.push_back(x);
  if (!s.empty() && s.back() == ',') v.push_back("");
  return v;
}

inline std::size_t guidance_index(std::string_view field) {
  const auto& f = nudge::mcap::kGuidanceFields;
  return static_cast<std::size_t>(std::find(f.begin(), f.end(), field) - f.begin());
}

inline constexpr double kTol = 1e-9;  // the CSV's 9 decimals against the decoded doubles


// The decoded message of `topic` whose per-topic index is k (the reader's "index").
inline const nlohmann::json& at(const nlohmann::json& decoded, const std::string& topic, std::size_t k) {
  for (const auto& e : decoded.at(topic))
    if (e.at("index").get<std::size_t>() == k) return e;
  throw std::runtime_error(topic + ": message " + std::to_string(k) + " not decoded");
}

// Message k of every topic of a trial recording against row k of its log (the file has
// one message per topic per row). m: the reader's output; phases, events: /nudge/trial's
// metadata names.
inline void expect_row(const nlohmann::json& m, const Csv& csv, std::size_t k, const std::vector<std::string>& phases,
                       const std::vector<std::string>& events) {
  SCOPED_TRACE("row " + std::to_string(k));
  const auto& d = m["decoded"];
  const auto t_ns = std::llround(csv.num(k, "t_s") * 1e9);
  const auto& js = at(d, "/joint_states", k);
  EXPECT_EQ(js["log_ns"], std::to_string(t_ns));
  EXPECT_EQ(js["msg"]["header"]["stamp"]["sec"].get<std::int64_t>() * 1'000'000'000 +
                js["msg"]["header"]["stamp"]["nanosec"].get<std::int64_t>(),
            t_ns);
  ASSERT_EQ(js["msg"]["position"].size(), 6u);
  EXPECT_EQ(js["msg"]["velocity"].size(), 0u);  // not in the log
  const auto& cmd = at(d, "/nudge/joint_command", k)["msg"]["data"];
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(js["msg"]["position"][i].get<double>(), csv.num(k, "q" + std::to_string(i + 1)), kTol);
    EXPECT_NEAR(cmd[i].get<double>(), csv.num(k, "qd_cmd" + std::to_string(i + 1)), kTol);
  }
  const char* lin[3] = {"x", "y", "z"};
  const auto& tw = at(d, "/nudge/master/twist", k)["msg"]["twist"];
  const auto& wr = at(d, "/nudge/master/wrench", k)["msg"]["wrench"];
  const auto& hw = at(d, "/nudge/operator/hand_wrench", k)["msg"]["wrench"];
  const auto& mp = at(d, "/nudge/master/pose", k)["msg"]["pose"]["position"];
  const auto& tp = at(d, "/nudge/tool/pose", k)["msg"]["pose"];
  const auto& op = at(d, "/nudge/object/pose", k)["msg"]["pose"];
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
  // /tf: base -> tool as the log has it; the object left out (no orientation in the log).
  const auto& tf = at(d, "/tf", k)["msg"]["transforms"];
  ASSERT_EQ(tf.size(), 1u) << tf.dump();
  EXPECT_EQ(tf[0]["header"]["stamp"]["sec"].get<std::int64_t>() * 1'000'000'000 +
                tf[0]["header"]["stamp"]["nanosec"].get<std::int64_t>(),
            t_ns);
  EXPECT_EQ(tf[0]["header"]["frame_id"], "base");
  EXPECT_EQ(tf[0]["child_frame_id"], "tool");
  const auto& tt = tf[0]["transform"];
  for (const std::string a : {"x", "y", "z"}) {
    EXPECT_NEAR(tt["translation"][a].get<double>(), csv.num(k, "tool_" + a), kTol);
    EXPECT_NEAR(tt["rotation"][a].get<double>(), csv.num(k, "tool_q" + a), kTol);
  }
  EXPECT_NEAR(tt["rotation"]["w"].get<double>(), csv.num(k, "tool_qw"), kTol);
  const auto& g = at(d, "/nudge/guidance", k)["msg"]["data"];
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
  const auto& tr = at(d, "/nudge/trial", k)["msg"]["data"];
  EXPECT_EQ(phases.at(tr[0].get<std::size_t>()), csv.str(k, "phase"));
  const std::string ev = events.at(tr[1].get<std::size_t>());
  EXPECT_EQ(ev == "none" ? "" : ev, csv.str(k, "event"));
  EXPECT_EQ(tr[2].get<double>(), csv.num(k, "clutch"));
  EXPECT_NEAR(tr[3].get<double>(), csv.num(k, "task_error_rad"), kTol);
}

}  // namespace mcap_cli
