#pragma once
// What `nudge console` runs behind the WebSocket server: the slave, the master device, the
// controller of the current condition and the runtime's 1 kHz ControlLoop on its own
// thread, plus the study protocol. All methods are called from the server thread only; they
// never wait on the loop (the loop hands over snapshots and log records lock-free), except
// when a trial or condition change restarts it.
//
// One job per file: this one runs the session (devices, loop, the operator's input, the
// study messages); state_view.hpp builds what the page shows; trial_recorder.hpp records
// a trial's log and metrics.
//
// Every input ages out: the loop's watchdog stops the robot when the newest master sample
// is older than its timeout, for every device (the browser's handle, the simulated master
// driven by pushed hand forces: PushedHandDevice, the local hardware devices).
#include <cstdint>
#include <functional>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "nudge/console/protocol.hpp"
#include "nudge/console/pushed_hand_device.hpp"
#include "nudge/console/state_view.hpp"
#include "nudge/console/study.hpp"
#include "nudge/console/trial_recorder.hpp"
#include "nudge/control/condition.hpp"
#include "nudge/control/cost.hpp"
#include "nudge/devices/backends.hpp"
#include "nudge/hw/slave.hpp"
#include "nudge/model/model.hpp"
#include "nudge/runtime/loop.hpp"
#include "nudge/sim/scene.hpp"

namespace nudge::console {

enum class InputKind {
  kBrowser,   // the browser's keyboard/mouse axes are the handle (RemoteInputDevice)
  kSim,       // the browser's axes push on a simulated haptic master (eq. 6) as hand forces
  kHardware,  // a local device (spacemouse, gamepad); the browser only runs the protocol
};

struct SessionOptions {
  InputKind input = InputKind::kBrowser;
  std::string hardware_device;                     // "spacemouse" | "gamepad" for kHardware
  std::optional<std::filesystem::path> study_dir;  // no study protocol when empty
  std::uint64_t seed = 2018;
  int repetitions = 2;                             // recorded trials per condition (paper: 2)
  std::string condition = "S+VV";                  // before / without a study
  // Browser samples (handle samples or hand forces) arrive at ~100 Hz over a network: a
  // longer watchdog than a local device.
  double browser_watchdog_s = 0.25;
  // Browser handle: full key deflection = this handle displacement (PV) or rate (VV).
  double range_m = 0.06, range_rad = 0.35;
  double rate_m_s = 0.12, rate_rad_s = 0.5;
  control::ControlSettings control = control::default_control_settings();
  sim::Scene scene = sim::default_scene();
};

class ConsoleSession {
 public:
  // Takes the slave (kinematic or physics); builds device, controller and loop and starts
  // the loop. Throws on a setup error. `extra_cost` (optional, e.g. the physics module's
  // table-proximity term with the MuJoCo slave) joins the joint-limit cost H(q) and its
  // cues, as in the study runner; it must be real-time safe (called in the 1 kHz tick).
  ConsoleSession(SessionOptions options, std::unique_ptr<hw::Slave> slave,
                 std::unique_ptr<control::CostTerm> extra_cost = nullptr);
  ~ConsoleSession();
  ConsoleSession(const ConsoleSession&) = delete;
  ConsoleSession& operator=(const ConsoleSession&) = delete;

  // A validated message from the commander (StopMsg: from any client, `from`). Returns ""
  // or an error for the operator.
  std::string handle(const ClientMessage& m, std::uint64_t from = 0);
  // Stop pressed by a client (any): the robot brakes to rest and stays stopped, a running
  // trial or training run is aborted, until the commander resumes (ResumeMsg).
  void stop(std::uint64_t client);
  std::uint64_t stopped_by() const noexcept { return stopped_by_; }
  // The commander left: neutral input, stop any running trial (aborted) or training.
  void commander_left();
  // Drains the loop's log, advances the trial, and returns the state JSON.
  std::string make_state();
  // Static description sent once per connection (table, block, gripper, conditions).
  std::string scene_json() const;
  // Every record of the loop's log, in order, with a tick number that runs on over the
  // loop's restarts (a trial start, a reset, a condition change: each restarts the loop's
  // own count), for `nudge console --record`. Called on the session's thread (the server's)
  // from make_state, service and the handlers that restart the loop; flush_log at exit.
  using LogTap = std::function<void(const runtime::LogRecord&, std::uint64_t tick)>;
  void set_log_tap(LogTap tap) { tap_ = std::move(tap); }
  // While no page is connected nothing calls make_state: the server calls this at the state
  // rate instead, so that the log is drained (no record lost to a full ring) and the trial
  // logic sees the loop as with a page.
  void service();
  // At exit, once the server has stopped: stops the loop (as the destructor would) and hands
  // the records still in the ring to the tap, so that the loop's tick count and the tap's
  // agree. Nothing may be called after it but the accessors and the destructor.
  void stop_loop();

  std::string condition() const { return control::to_string(cond_); }
  const StudySession* study() const { return study_.get(); }
  const TrialRecorder& recorder() const { return recorder_; }
  runtime::LoopSnapshot last_snapshot() const { return snap_; }
  runtime::LoopTimingReport timing() const;
  std::string_view slave_name() const { return slave_->name(); }
  bool has_extra_cost() const { return extra_cost_ != nullptr; }
  // Whether the 1 kHz loop itself adds the extra cost to H and the cues (needs the runtime's
  // ControlLoop::set_extra_cost); otherwise the term is evaluated for the view only.
  bool extra_cost_in_loop() const { return extra_cost_in_loop_; }

 private:
  void rebuild(const control::Condition& c);  // new controller + loop for condition c, robot home
  void restart_home();                        // same condition, robot home
  void push_browser_input(const InputMsg& m);
  void poll_log();
  void tap_record(const runtime::LogRecord& r);
  void drain_to_tap();  // before the loop is reset or replaced: its last records to the tap
  void end_log(bool keep);
  void abort_recording();                     // a running trial aborted / training stopped
  std::string study_error(const std::string& e);

  SessionOptions opt_;
  model::Model model_;
  std::unique_ptr<hw::Slave> slave_;
  std::unique_ptr<control::CostTerm> extra_cost_;
  bool extra_cost_in_loop_ = false, extra_cost_in_loop_warned_ = false;
  std::unique_ptr<hw::MasterDevice> device_;
  devices::RemoteInputDevice* remote_ = nullptr;
  PushedHandDevice* pushed_ = nullptr;        // --device sim: the hand forces, aged by their pushes
  devices::SimMasterDevice* sim_master_ = nullptr;
  control::Condition cond_;
  std::unique_ptr<control::Controller> controller_;
  std::unique_ptr<runtime::ControlLoop> loop_;
  runtime::LoopConfig loop_cfg_;
  runtime::LoopSnapshot snap_;
  StateView view_;
  TrialRecorder recorder_;
  // Browser handle integration.
  Vec6 x_ = Vec6::Zero(), x_prev_ = Vec6::Zero();
  hw::TimeNs last_input_ns_ = 0;
  std::unique_ptr<StudySession> study_;
  std::string last_error_;
  std::uint64_t stopped_by_ = 0;
  LogTap tap_;
  std::uint64_t tick_offset_ = 0, next_tick_ = 0;
  bool rebase_ = true;  // the next record starts a new run of the loop's own tick count
};

}  // namespace nudge::console
