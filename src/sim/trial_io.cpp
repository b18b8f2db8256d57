// Trial output: the 1 kHz log as CSV, the summary row, the result as JSON.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "nudge/sim/trial.hpp"
#include "nudge/util/atomic_file.hpp"

namespace nudge::sim {

// v with `decimals` digits after the point (trailing zeros dropped if `trim`), exact to half
// a unit of the last digit; |v| >= 9e9, NaN and inf fall back to %.9g. Integer arithmetic:
// about 4x faster than to_chars with a precision, and the logs are a large part of a study's
// wall time (docs/performance.md).
static char* append_fixed(char* p, char* end, double v, int decimals, bool trim) noexcept {
  static constexpr double kScale[] = {1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
  if (!(std::abs(v) < 9.0e9)) return std::to_chars(p, end, v, std::chars_format::general, 9).ptr;
  std::int64_t scaled = std::llround(v * kScale[decimals]);
  if (scaled < 0) {
    *p++ = '-';
    scaled = -scaled;
  }
  const auto unit = static_cast<std::int64_t>(kScale[decimals]);
  p = std::to_chars(p, end, scaled / unit).ptr;
  std::int64_t frac = scaled % unit;
  if (frac == 0 && trim) return p;  // (a value that rounds to 0 has no sign: llround gave 0)
  char digits[9];
  for (int i = decimals - 1; i >= 0; --i, frac /= 10) digits[i] = static_cast<char>('0' + frac % 10);
  int n = decimals;
  while (trim && digits[n - 1] == '0') --n;
  *p++ = '.';
  for (int i = 0; i < n; ++i) *p++ = digits[i];
  return p;
}

void write_log_csv(const std::string& path, const TrialLog& log) {
  std::string s;
  s.reserve(log.rows.size() * 700 + 2048);
  s += "t_s,phase,event";
  const char* ax[6] = {"x", "y", "z", "rx", "ry", "rz"};
  for (auto a : ax) s += std::string(",master_") + a;
  for (auto a : ax) s += std::string(",master_d") + a;
  s += ",clutch,close_cmd,grasped";
  for (int i = 1; i <= 6; ++i) s += ",lambda" + std::to_string(i);
  for (int i = 1; i <= 6; ++i) s += ",cue" + std::to_string(i);
  for (auto a : ax) s += std::string(",tau_master_") + a;
  for (auto a : ax) s += std::string(",tau_hand_") + a;
  const int nq = std::clamp(log.nq, 1, kMaxDof);
  for (int i = 1; i <= nq; ++i) s += ",q" + std::to_string(i);
  for (int i = 1; i <= nq; ++i) s += ",qd_cmd" + std::to_string(i);
  s += ",tool_x,tool_y,tool_z,tool_qw,tool_qx,tool_qy,tool_qz,obj_x,obj_y,obj_z,cost_h,opening_m,task_error_rad,"
       "distance_m\n";
  char buf[64];
  auto num = [&](double v) {
    buf[0] = ',';
    s.append(buf, static_cast<std::size_t>(append_fixed(buf + 1, buf + sizeof buf, v, 9, true) - buf));
  };
  auto flag = [&](int v) {
    s += ',';
    s += static_cast<char>('0' + (v != 0));
  };
  for (const LogRow& r : log.rows) {
    s.append(buf, static_cast<std::size_t>(append_fixed(buf, buf + sizeof buf, r.t, 4, false) - buf));
    s += ',';
    s += to_string(static_cast<OperatorPhase>(r.phase));
    s += ',';
    s += event_name(r.event);
    for (double v : r.x_m) num(v);
    for (double v : r.xd_m) num(v);
    flag(r.clutch);
    flag(r.close_cmd);
    flag(r.grasped);
    for (double v : r.lambda) num(v);
    for (double v : r.cues) num(v);
    for (double v : r.tau_master) num(v);
    for (double v : r.tau_hand) num(v);
    for (int i = 0; i < nq; ++i) num(r.q[i]);
    for (int i = 0; i < nq; ++i) num(r.qd_cmd[i]);
    for (double v : r.tool_p) num(v);
    for (double v : r.tool_quat) num(v);
    for (double v : r.obj_p) num(v);
    num(r.cost_h);
    num(r.opening_m);
    num(r.task_error_rad);
    num(r.distance_m);
    s += '\n';
  }
  util::write_file_atomic(path, s);
}

std::string summary_csv_header() {
  return "condition,subject_seed,trial_seed,slave,success,completion_time_s,trajectory_length_m,angular_motion_rad,"
         "t_first_motion_s,sim_time_s,clutch_count,joint_limit_clamps,cue_active_time_s,peak_cue_force_N,"
         "grasp_attempts,submovements,limited_ticks,stopped_ticks,table_contact_ticks,slave_fault";
}

std::string summary_csv_row(const TrialResult& r) {
  std::ostringstream o;
  o.precision(10);
  o << r.condition << ',' << r.subject_seed << ',' << r.trial_seed << ',' << r.slave << ',' << (r.success ? 1 : 0)
    << ',' << r.completion_time_s << ',' << r.trajectory_length_m << ',' << r.angular_motion_rad << ','
    << r.t_first_motion_s << ',' << r.sim_time_s << ',' << r.clutch_count << ',' << r.joint_limit_clamps << ','
    << r.cue_active_time_s << ',' << r.peak_cue_force_N << ',' << r.grasp_attempts << ',' << r.submovements << ','
    << r.limited_ticks << ',' << r.stopped_ticks << ',' << r.table_contact_ticks << ',' << (r.slave_fault ? 1 : 0);
  return o.str();
}

void write_summary_csv(const std::string& path, const TrialResult& r) {
  util::write_file_atomic(path, summary_csv_header() + "\n" + summary_csv_row(r) + "\n");
}

std::string result_json(const TrialResult& r) {
  nlohmann::ordered_json j;
  j["condition"] = r.condition;
  j["subject_seed"] = r.subject_seed;
  j["trial_seed"] = r.trial_seed;
  j["slave"] = r.slave;
  j["success"] = r.success;
  j["completion_time_s"] = r.completion_time_s;
  j["trajectory_length_m"] = r.trajectory_length_m;
  j["angular_motion_rad"] = r.angular_motion_rad;
  j["t_first_motion_s"] = r.t_first_motion_s;
  j["sim_time_s"] = r.sim_time_s;
  j["clutch_count"] = r.clutch_count;
  j["joint_limit_clamps"] = r.joint_limit_clamps;
  j["cue_active_time_s"] = r.cue_active_time_s;
  j["peak_cue_force_N"] = r.peak_cue_force_N;
  j["grasp_attempts"] = r.grasp_attempts;
  j["submovements"] = r.submovements;
  j["limited_ticks"] = r.limited_ticks;
  j["stopped_ticks"] = r.stopped_ticks;
  j["table_contact_ticks"] = r.table_contact_ticks;
  j["slave_fault"] = r.slave_fault;
  return j.dump(2);
}

}  // namespace nudge::sim
