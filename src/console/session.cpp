#include "nudge/console/session.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace nudge::console {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

json pose_json(const Pose& p) {
  const Eigen::Quaterniond q(p.linear());
  const Vec3 t = p.translation();
  return json::array({t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()});
}
json vec3_json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
double finite_or_zero(double v) { return std::isfinite(v) ? v : 0.0; }

// Hands the extra cost term to the loop when the runtime's ControlLoop can carry it
// (set_extra_cost: the tick adds it to ControlInput::extra_cost); returns whether it could.
template <typename Loop>
bool set_loop_extra_cost(Loop& loop, const control::CostTerm* term) {
  if constexpr (requires { loop.set_extra_cost(term); }) {
    loop.set_extra_cost(term);
    return true;
  } else {
    return false;
  }
}

}  // namespace

ConsoleSession::ConsoleSession(SessionOptions options, std::unique_ptr<hw::Slave> slave,
                               std::unique_ptr<control::CostTerm> extra_cost)
    : opt_(std::move(options)), slave_(std::move(slave)), extra_cost_(std::move(extra_cost)) {
  if (!slave_) throw std::invalid_argument("console: no slave");
  model_ = sim::scene_robot(opt_.scene);
  cond_ = control::parse_condition(opt_.condition);

  hw::DeviceConfig dc;
  dc.period_s = opt_.control.common.dt_s;
  switch (opt_.input) {
    case InputKind::kBrowser: {
      auto d = std::make_unique<devices::RemoteInputDevice>();
      remote_ = d.get();
      device_ = std::move(d);
      loop_cfg_.watchdog_timeout_s = opt_.browser_watchdog_s;
      break;
    }
    case InputKind::kSim: {
      auto d = std::make_unique<devices::SimMasterDevice>();
      sim_master_ = d.get();
      device_ = std::move(d);
      break;
    }
    case InputKind::kHardware:
      device_ = devices::make_master_device(opt_.hardware_device);
      dc.rate_mode = cond_.coupling == control::CouplingMode::kVelocityVelocity;
      break;
  }
  device_->configure(dc);
  device_->activate();
  loop_cfg_.period_s = opt_.control.common.dt_s;

  if (opt_.study_dir) {
    StudyOptions so;
    so.dir = *opt_.study_dir;
    so.seed = opt_.seed;
    so.repetitions = opt_.repetitions;
    study_ = std::make_unique<StudySession>(so);
  }
  lift_ = sim::LiftDetector(opt_.scene);
  rebuild(cond_);
}

ConsoleSession::~ConsoleSession() {
  if (loop_) loop_->stop();
  if (device_) device_->deactivate();
}

void ConsoleSession::rebuild(const control::Condition& c) {
  if (loop_) loop_->stop();
  loop_.reset();
  cond_ = c;
  controller_ = std::make_unique<control::Controller>(control::make_controller(model_, opt_.control, c));
  view_task_ = control::task_for(opt_.control, c);
  if (opt_.input == InputKind::kHardware) {  // rate mode follows the coupling
    hw::DeviceConfig dc;
    dc.period_s = opt_.control.common.dt_s;
    dc.rate_mode = c.coupling == control::CouplingMode::kVelocityVelocity;
    device_->deactivate();
    device_->configure(dc);
    device_->activate();
  }
  loop_ = std::make_unique<runtime::ControlLoop>(*controller_, *slave_, *device_, loop_cfg_);
  if (extra_cost_) {
    const bool in_loop = set_loop_extra_cost(*loop_, extra_cost_.get());
    if (!in_loop && !extra_cost_in_loop_warned_)
      spdlog::warn("console: this runtime's loop cannot carry an extra cost term: the {} cost is shown, "
                   "not rendered as a cue", slave_->name());
    extra_cost_in_loop_warned_ = true;
    extra_cost_in_loop_ = in_loop;
  }
  restart_home();
}

void ConsoleSession::restart_home() {
  loop_->stop();
  slave_->reset(opt_.scene.q_home, sim::object_rest_pose(opt_.scene));
  controller_->set_hold(false);
  loop_->reset();
  if (sim_master_) sim_master_->reset();
  x_.setZero();
  x_prev_.setZero();
  loop_->drain_log([](const runtime::LogRecord&) {});
  loop_->start();
}

runtime::LoopTimingReport ConsoleSession::timing() const { return runtime::timing_report(*loop_); }

void ConsoleSession::push_browser_input(const InputMsg& m) {
  const bool vv = cond_.coupling == control::CouplingMode::kVelocityVelocity;
  Vec6 a;
  for (int i = 0; i < 6; ++i) a[i] = m.axes[static_cast<std::size_t>(i)];
  const hw::TimeNs now = runtime::steady_now_ns();
  const double dt = last_input_ns_ ? std::clamp((now - last_input_ns_) * 1e-9, 1e-3, 0.1) : 0.01;
  last_input_ns_ = now;
  const Vec6 range = (Vec6() << Vec3::Constant(opt_.range_m), Vec3::Constant(opt_.range_rad)).finished();
  const Vec6 rate = (Vec6() << Vec3::Constant(opt_.rate_m_s), Vec3::Constant(opt_.rate_rad_s)).finished();

  if (sim_master_) {
    // Hand wrench that would hold the simulated handle at the same deflection (PV, against
    // the centring spring) or move it at the same rate (VV, against the damping).
    const control::CouplingParams& p = opt_.control.coupling(cond_);
    const control::MasterDynamicsParams& dp = sim_master_->dynamics().params();
    devices::HandInput h;
    for (int i = 0; i < 6; ++i)
      h.tau_h[i] = vv ? a[i] * rate[i] * (p.b_damping[i] + dp.viscous[i]) : a[i] * range[i] * p.k_spring[i];
    h.clutch = m.clutch;
    h.gripper = m.gripper_close;
    sim_master_->push_hand_input(h);
    return;
  }
  if (!remote_) return;  // hardware device: the browser only runs the protocol
  hw::MasterSample s;
  if (vv) {
    s.xd = a.cwiseProduct(rate);
    x_ = (x_ + s.xd * dt).cwiseMax(-range * 3).cwiseMin(range * 3);
    s.x = x_;
  } else {
    s.x = a.cwiseProduct(range);
    s.xd = (s.x - x_prev_) / dt;
    x_ = s.x;
  }
  x_prev_ = s.x;
  s.clutch = m.clutch;
  s.gripper = m.gripper_close;
  s.valid = true;
  remote_->push(s);
}

void ConsoleSession::commander_left() {
  InputMsg neutral;
  push_browser_input(neutral);
  if (study_ && study_->phase() == StudyPhase::kTrial) {
    end_log(true);
    study_->abort_trial(log_name_);
    restart_home();
  } else if (study_ && study_->phase() == StudyPhase::kTraining) {
    end_log(true);
    study_->stop_training();
    restart_home();
  }
}

void ConsoleSession::begin_log(const std::string& name) {
  log_name_ = name;
  log_buf_.clear();
  log_buf_ += "t_s,mode,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,xm1,xm2,xm3,xm4,xm5,xm6,cost,close_gripper,"
              "tcp_x,tcp_y,tcp_z\n";
  meter_.reset();
  lift_.reset();
  recording_ = true;
  lifted_ = false;
}

void ConsoleSession::end_log(bool keep) {
  if (!recording_) return;
  recording_ = false;
  if (!keep || !study_) return;
  const fs::path p = study_->dir() / "logs" / log_name_;
  std::ofstream out(p);
  out << log_buf_;
  if (!out) spdlog::error("console: cannot write trial log {}", p.string());
  log_buf_.clear();
  log_buf_.shrink_to_fit();
}

std::string ConsoleSession::study_error(const std::string& e) {
  if (!e.empty()) last_error_ = e;
  return e;
}

std::string ConsoleSession::handle(const ClientMessage& msg) {
  if (const auto* in = std::get_if<InputMsg>(&msg)) {
    push_browser_input(*in);
    return "";
  }
  last_error_.clear();
  if (std::holds_alternative<AcknowledgeMsg>(msg)) {
    // The loop takes it on its next tick and refuses it while the slave's heartbeat is stale;
    // then the usual resume rules apply (PV: handle back near neutral, then the ramp).
    // snap_: the newest state this session read (the triple buffer has one reader).
    if (snap_.mode != runtime::LoopMode::kSlaveStall && snap_.mode != runtime::LoopMode::kFault)
      return "nothing to acknowledge: the loop is not latched";
    loop_->acknowledge();
    return "";
  }
  if (std::holds_alternative<ResetRobotMsg>(msg)) {
    if (study_ && study_->phase() == StudyPhase::kTrial) return "cannot reset the robot during a trial";
    restart_home();
    return "";
  }
  if (!study_) return "no study folder: start `nudge console --out DIR` to run the protocol";
  StudySession& st = *study_;
  if (const auto* b = std::get_if<StudyBeginMsg>(&msg)) {
    if (auto e = st.begin(b->subject); !e.empty()) return study_error(e);
    rebuild(control::parse_condition(st.current_condition()));
    return "";
  }
  if (const auto* t = std::get_if<TrainingMsg>(&msg)) {
    if (t->start) {
      if (auto e = st.start_training(); !e.empty()) return study_error(e);
      restart_home();
      begin_log(st.trial_log_name(true));
    } else {
      if (auto e = st.stop_training(); !e.empty()) return study_error(e);
      end_log(true);
      restart_home();
    }
    return "";
  }
  if (std::holds_alternative<TrialStartMsg>(msg)) {
    if (auto e = st.start_trial(); !e.empty()) return study_error(e);
    restart_home();
    begin_log(st.trial_log_name(false));
    return "";
  }
  if (std::holds_alternative<TrialStopMsg>(msg)) {
    if (st.phase() != StudyPhase::kTrial) return study_error("no trial in progress");
    end_log(true);
    st.abort_trial(log_name_);
    restart_home();
    return "";
  }
  if (const auto* l = std::get_if<LikertMsg>(&msg)) {
    const std::string before = st.current_condition();
    if (auto e = st.answer_likert(l->condition, l->value); !e.empty()) return study_error(e);
    if (st.phase() == StudyPhase::kReady && st.current_condition() != before)
      rebuild(control::parse_condition(st.current_condition()));
    return "";
  }
  if (const auto* p = std::get_if<PreferenceMsg>(&msg)) return study_error(st.answer_preference(p->condition));
  return "";
}

void ConsoleSession::poll_log() {
  // Lift detected on the snapshot: lift-off ends the metrics (a copy of the meter is taken
  // there), the trial ends once the block has been held for scene.lift_hold_s; a drop during
  // the hold discards the copy. Ticks after the end do not count.
  const double t_snap = snap_.t_ns * 1e-9;
  const bool in_trial = recording_ && study_ && study_->phase() == StudyPhase::kTrial;
  bool lift_off_now = false, held_now = false;
  if (in_trial && !lifted_) {
    const sim::LiftDetector::State before = lift_.state();
    const sim::LiftDetector::State st = lift_.update(t_snap, snap_.object_grasped, snap_.base_T_object.translation().z());
    lift_off_now = before == sim::LiftDetector::State::kDown && st != sim::LiftDetector::State::kDown;
    held_now = st == sim::LiftDetector::State::kHeld;
    lifted_ = held_now;
  }
  bool snapped = false;
  loop_->drain_log([&](const runtime::LogRecord& r) {
    if (!recording_) return;
    const double t = r.t_ns * 1e-9;
    if (lift_off_now && !snapped && t > t_snap) {
      meter_at_lift_ = meter_;
      snapped = true;
    }
    if (held_now && t > t_snap) return;
    if (!r.q.allFinite()) return;
    model::forward_kinematics(model_, r.q, fk_);
    const bool moving = r.qd_command.cwiseAbs().maxCoeff() > 1e-3;
    meter_.add(t, fk_.base_T_tool, moving);
    const Vec3 p = fk_.base_T_tool.translation();
    log_buf_ += fmt::format("{:.4f},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},"
                            "{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{},{:.5f},{:.5f},{:.5f}\n",
                            t, runtime::to_string(r.mode), r.q[0], r.q[1], r.q[2], r.q[3], r.q[4], r.q[5],
                            r.qd_command[0], r.qd_command[1], r.qd_command[2], r.qd_command[3], r.qd_command[4],
                            r.qd_command[5], r.master_x[0], r.master_x[1], r.master_x[2], r.master_x[3],
                            r.master_x[4], r.master_x[5], r.cost, r.close_gripper ? 1 : 0, p.x(), p.y(), p.z());
  });
  if (lift_off_now) {
    if (!snapped) meter_at_lift_ = meter_;
    meter_at_lift_.finish(t_snap);
  }
  if (held_now) {
    const auto res = meter_at_lift_.result();
    end_log(true);
    const std::string log = log_name_;
    if (auto e = study_->finish_trial(res, log); !e.empty()) study_error(e);
    spdlog::info("console: trial done: {} {:.2f} s, {:.3f} m, {:.3f} rad", log, res.time_s, res.length_m,
                 res.angle_rad);
  }
}

std::string ConsoleSession::make_state() {
  loop_->snapshot(snap_);
  poll_log();
  const runtime::LoopSnapshot& s = snap_;
  const JointVec q = s.q.allFinite() ? s.q : opt_.scene.q_home;
  model::forward_kinematics(model_, q, fk_);

  json origins = json::array({json::array({0.0, 0.0, 0.0})});
  json axes = json::array();
  for (const auto& f : fk_.base_T_joint) {
    origins.push_back(vec3_json(f.translation()));
    axes.push_back(vec3_json(f.linear().col(2)));
  }
  origins.push_back(vec3_json(fk_.base_T_flange.translation()));

  // Operator directions n_i in the base frame (as the controller's task sees them).
  control::TaskOutput task;
  view_task_->set_hold(s.object_grasped);
  view_task_->evaluate(control::TaskInput{fk_.base_T_tool, s.base_T_object}, task);
  const Mat3 R = fk_.base_T_tool.linear();
  const int k = static_cast<int>(task.basis.cols());
  const bool shared = cond_.involvement == control::Involvement::kShared;
  const control::CouplingParams& cp = opt_.control.coupling(cond_);
  const control::AxisMap map = control::axis_map_for(opt_.control, cond_);
  const bool vv = cond_.coupling == control::CouplingMode::kVelocityVelocity;
  json dirs = json::array(), lambda = json::array(), cues = json::array(), lmax = json::array(),
       labels = json::array();
  static const char* kShared[] = {"n1", "n2", "n3", "n4", "n5", "n6"};
  static const char* kTele[] = {"vx", "vy", "vz", "ωx", "ωy", "ωz"};
  for (int i = 0; i < k; ++i) {
    const Vec3 v = R * task.basis.col(i).head<3>(), w = R * task.basis.col(i).tail<3>();
    dirs.push_back(json::array({v.x(), v.y(), v.z(), w.x(), w.y(), w.z()}));
    lambda.push_back(finite_or_zero(s.lambda[static_cast<std::size_t>(i)]));
    cues.push_back(finite_or_zero(s.cues[static_cast<std::size_t>(i)]));
    const int axis = map.axis[static_cast<std::size_t>(i)];
    const bool rot = axis >= 3;
    const double full = vv ? (rot ? opt_.rate_rad_s : opt_.rate_m_s) : (rot ? opt_.range_rad : opt_.range_m);
    lmax.push_back(cp.k_lambda[static_cast<std::size_t>(i)] * full);
    labels.push_back(shared ? kShared[i] : kTele[i]);
  }
  json amap = json::array();
  for (int i = 0; i < k; ++i)
    amap.push_back({map.axis[static_cast<std::size_t>(i)], map.sign[static_cast<std::size_t>(i)]});
  json limits = json::array();
  const double qth = opt_.control.common.cost.q_threshold_rad;
  for (int i = 0; i < model_.nq; ++i) {
    const double up = (q[i] - (model_.q_max[i] - qth)) / qth, lo = ((model_.q_min[i] + qth) - q[i]) / qth;
    limits.push_back(std::clamp(std::max(up, lo), 0.0, 1.0));
  }
  const Vec3 d_vec = s.base_T_object.translation() - fk_.base_T_tool.translation();
  // The extra term (table proximity with the physics slave), evaluated here for the view.
  double extra = 0.0;
  if (extra_cost_) {
    JointVec g;
    extra = finite_or_zero(extra_cost_->evaluate(q, g));
  }

  json trial;
  const auto m = meter_.result();
  trial["phase"] = study_ ? to_string(study_->phase()) : (recording_ ? "recording" : "free");
  trial["time"] = m.time_s;
  trial["length"] = m.length_m;
  trial["angle"] = m.angle_rad;
  trial["started"] = meter_.started();
  json study = nullptr;
  if (study_) {
    study = {{"subject", study_->subject()},      {"order", study_->order()},
             {"index", study_->condition_index()}, {"rep", study_->repetition()},
             {"reps", study_->repetitions()},      {"phase", to_string(study_->phase())},
             {"condition", study_->current_condition()}, {"message", study_->message()},
             {"error", last_error_}};
  } else {
    study = {{"subject", ""}, {"order", json::array()}, {"index", 0}, {"rep", 0}, {"reps", 0},
             {"phase", "none"}, {"condition", condition()},
             {"message", "No study folder (--out DIR): free operation."}, {"error", last_error_}};
  }
  json j{{"type", "state"},
         {"seq", ++seq_},
         {"t", s.t_ns * 1e-9},
         {"tick", s.tick},
         {"mode", runtime::to_string(s.mode)},
         {"stall", runtime::to_string(s.stall_reason)},
         {"cond", condition()},
         {"shared", shared},
         {"q", std::vector<double>(q.data(), q.data() + model_.nq)},
         {"origins", origins},
         {"axes", axes},
         {"tool", pose_json(fk_.base_T_tool)},
         {"object", pose_json(s.base_T_object)},
         {"grip", {{"opening", s.gripper_opening_m}, {"close", s.close_gripper}, {"closed", s.gripper_closed},
                   {"grasped", s.object_grasped}}},
         {"d", d_vec.norm()},
         {"dirs", dirs},
         {"lambda", lambda},
         {"lambda_max", lmax},
         {"labels", labels},
         {"axis_map", amap},
         {"cues", cues},
         {"H", finite_or_zero(s.cost)},
         {"extra_cost", extra},
         {"limits", limits},
         {"clutch", s.master.clutch},
         {"master", std::vector<double>(s.master.x.data(), s.master.x.data() + 6)},
         {"wrench", std::vector<double>(s.master_wrench.data(), s.master_wrench.data() + 6)},
         {"task_status", static_cast<int>(s.task_status)},
         {"overruns", s.counters.overruns},
         {"watchdog_trips", s.counters.watchdog_trips},
         {"trial", trial},
         {"study", study}};
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string ConsoleSession::scene_json() const {
  const auto& g = opt_.scene.gripper;
  json conds = json::array();
  for (const auto& c : control::kPaperConditions) conds.push_back(control::to_string(c));
  json j{{"type", "scene"},
         {"object_size", vec3_json(opt_.scene.object.size_m)},
         {"object_rest", pose_json(sim::object_rest_pose(opt_.scene))},
         {"lift_height_m", opt_.scene.lift_height_m},
         {"gripper", {{"tcp_offset_m", g.tcp_offset_m}, {"finger_length_m", g.finger_length_m},
                      {"finger_width_m", g.finger_width_m}, {"finger_thickness_m", g.finger_thickness_m},
                      {"max_opening_m", g.max_opening_m}}},
         {"robot", model_.name},
         {"slave", std::string(slave_->name())},
         {"extra_cost", extra_cost_ != nullptr},
         {"extra_cost_in_loop", extra_cost_in_loop_},
         {"repetitions", study_ ? study_->repetitions() : 0},
         {"conditions", conds}};
  return j.dump();
}

}  // namespace nudge::console
