#include <cmath>
#include <numbers>
#include <stdexcept>

#include "nudge/devices/backends.hpp"
#include "nudge/devices/vendor.hpp"
#include "nudge/runtime/loop.hpp"
#include "options.hpp"
#if NUDGE_DEVICES_HAVE_SPNAV
#include "nudge/devices/spacemouse.hpp"
#endif
#if NUDGE_DEVICES_HAVE_SDL2
#include "nudge/devices/gamepad.hpp"
#endif
#if NUDGE_DEVICES_HAVE_ROS2
#include "nudge/ros2/ros2_device.hpp"
#endif

namespace nudge::devices {

double apply_deadband(double v, double d) noexcept {
  if (std::abs(v) <= d) return 0.0;
  return v - std::copysign(d, v);
}

// ---------------------------------------------------------------------------- AxisShaper

void AxisShaper::configure(const DeviceConfig& cfg, const Vec6& x_min, const Vec6& x_max) {
  detail::check_common(cfg);
  if (!((x_min.array() < x_max.array()).all())) throw std::invalid_argument("AxisShaper: x_min must be < x_max");
  cfg_ = cfg;
  x_min_ = x_min;
  x_max_ = x_max;
  reset();
}

void AxisShaper::reset() noexcept {
  x_.setZero();
  xd_.setZero();
  prev_pos_.setZero();
  first_ = true;
}

void AxisShaper::update(const Vec6& raw, double dt_s, Vec6& x, Vec6& xd) noexcept {
  Vec6 v;
  for (int i = 0; i < 6; ++i) v[i] = cfg_.scale[i] * apply_deadband(std::isfinite(raw[i]) ? raw[i] : 0.0, cfg_.deadband[i]);
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) dt_s = cfg_.period_s;
  if (cfg_.rate_mode) {
    xd_ = v;
    x_ = (x_ + v * dt_s).cwiseMax(x_min_).cwiseMin(x_max_);
  } else {
    const Vec6 pos = v.cwiseMax(x_min_).cwiseMin(x_max_);
    if (first_) {
      xd_.setZero();
    } else {
      // First-order low-pass of the finite difference (the raw difference is noisy).
      const double tau = 1.0 / (2.0 * std::numbers::pi * cfg_.velocity_filter_hz);
      const double a = dt_s / (dt_s + tau);
      xd_ += a * ((pos - prev_pos_) / dt_s - xd_);
    }
    prev_pos_ = pos;
    x_ = pos;
  }
  first_ = false;
  x = x_;
  xd = xd_;
}

// ---------------------------------------------------------------------------- SimMasterDevice

SimMasterDevice::SimMasterDevice(control::MasterDynamicsParams params) : dyn_(params) {}

DeviceCapabilities SimMasterDevice::capabilities() const {
  DeviceCapabilities c;
  c.name = "simulated grounded haptic master (eq. 6)";
  c.has_force_output = true;
  c.max_force_N = 30.0;  // Virtuose 6D
  c.max_torque_Nm = 3.0;
  const auto& p = dyn_.params();
  c.x_min << -p.workspace_radius_m, -p.workspace_radius_m, -p.workspace_radius_m, -p.rotation_limit_rad,
      -p.rotation_limit_rad, -p.rotation_limit_rad;
  c.x_max = -c.x_min;
  c.nominal_rate_hz = 1.0 / dt_s_;
  return c;
}

void SimMasterDevice::configure(const DeviceConfig& config) {
  detail::check_common(config);
  detail::check_known(config, "sim", {});
  dt_s_ = config.period_s;
  configured_ = true;
}

void SimMasterDevice::activate() {
  if (!configured_) throw std::logic_error("SimMasterDevice: configure() before activate()");
  active_ = true;
}

void SimMasterDevice::deactivate() noexcept { active_ = false; }

bool SimMasterDevice::read(MasterSample& out, TimeNs now_ns) noexcept {
  last_now_ns_ = now_ns;
  hand_input_.read(hand_now_);
  const auto& s = dyn_.state();
  out.t_ns = now_ns;
  out.x = s.x;
  out.xd = s.xd;
  out.clutch = hand_now_.clutch || (hand_ && hand_->clutch(now_ns));
  out.gripper = hand_now_.gripper || (hand_ && hand_->gripper(now_ns));
  out.buttons = (out.clutch ? 1u : 0u) | (out.gripper ? 2u : 0u);
  out.valid = active_;
  return active_;
}

bool SimMasterDevice::write(const Wrench& tau) noexcept {
  last_tau_ = tau;
  if (!active_) return false;
  Wrench tau_h = hand_now_.tau_h;
  if (hand_) tau_h += hand_->hand_wrench(dyn_.state(), tau, last_now_ns_);
  dyn_.set_clutch(hand_now_.clutch || (hand_ && hand_->clutch(last_now_ns_)));
  dyn_.step(tau, tau_h, dt_s_);
  return true;
}

// ---------------------------------------------------------------------------- RemoteInputDevice

DeviceCapabilities RemoteInputDevice::capabilities() const { return caps_; }

void RemoteInputDevice::configure(const DeviceConfig& config) {
  detail::check_common(config);
  detail::check_known(config, "remote", {"spring_centred", "force_output", "rate_hz"});
  cfg_ = config;
  caps_ = DeviceCapabilities{};
  caps_.name = "remote input (pushed samples)";
  caps_.spring_centred = detail::get_bool(config, "spring_centred", true);
  caps_.has_force_output = detail::get_bool(config, "force_output", false);
  caps_.nominal_rate_hz = detail::get_double(config, "rate_hz", 60.0, 1.0, 10000.0);
}

void RemoteInputDevice::activate() {
  current_ = MasterSample{};
  active_.store(true, std::memory_order_release);
}

void RemoteInputDevice::deactivate() noexcept { active_.store(false, std::memory_order_release); }

bool RemoteInputDevice::push(MasterSample s) noexcept {
  if (!active()) return false;
  if (s.t_ns == 0) s.t_ns = runtime::steady_now_ns();
  for (int i = 0; i < 6; ++i) {
    s.x[i] = cfg_.scale[i] * apply_deadband(s.x[i], cfg_.deadband[i]);
    s.xd[i] = cfg_.scale[i] * s.xd[i];
  }
  in_.publish(s);
  pushes_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

bool RemoteInputDevice::read(MasterSample& out, TimeNs) noexcept {
  if (!active()) return false;
  in_.read(current_);
  out = current_;
  return true;
}

// ---------------------------------------------------------------------------- factory

bool have_virtuose() noexcept { return NUDGE_DEVICES_HAVE_VIRTUOSE != 0; }
bool have_dhd() noexcept { return NUDGE_DEVICES_HAVE_DHD != 0; }
#if !NUDGE_DEVICES_HAVE_VIRTUOSE
std::unique_ptr<hw::MasterDevice> make_virtuose_device() {
  throw std::runtime_error("device 'virtuose': nudge was built without Haption's VirtuoseAPI (docs/devices.md)");
}
#endif
#if !NUDGE_DEVICES_HAVE_DHD
std::unique_ptr<hw::MasterDevice> make_dhd_device() {
  throw std::runtime_error("device 'dhd': nudge was built without the Force Dimension SDK (docs/devices.md)");
}
#endif

bool have_spacemouse() noexcept { return NUDGE_DEVICES_HAVE_SPNAV != 0; }
bool have_gamepad() noexcept { return NUDGE_DEVICES_HAVE_SDL2 != 0; }
bool have_ros2_device() noexcept { return NUDGE_DEVICES_HAVE_ROS2 != 0; }

std::vector<std::string> available_backends() {
  std::vector<std::string> v{"sim", "remote"};
  if (have_spacemouse()) v.push_back("spacemouse");
  if (have_gamepad()) v.push_back("gamepad");
  if (have_virtuose()) v.push_back("virtuose");
  if (have_dhd()) v.push_back("dhd");
  if (have_ros2_device()) v.push_back("ros2");
  return v;
}

std::unique_ptr<MasterDevice> make_master_device(std::string_view kind) {
  if (kind == "sim") return std::make_unique<SimMasterDevice>();
  if (kind == "remote") return std::make_unique<RemoteInputDevice>();
  if (kind == "spacemouse") {
#if NUDGE_DEVICES_HAVE_SPNAV
    return std::make_unique<SpaceMouseDevice>();
#else
    throw std::runtime_error("device 'spacemouse': nudge was built without libspnav (install libspnav-dev)");
#endif
  }
  if (kind == "gamepad") {
#if NUDGE_DEVICES_HAVE_SDL2
    return std::make_unique<GamepadDevice>();
#else
    throw std::runtime_error("device 'gamepad': nudge was built without SDL2 (install libsdl2-dev)");
#endif
  }
  if (kind == "virtuose") return make_virtuose_device();
  if (kind == "dhd") return make_dhd_device();
  if (kind == "ros2") {
#if NUDGE_DEVICES_HAVE_ROS2
    return std::make_unique<ros2::Ros2Device>();
#else
    throw std::runtime_error(
        "device 'ros2': nudge was built without the ros2 module (needs Cyclone DDS: cyclonedds-dev)");
#endif
  }
  throw std::invalid_argument("unknown master device '" + std::string(kind) +
                              "' (known: sim, remote, spacemouse, gamepad, virtuose, dhd, ros2)");
}

}  // namespace nudge::devices
