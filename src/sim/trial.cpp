#include "nudge/sim/trial.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "nudge/control/controller.hpp"
#include "nudge/math/lie.hpp"

namespace nudge::sim {
namespace {

control::MasterDynamicsParams read_master(config::Reader& r, control::MasterDynamicsParams p) {
  std::array<double, 6> m, c;
  for (int j = 0; j < 6; ++j) m[j] = p.mass[j], c[j] = p.viscous[j];
  m = r.get_array<6>("mass", m, 1e-6, 1e3);
  c = r.get_array<6>("viscous", c, 0.0, 1e3);
  for (int j = 0; j < 6; ++j) p.mass[j] = m[j], p.viscous[j] = c[j];
  p.workspace_radius_m = r.get_positive("workspace_radius_m", p.workspace_radius_m, 10.0);
  p.rotation_limit_rad = r.get_positive("rotation_limit_rad", p.rotation_limit_rad, 6.3);
  p.wall_stiffness_N_per_m = r.get_positive("wall_stiffness_N_per_m", p.wall_stiffness_N_per_m, 1e6);
  p.wall_stiffness_Nm_per_rad = r.get_positive("wall_stiffness_Nm_per_rad", p.wall_stiffness_Nm_per_rad, 1e4);
  r.finish();
  return p;
}

TrialConfig read_config(config::Reader& root) {
  TrialConfig c;
  {
    config::Reader s = root.section("control");
    c.control = control::read_control_settings(s);
  }
  {
    config::Reader s = root.section("scene");
    c.scene = read_scene(s);
  }
  {
    config::Reader s = root.section("operator");
    c.population = read_population(s, c.control.common.dt_s);  // the delay limit depends on the tick
  }
  {
    config::Reader s = root.section("master");
    c.master = read_master(s, c.master);
  }
  {
    config::Reader s = root.section("trial");
    auto& t = c.trial;
    t.time_limit_s = s.get_positive("time_limit_s", t.time_limit_s, 3600.0);
    t.motion_threshold_m_s = s.get_positive("motion_threshold_m_s", t.motion_threshold_m_s, 1.0);
    t.motion_threshold_rad_s = s.get_positive("motion_threshold_rad_s", t.motion_threshold_rad_s, 10.0);
    t.log_decimation = s.get_int("log_decimation", t.log_decimation, 1, 1000000);
    t.log_enabled = s.get_bool("log_enabled", t.log_enabled);
    s.finish();
  }
  root.finish();  // unknown top-level sections
  return c;
}

inline double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

}  // namespace

void PathMetrics::add(const Pose& base_T_tool, bool accumulate, double* dp, double* da) noexcept {
  const Vec3 p = base_T_tool.translation();
  const Eigen::Quaterniond q(base_T_tool.linear());
  double l = 0.0, a = 0.0;
  if (have_prev_) {
    l = (p - p_prev_).norm();
    a = rotation_angle(q_prev_, q);
  }
  if (accumulate) {
    length_m += l;
    angle_rad += a;
  }
  if (dp) *dp = l;
  if (da) *da = a;
  p_prev_ = p;
  q_prev_ = q;
  have_prev_ = true;
}

TrialConfig default_trial_config() { return TrialConfig{}; }

namespace {
// yaml-cpp may throw while a value is converted: report it as a configuration error too.
TrialConfig read_config_checked(config::Reader& r, const std::string& origin) {
  try {
    return read_config(r);
  } catch (const YAML::Exception& e) {
    throw config::ConfigError(origin + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}
}  // namespace

TrialConfig load_trial_config(const std::string& path) {
  config::Reader r = config::Reader::from_file(path);
  return read_config_checked(r, path);
}

TrialConfig parse_trial_config(const std::string& yaml, const std::string& origin) {
  config::Reader r = config::Reader::from_string(yaml, origin);
  return read_config_checked(r, origin);
}

const char* event_name(std::int32_t ev) {
  switch (ev) {
    case kEvNone: return "";
    case kEvFirstMotion: return "first_motion";
    case kEvClose: return "close";
    case kEvOpen: return "open";
    case kEvGrasp: return "grasp";
    case kEvRelease: return "release";
    case kEvClutchOn: return "clutch_on";
    case kEvClutchOff: return "clutch_off";
    case kEvLift: return "lift";
    case kEvHeld: return "held";
    case kEvTimeout: return "timeout";
    case kEvSlaveFault: return "slave_fault";
  }
  return "?";
}

TrialResult run_trial(const TrialConfig& cfg, const control::Condition& condition, const Subject& subject, Slave& slave,
                      TrialLog* log, std::uint64_t trial_seed, const control::CostTerm* extra_cost,
                      TrialObserver* observer) {
  const double dt = cfg.control.common.dt_s;
  if (!(cfg.trial.time_limit_s > 0.0)) throw std::invalid_argument("trial.time_limit_s must be > 0");
  const model::Model robot = scene_robot(cfg.scene);
  control::Controller ctl = control::make_controller(robot, cfg.control, condition);
  control::MasterDynamics master(cfg.master);
  VirtualOperator op(subject, cfg.scene, cfg.control, condition, cfg.master, trial_seed);
  const Pose rest = object_rest_pose(cfg.scene);
  slave.reset(cfg.scene.q_home, rest);
  ctl.reset(cfg.scene.q_home);
  master.reset();

  // Camera: per-trial bias and per-sample noise, zero-order hold between samples.
  std::mt19937_64 cam_rng(trial_seed * 0x2545F4914F6CDD1DULL + subject.seed + 7);
  std::normal_distribution<double> nd(0.0, 1.0);
  const auto& sn = cfg.scene.sensor;
  const Vec3 bias_p(sn.bias_position_m * nd(cam_rng), sn.bias_position_m * nd(cam_rng), sn.bias_position_m * nd(cam_rng));
  const double bias_yaw = sn.bias_angle_rad * nd(cam_rng);
  const long cam_period = std::max(1L, std::lround(1.0 / (sn.rate_hz * dt)));
  Pose sensed = rest;

  const long max_ticks = static_cast<long>(std::ceil(cfg.trial.time_limit_s / dt));
  const bool logging = log != nullptr && cfg.trial.log_enabled;
  if (logging) {
    log->rows.clear();
    log->rows.reserve(static_cast<std::size_t>(max_ticks / cfg.trial.log_decimation + 2));
  }

  TrialResult res;
  res.condition = control::to_string(condition);
  res.subject_seed = subject.seed;
  res.trial_seed = trial_seed;
  res.slave = std::string(slave.name());

  control::ControlInput in;
  control::ControlOutput out;
  OperatorObservation obs;
  OperatorAction act;
  bool held = false, moved = false, prev_clutch = false, prev_close = false, prev_grasped = false;
  PathMetrics path, path_at_lift;
  LiftDetector lift(cfg.scene);
  std::size_t lift_row = 0;
  double t = 0.0;
  long tick = 0;
  if (observer) observer->on_tick(0.0, slave);  // setup done: from here on nothing allocates
  for (; tick < max_ticks; ++tick) {
    const SlaveState& ss = slave.state();
    t = tick * dt;
    std::int32_t event = kEvNone;
    if (tick % cam_period == 0) {
      const Pose& o = ss.base_T_object;
      const Vec3 np(sn.noise_position_m * nd(cam_rng), sn.noise_position_m * nd(cam_rng), sn.noise_position_m * nd(cam_rng));
      const double yaw = bias_yaw + sn.noise_angle_rad * nd(cam_rng);
      sensed = o;
      sensed.linear() = rot_z(yaw) * o.linear();
      sensed.translation() = o.translation() + bias_p + np;
    }
    in.q = ss.q;
    in.base_T_object = sensed;
    in.object_valid = true;
    in.master = master.state();
    in.extra_cost = extra_cost;
    const control::StepResult sr = ctl.step(in, out);
    if (sr == control::StepResult::kLimited) ++res.limited_ticks;
    if (sr == control::StepResult::kStopped) ++res.stopped_ticks;

    obs.t_s = t;
    obs.base_T_tool = out.base_T_tool;
    obs.base_T_object = ss.base_T_object;
    obs.object_grasped = ss.object_grasped;
    obs.master = master.state();
    obs.basis = &out.task.basis;
    op.step(obs, act);

    // Metrics on the gripper pose of this tick.
    const Vec3 p = out.base_T_tool.translation();
    {
      double dp = 0.0, da = 0.0;
      path.add(out.base_T_tool, moved, &dp, &da);
      if (!moved && tick > 0 && (dp / dt > cfg.trial.motion_threshold_m_s || da / dt > cfg.trial.motion_threshold_rad_s)) {
        moved = true;
        res.t_first_motion_s = t - dt;
        event = kEvFirstMotion;
        path.length_m += dp;  // the step that revealed the motion counts
        path.angle_rad += da;
      }
    }
    if (out.cost > 0.0) res.cue_active_time_s += dt;
    double cue_f2 = 0.0;
    for (int i = 0; i < ctl.axis_map().dof; ++i)
      if (ctl.axis_map().axis[i] < 3) cue_f2 += std::pow(cfg.control.coupling(condition).cue_gain * out.cues[i], 2);
    // As rendered: the device cannot exceed its force limit.
    res.peak_cue_force_N = std::max(res.peak_cue_force_N, std::min(std::sqrt(cue_f2), cfg.control.coupling(condition).max_force_N));

    if (act.clutch != prev_clutch) event = act.clutch ? kEvClutchOn : kEvClutchOff;
    if (act.close_gripper != prev_close) event = act.close_gripper ? kEvClose : kEvOpen;
    prev_clutch = act.clutch;
    prev_close = act.close_gripper;

    if (logging && tick % cfg.trial.log_decimation == 0) {
      LogRow& r = log->rows.emplace_back();
      r.t = t;
      r.phase = static_cast<std::int32_t>(op.phase());
      r.event = event;
      const control::MasterState& m = master.state();
      for (int j = 0; j < 6; ++j) {
        r.x_m[j] = m.x[j];
        r.xd_m[j] = m.xd[j];
        r.lambda[j] = j < out.lambda.size() ? out.lambda[j] : 0.0;
        r.cues[j] = j < out.cues.size() ? out.cues[j] : 0.0;
        r.tau_master[j] = out.master_wrench[j];
        r.tau_hand[j] = act.hand_wrench[j];
        r.q[j] = ss.q[j];
        r.qd_cmd[j] = out.qd_command[j];
      }
      r.clutch = m.clutch;
      r.close_cmd = act.close_gripper;
      r.grasped = ss.object_grasped;
      for (int j = 0; j < 3; ++j) r.tool_p[j] = p[j], r.obj_p[j] = ss.base_T_object.translation()[j];
      const Eigen::Quaterniond qt(out.base_T_tool.linear());
      r.tool_quat[0] = qt.w(), r.tool_quat[1] = qt.x(), r.tool_quat[2] = qt.y(), r.tool_quat[3] = qt.z();
      r.cost_h = out.cost;
      r.opening_m = ss.gripper_opening_m;
      r.task_error_rad = out.task.error;
      r.distance_m = out.task.distance_m;
    }

    master.set_clutch(act.clutch);
    master.step(out.master_wrench, act.hand_wrench, dt);
    SlaveCommand cmd;
    cmd.qd = out.qd_command;
    cmd.close_gripper = act.close_gripper;
    if (slave.step(cmd, dt) == SlaveStatus::kFault) {
      res.slave_fault = true;
      if (logging && !log->rows.empty()) log->rows.back().event = kEvSlaveFault;
      ++tick;
      break;
    }
    if (observer) observer->on_tick(static_cast<double>(tick + 1) * dt, slave);
    const SlaveState& s2 = slave.state();
    if (s2.table_contact) ++res.table_contact_ticks;
    if (s2.object_grasped != prev_grasped && logging && !log->rows.empty())
      log->rows.back().event = s2.object_grasped ? kEvGrasp : kEvRelease;
    prev_grasped = s2.object_grasped;
    // After the grasp the approach-axis task gives way (basis frozen, primary twist zero).
    if (s2.object_grasped != held) {
      held = s2.object_grasped;
      ctl.set_hold(held);
    }
    // The block's state at the end of this tick, time (tick + 1)·dt.
    const LiftDetector::State before = lift.state();
    const LiftDetector::State now = lift.update(static_cast<double>(tick + 1) * dt, s2.object_grasped,
                                                s2.base_T_object.translation().z());
    if (now != LiftDetector::State::kDown && before == LiftDetector::State::kDown) {  // lift-off
      path_at_lift = path;
      lift_row = logging && !log->rows.empty() ? log->rows.size() - 1 : 0;
    }
    if (now == LiftDetector::State::kHeld) {
      res.success = true;
      if (logging && !log->rows.empty()) {
        log->rows[lift_row].event = kEvLift;
        if (log->rows.size() - 1 != lift_row) log->rows.back().event = kEvHeld;
      }
      ++tick;
      break;
    }
  }
  res.sim_time_s = tick * dt;
  if (!res.success && logging && !log->rows.empty() && !res.slave_fault) log->rows.back().event = kEvTimeout;
  const double t0 = moved ? res.t_first_motion_s : 0.0;
  if (res.success) path = path_at_lift;  // the metrics end at lift-off, not after the hold
  res.completion_time_s = (res.success ? lift.t_lift_s() : res.sim_time_s) - t0;
  res.trajectory_length_m = path.length_m;
  res.angular_motion_rad = path.angle_rad;
  res.clutch_count = op.clutches();
  res.grasp_attempts = op.grasp_attempts();
  res.submovements = op.submovements();
  res.joint_limit_clamps = slave.state().joint_limit_clamps;
  return res;
}

void write_file_atomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path tmp = target.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(tmp.string() + ": cannot create: " + std::strerror(errno));
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      throw std::runtime_error(tmp.string() + ": write failed: " + std::strerror(e));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) throw std::runtime_error(tmp.string() + ": fsync/close failed");
  fs::rename(tmp, target);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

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
  for (int i = 1; i <= 6; ++i) s += ",q" + std::to_string(i);
  for (int i = 1; i <= 6; ++i) s += ",qd_cmd" + std::to_string(i);
  s += ",tool_x,tool_y,tool_z,tool_qw,tool_qx,tool_qy,tool_qz,obj_x,obj_y,obj_z,cost_h,opening_m,task_error_rad,distance_m\n";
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
    for (double v : r.q) num(v);
    for (double v : r.qd_cmd) num(v);
    for (double v : r.tool_p) num(v);
    for (double v : r.tool_quat) num(v);
    for (double v : r.obj_p) num(v);
    num(r.cost_h);
    num(r.opening_m);
    num(r.task_error_rad);
    num(r.distance_m);
    s += '\n';
  }
  write_file_atomic(path, s);
}

std::string summary_csv_header() {
  return "condition,subject_seed,trial_seed,slave,success,completion_time_s,trajectory_length_m,angular_motion_rad,"
         "t_first_motion_s,sim_time_s,clutch_count,joint_limit_clamps,cue_active_time_s,peak_cue_force_N,"
         "grasp_attempts,submovements,limited_ticks,stopped_ticks,table_contact_ticks,slave_fault";
}

std::string summary_csv_row(const TrialResult& r) {
  std::ostringstream o;
  o.precision(10);
  o << r.condition << ',' << r.subject_seed << ',' << r.trial_seed << ',' << r.slave << ',' << (r.success ? 1 : 0) << ','
    << r.completion_time_s << ',' << r.trajectory_length_m << ',' << r.angular_motion_rad << ',' << r.t_first_motion_s
    << ',' << r.sim_time_s << ',' << r.clutch_count << ',' << r.joint_limit_clamps << ',' << r.cue_active_time_s << ','
    << r.peak_cue_force_N << ',' << r.grasp_attempts << ',' << r.submovements << ',' << r.limited_ticks << ','
    << r.stopped_ticks << ',' << r.table_contact_ticks << ',' << (r.slave_fault ? 1 : 0);
  return o.str();
}

void write_summary_csv(const std::string& path, const TrialResult& r) {
  write_file_atomic(path, summary_csv_header() + "\n" + summary_csv_row(r) + "\n");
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
