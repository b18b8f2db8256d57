#pragma once
// Master-device backends behind hw::MasterDevice (the interface lives in
// nudge/hw/master_device.hpp because the runtime module comes first).
//
//   SimMasterDevice    simulated grounded haptic master (control::MasterDynamics, eq. 6),
//                      driven by a hand model (simulated operator) or pushed hand wrenches
//   RemoteInputDevice  samples pushed lock-free from another thread (browser keyboard/
//                      mouse/gamepad via the console's WebSocket thread)
//   SpaceMouseDevice   3Dconnexion SpaceMouse through spacenavd/libspnav (if built)
//   GamepadDevice      game controller through SDL2, rumble as a force-cue display (if built)
//   Vendor adapters    Haption Virtuose / Force Dimension, see docs/devices.md
//
// Lifecycle (configure/activate/deactivate) is non-real-time; read()/write() are
// real-time: backends with blocking I/O run it on their own thread.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "nudge/control/coupling.hpp"
#include "nudge/control/master_dynamics.hpp"
#include "nudge/hw/master_device.hpp"
#include "nudge/runtime/lockfree.hpp"

namespace nudge::devices {

using hw::DeviceCapabilities;
using hw::DeviceConfig;
using hw::MasterDevice;
using hw::MasterSample;
using hw::TimeNs;

// The simulated operator's hand on the simulated master: called in the tick (real-time:
// no allocation, no exceptions) with the handle state, returns the hand wrench τ_h.
class HandModel {
 public:
  virtual ~HandModel() = default;
  virtual Wrench hand_wrench(const control::MasterState& handle, const Wrench& device_tau, TimeNs now_ns) noexcept = 0;
  virtual bool clutch(TimeNs) const noexcept { return false; }
  virtual bool gripper(TimeNs) const noexcept { return false; }
};

// Hand wrench and buttons pushed from another thread (tests, UI sliders).
struct HandInput {
  Wrench tau_h = Wrench::Zero();
  bool clutch = false;
  bool gripper = false;
};

class SimMasterDevice final : public MasterDevice {
 public:
  explicit SimMasterDevice(control::MasterDynamicsParams params = {});
  std::string_view name() const noexcept override { return "sim"; }
  DeviceCapabilities capabilities() const override;
  void configure(const DeviceConfig& config) override;  // uses period_s; options: none
  void activate() override;
  void deactivate() noexcept override;
  bool active() const noexcept override { return active_; }
  // Returns the dynamics' state stamped now_ns.
  bool read(MasterSample& out, TimeNs now_ns) noexcept override;
  // Integrates eq. 6 over one period under τ and the hand wrench (hand model if set, plus
  // the latest pushed HandInput).
  bool write(const Wrench& tau) noexcept override;  // false while not active

  void set_hand_model(HandModel* hand) noexcept { hand_ = hand; }  // non-RT; not owned
  void push_hand_input(const HandInput& in) noexcept { hand_input_.publish(in); }  // one other thread
  void reset(const control::MasterState& s = {}) noexcept { dyn_.reset(s); }
  const control::MasterDynamics& dynamics() const noexcept { return dyn_; }
  const Wrench& last_wrench() const noexcept { return last_tau_; }

 private:
  control::MasterDynamics dyn_;
  HandModel* hand_ = nullptr;
  runtime::TripleBuffer<HandInput> hand_input_;
  HandInput hand_now_;
  Wrench last_tau_ = Wrench::Zero();
  double dt_s_ = 1e-3;
  TimeNs last_now_ns_ = 0;
  bool configured_ = false, active_ = false;
};

// Samples pushed by another thread. read() returns the newest pushed sample with its push
// timestamp, so a silent sender is seen as stale input by the watchdog. write() publishes the
// wrench for the sender (e.g. to draw the cues in the browser).
class RemoteInputDevice final : public MasterDevice {
 public:
  RemoteInputDevice() = default;
  std::string_view name() const noexcept override { return "remote"; }
  DeviceCapabilities capabilities() const override;
  // options: "spring_centred" (true|false, default true), "force_output" (true|false: the
  // sender renders forces, default false). scale/deadband are applied to pushed x and xd.
  void configure(const DeviceConfig& config) override;
  void activate() override;
  void deactivate() noexcept override;
  bool active() const noexcept override { return active_.load(std::memory_order_acquire); }
  bool read(MasterSample& out, TimeNs now_ns) noexcept override;
  bool write(const Wrench& tau) noexcept override {
    wrench_out_.publish(tau);
    return active();
  }

  // From ONE producer thread. If sample.t_ns == 0 it is stamped with steady_now_ns().
  // Ignored (returns false) unless active.
  bool push(MasterSample sample) noexcept;
  // From ONE consumer thread: the newest wrench written by the loop.
  bool latest_wrench(Wrench& out) noexcept { return wrench_out_.read(out); }
  std::uint64_t pushes() const noexcept { return pushes_.load(std::memory_order_relaxed); }

 private:
  runtime::TripleBuffer<MasterSample> in_;
  runtime::TripleBuffer<Wrench> wrench_out_;
  MasterSample current_;
  DeviceConfig cfg_;
  DeviceCapabilities caps_;
  std::atomic<bool> active_{false};
  std::atomic<std::uint64_t> pushes_{0};
};

// Maps raw device axes (deflection) to x_M/ẋ_M with deadband, scale, position or rate mode
// and a first-order velocity filter. Shared by the spring-centred backends; real-time safe.
class AxisShaper {
 public:
  void configure(const DeviceConfig& cfg, const Vec6& x_min, const Vec6& x_max);
  // raw: device units per master axis (already permuted/signed). dt: since the previous call.
  void update(const Vec6& raw, double dt_s, Vec6& x, Vec6& xd) noexcept;
  void reset() noexcept;

 private:
  DeviceConfig cfg_;
  Vec6 x_min_ = Vec6::Constant(-1), x_max_ = Vec6::Constant(1);
  Vec6 x_ = Vec6::Zero(), xd_ = Vec6::Zero(), prev_pos_ = Vec6::Zero();
  bool first_ = true;
};
// Deadband that keeps the output continuous: 0 inside |v| <= d, v − sign(v)·d outside.
double apply_deadband(double v, double d) noexcept;

// True when the backend was compiled in.
bool have_spacemouse() noexcept;
bool have_gamepad() noexcept;
bool have_ros2_device() noexcept;  // "ros2": a ROS 2 haptic driver over DDS (ros2/ros2_device.hpp)

// SpaceMouse via libspnav (spacenavd's AF_UNIX socket). A reader thread waits on the
// socket and publishes the 6 axes and buttons; read() takes the newest. The sample is
// re-stamped every ~2 ms while the daemon connection is healthy (spacenavd sends events
// only on change), so a dead daemon shows up as stale input.
// Axes: spacenavd reports (x right, y up, z towards the user; rx, ry, rz about them) in
// counts (about ±350 full deflection); default map: master x = −z, y = −x, z = y,
// rx = −rz, ry = −rx, rz = ry. Options (docs/devices.md): "axis_map" (6 comma-separated
// signed 1-based source indices, default "-3,-1,2,-6,-4,5"), "clutch_button" (default 0),
// "gripper_button" (default 1), "socket" (spacenavd's socket path; default: $SPNAV_SOCKET,
// else /var/run/spnav.sock).
// Scale default 0.1 m / 350 counts.
class SpaceMouseDevice;
// Game controller via SDL2 joystick API (SDL_INIT_JOYSTICK only). Reader thread polls at
// ~1 kHz; write() sets the rumble intensity from |f| (rumble_full_N maps to full strength).
// Options: "index" (joystick index, default 0), "axis_map" (6 signed 1-based SDL axis indices,
// 0 = unused; default "-2,-1,-4,0,0,-3" for an XInput-layout pad: left stick → x,y; right
// stick → z, rz), "clutch_button" (default 4, LB), "gripper_button" (default 0, A),
// "rumble_full_N" (default 20).
class GamepadDevice;

// "sim", "remote", "spacemouse", "gamepad", "virtuose", "dhd", "ros2". Throws std::invalid_argument for an unknown
// name and std::runtime_error for a backend not compiled in. Not yet configured.
std::unique_ptr<MasterDevice> make_master_device(std::string_view kind);
std::vector<std::string> available_backends();

}  // namespace nudge::devices
