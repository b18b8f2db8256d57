// sim::read_log_csv, the inverse of write_log_csv (the study export reads logs with it):
// every column back to within the CSV's precision (4 decimals for t, 9 for the others), and
// every kind of bad file refused with the file and line named.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "nudge/sim/operator.hpp"
#include "nudge/sim/trial.hpp"

namespace {

using namespace nudge::sim;

std::filesystem::path scratch(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("nudge_logcsv_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// Three rows, every value distinct and not round (k: row, c: column).
TrialLog sample(int nq) {
  TrialLog log;
  log.nq = nq;
  for (int k = 0; k < 3; ++k) {
    LogRow r{};
    int c = 0;
    auto v = [&] { return 0.123456789 * (k + 1) - 0.001 * (++c) + (c % 3 == 0 ? -2.5 : 0.0); };
    r.t = 0.01 * k + 0.0003;
    r.phase = k;
    r.event = k == 1 ? kEvGrasp : kEvNone;
    for (double& x : r.x_m) x = v();
    for (double& x : r.xd_m) x = v();
    r.clutch = k == 2;
    r.close_cmd = k >= 1;
    r.grasped = k == 1;
    for (double& x : r.lambda) x = v();
    for (double& x : r.cues) x = v();
    for (double& x : r.tau_master) x = v();
    for (double& x : r.tau_hand) x = v();
    for (int i = 0; i < nq; ++i) r.q[i] = v(), r.qd_cmd[i] = v();
    for (double& x : r.tool_p) x = v();
    for (double& x : r.tool_quat) x = v();
    for (double& x : r.obj_p) x = v();
    r.cost_h = v();
    r.opening_m = v();
    r.task_error_rad = v();
    r.distance_m = v();
    log.rows.push_back(r);
  }
  return log;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

void put(const std::filesystem::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

// The message of read_log_csv's exception ("" if none).
std::string error_of(const std::filesystem::path& p) {
  try {
    (void)read_log_csv(p.string());
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TrialLogCsv, ReadsBackEveryColumnWritten) {
  const auto d = scratch("roundtrip");
  for (int nq : {6, 7}) {
    const TrialLog log = sample(nq);
    const auto p = d / ("log" + std::to_string(nq) + ".csv");
    write_log_csv(p.string(), log);
    const TrialLog back = read_log_csv(p.string());
    ASSERT_EQ(back.nq, nq);
    ASSERT_EQ(back.rows.size(), log.rows.size());
    for (std::size_t k = 0; k < log.rows.size(); ++k) {
      const LogRow &a = log.rows[k], &b = back.rows[k];
      EXPECT_NEAR(b.t, a.t, 5e-5);
      EXPECT_EQ(b.phase, a.phase);
      EXPECT_EQ(b.event, a.event);
      EXPECT_EQ(b.clutch, a.clutch);
      EXPECT_EQ(b.close_cmd, a.close_cmd);
      EXPECT_EQ(b.grasped, a.grasped);
      const auto near = [](const double* x, const double* y, int n) {
        for (int i = 0; i < n; ++i) EXPECT_NEAR(y[i], x[i], 6e-10) << i;
      };
      near(a.x_m, b.x_m, 6);
      near(a.xd_m, b.xd_m, 6);
      near(a.lambda, b.lambda, 6);
      near(a.cues, b.cues, 6);
      near(a.tau_master, b.tau_master, 6);
      near(a.tau_hand, b.tau_hand, 6);
      near(a.q, b.q, nq);
      near(a.qd_cmd, b.qd_cmd, nq);
      near(a.tool_p, b.tool_p, 3);
      near(a.tool_quat, b.tool_quat, 4);
      near(a.obj_p, b.obj_p, 3);
      near(&a.cost_h, &b.cost_h, 1);
      near(&a.opening_m, &b.opening_m, 1);
      near(&a.task_error_rad, &b.task_error_rad, 1);
      near(&a.distance_m, &b.distance_m, 1);
    }
  }
  std::filesystem::remove_all(d);
}

TEST(TrialLogCsv, BadFilesNameTheFileAndLine) {
  const auto d = scratch("bad");
  const auto good = d / "good.csv";
  write_log_csv(good.string(), sample(6));
  const std::string text = slurp(good);
  const auto lines_end = [&](int n) {  // offset just after the n-th line's end
    std::size_t at = 0;
    for (int i = 0; i < n; ++i) at = text.find('\n', at) + 1;
    return at;
  };
  const auto p = d / "x.csv";
  const std::string ps = p.string();

  put(p, text.substr(0, lines_end(3) - 10));  // cut inside row 3 (line 3)
  EXPECT_NE(error_of(p).find(ps + ":3: the line has no end"), std::string::npos) << error_of(p);

  std::string fewer = text;
  fewer.erase(lines_end(2) - 1 - 12, 12);  // line 2 loses its last column(s)
  put(p, fewer);
  EXPECT_NE(error_of(p).find(ps + ":2: "), std::string::npos) << error_of(p);

  std::string nan_cell = text;
  nan_cell.replace(text.find(',', lines_end(3)) + 1, 0, "x");  // "xreact": an unknown phase
  put(p, nan_cell);
  EXPECT_NE(error_of(p).find(ps + ":4: unknown phase 'x"), std::string::npos) << error_of(p);

  std::string word = text;
  const std::size_t row2 = lines_end(1);
  const std::size_t col4 = [&] {
    std::size_t at = row2;
    for (int i = 0; i < 3; ++i) at = word.find(',', at) + 1;
    return at;
  }();
  word.replace(col4, word.find(',', col4) - col4, "abc");
  put(p, word);
  EXPECT_NE(error_of(p).find(ps + ":2: column 4: 'abc' is not a number"), std::string::npos) << error_of(p);

  put(p, text.substr(0, lines_end(1)));  // the header alone
  EXPECT_NE(error_of(p).find(ps + ":1: a header and no rows"), std::string::npos) << error_of(p);

  put(p, "t,a,b\n1,2,3\n");
  EXPECT_NE(error_of(p).find(ps + ":1: not a trial log header"), std::string::npos) << error_of(p);

  put(p, "");
  EXPECT_NE(error_of(p).find(ps + ": empty file"), std::string::npos) << error_of(p);

  std::string back_in_time = text.substr(0, lines_end(2)) + text.substr(lines_end(1), lines_end(2) - lines_end(1));
  put(p, back_in_time);  // row 1 again as line 3
  EXPECT_NE(error_of(p).find(ps + ":3: t_s "), std::string::npos) << error_of(p);

  EXPECT_NE(error_of(d / "missing.csv").find((d / "missing.csv").string() + ": cannot read"), std::string::npos);
  std::filesystem::remove_all(d);
}
