#include "nudge/console/session.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nudge::console {

namespace fs = std::filesystem;

namespace {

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

ViewOptions view_options(const SessionOptions& o) {
  ViewOptions v;
  v.control = o.control;
  v.scene = o.scene;
  v.range_m = o.range_m;
  v.range_rad = o.range_rad;
  v.rate_m_s = o.rate_m_s;
  v.rate_rad_s = o.rate_rad_s;
  return v;
}

}  // namespace

ConsoleSession::ConsoleSession(SessionOptions options, std::unique_ptr<hw::Slave> slave,
                               std::unique_ptr<control::CostTerm> extra_cost)
    : opt_(std::move(options)),
      slave_(std::move(slave)),
      extra_cost_(std::move(extra_cost)),
      view_(view_options(opt_), sim::scene_robot(opt_.scene)),
      recorder_(opt_.scene, sim::scene_robot(opt_.scene)) {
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
      // The page's hand forces age like the page's handle samples: the same watchdog.
      auto d = std::make_unique<PushedHandDevice>();
      pushed_ = d.get();
      sim_master_ = &d->sim();
      device_ = std::move(d);
      loop_cfg_.watchdog_timeout_s = opt_.browser_watchdog_s;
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
  rebuild(cond_);
}

ConsoleSession::~ConsoleSession() {
  if (loop_) loop_->stop();
  if (device_) device_->deactivate();
}

void ConsoleSession::rebuild(const control::Condition& c) {
  if (loop_) {
    loop_->stop();
    drain_to_tap();
  }
  loop_.reset();
  cond_ = c;
  controller_ = std::make_unique<control::Controller>(control::make_controller(model_, opt_.control, c));
  view_.set_condition(c);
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
  drain_to_tap();
  slave_->reset(opt_.scene.q_home, sim::object_rest_pose(opt_.scene));
  controller_->set_hold(false);
  loop_->reset();
  if (sim_master_) sim_master_->reset();
  x_.setZero();
  x_prev_.setZero();
  loop_->drain_log([](const runtime::LogRecord&) {});
  // A robot stopped from a page stays stopped across a restart, until the commander resumes.
  loop_->submit(runtime::LoopCommand{stopped_by_ != 0});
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

  if (pushed_) {
    // Hand wrench that would hold the simulated handle at the same deflection (PV, against
    // the centring spring) or move it at the same rate (VV, against the damping).
    const control::CouplingParams& p = opt_.control.coupling(cond_);
    const control::MasterDynamicsParams& dp = sim_master_->dynamics().params();
    devices::HandInput h;
    for (int i = 0; i < 6; ++i)
      h.tau_h[i] = vv ? a[i] * rate[i] * (p.b_damping[i] + dp.viscous[i]) : a[i] * range[i] * p.k_spring[i];
    h.clutch = m.clutch;
    h.gripper = m.gripper_close;
    pushed_->push(h);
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

void ConsoleSession::end_log(bool keep) { recorder_.end(keep, study_ ? study_->dir() / "logs" : fs::path()); }

void ConsoleSession::abort_recording() {
  if (study_ && study_->phase() == StudyPhase::kTrial) {
    end_log(true);
    study_->abort_trial(recorder_.log_name());
  } else if (study_ && study_->phase() == StudyPhase::kTraining) {
    end_log(true);
    study_->stop_training();
  }
}

void ConsoleSession::commander_left() {
  InputMsg neutral;
  push_browser_input(neutral);
  const bool running = study_ && (study_->phase() == StudyPhase::kTrial || study_->phase() == StudyPhase::kTraining);
  abort_recording();
  if (running) restart_home();
}

void ConsoleSession::stop(std::uint64_t client) {
  stopped_by_ = client == 0 ? ~std::uint64_t{0} : client;
  loop_->submit(runtime::LoopCommand{true});  // brakes to rest, resume rules apply on release
  abort_recording();                           // the robot stays where it stopped
}

std::string ConsoleSession::study_error(const std::string& e) {
  if (!e.empty()) last_error_ = e;
  return e;
}

std::string ConsoleSession::handle(const ClientMessage& msg, std::uint64_t from) {
  if (const auto* in = std::get_if<InputMsg>(&msg)) {
    push_browser_input(*in);
    return "";
  }
  if (std::holds_alternative<StopMsg>(msg)) {
    stop(from);
    return "";
  }
  last_error_.clear();
  if (std::holds_alternative<ResumeMsg>(msg)) {
    if (stopped_by_ == 0) return "nothing to resume: the robot was not stopped from a page";
    stopped_by_ = 0;
    loop_->submit(runtime::LoopCommand{false});  // then the usual resume rules (PV: neutral handle, ramp)
    return "";
  }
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
  const bool starts_motion = std::holds_alternative<TrialStartMsg>(msg) ||
                             (std::holds_alternative<TrainingMsg>(msg) && std::get<TrainingMsg>(msg).start);
  if (starts_motion && stopped_by_ != 0) return study_error("the robot was stopped from a page: resume first");
  if (const auto* b = std::get_if<StudyBeginMsg>(&msg)) {
    if (auto e = st.begin(b->subject); !e.empty()) return study_error(e);
    rebuild(control::parse_condition(st.current_condition()));
    return "";
  }
  if (const auto* t = std::get_if<TrainingMsg>(&msg)) {
    if (t->start) {
      if (auto e = st.start_training(); !e.empty()) return study_error(e);
      restart_home();
      recorder_.begin(st.trial_log_name(true));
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
    recorder_.begin(st.trial_log_name(false));
    return "";
  }
  if (std::holds_alternative<TrialStopMsg>(msg)) {
    if (st.phase() != StudyPhase::kTrial) return study_error("no trial in progress");
    end_log(true);
    st.abort_trial(recorder_.log_name());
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

void ConsoleSession::tap_record(const runtime::LogRecord& r) {
  if (rebase_) {  // a new run of the loop: its count starts again, this one goes on
    tick_offset_ = next_tick_ - r.tick;
    rebase_ = false;
  }
  const std::uint64_t tick = tick_offset_ + r.tick;
  next_tick_ = tick + 1;
  tap_(r, tick);
}

void ConsoleSession::drain_to_tap() {
  if (tap_) loop_->drain_log([this](const runtime::LogRecord& r) { tap_record(r); });
  rebase_ = true;
}

void ConsoleSession::stop_loop() {
  loop_->stop();
  drain_to_tap();
}

void ConsoleSession::service() {
  loop_->snapshot(snap_);
  poll_log();
}

void ConsoleSession::poll_log() {
  const bool in_trial = study_ && study_->phase() == StudyPhase::kTrial;
  TrialMetricsResult res;
  TrialRecorder::RecordSink sink;
  if (tap_) sink = [this](const runtime::LogRecord& r) { tap_record(r); };
  if (recorder_.poll(snap_, in_trial, *loop_, res, sink)) {
    end_log(true);
    const std::string log = recorder_.log_name();
    if (auto e = study_->finish_trial(res, log); !e.empty()) study_error(e);
    spdlog::info("console: trial done: {} {:.2f} s, {:.3f} m, {:.3f} rad", log, res.time_s, res.length_m,
                 res.angle_rad);
  }
}

std::string ConsoleSession::make_state() {
  loop_->snapshot(snap_);
  poll_log();
  ViewInputs in;
  in.study = study_.get();
  in.meter = &recorder_.meter();
  in.recording = recorder_.recording();
  in.extra_cost = extra_cost_.get();
  in.error = last_error_;
  in.stopped_by = stopped_by_;
  return view_.state_json(snap_, in);
}

std::string ConsoleSession::scene_json() const {
  return view_.scene_json(slave_->name(), extra_cost_ != nullptr, extra_cost_in_loop_, study_ ? study_->repetitions() : 0);
}

}  // namespace nudge::console
