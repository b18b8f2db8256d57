// Game-controller backend: SDL2 joystick API on an I/O thread (SDL calls stay on the
// thread that initialised the subsystem); rumble shows the force cue's magnitude.
#include "nudge/devices/gamepad.hpp"

#include <SDL.h>

#include <atomic>
#include <cmath>
#include <future>
#include <stdexcept>
#include <thread>

#include "nudge/runtime/loop.hpp"
#include "options.hpp"

namespace nudge::devices {

struct GamepadDevice::Impl {
  DeviceConfig cfg;
  std::array<int, 6> axis_map{-2, -1, -4, 0, 0, -3};
  int index = 0, clutch_button = 4, gripper_button = 0;
  double rumble_full_N = 20.0;
  bool configured = false;
  AxisShaper shaper;
  DeviceCapabilities caps;

  runtime::TripleBuffer<MasterSample> samples;
  runtime::TripleBuffer<Wrench> wrench_in;
  MasterSample current;
  std::thread io;
  std::atomic<bool> active{false}, stop{false};
  std::atomic<double> last_rumble{0.0};
  std::atomic<std::uint64_t> rumble_calls{0}, polls{0};

  void run(std::promise<void> ready) noexcept;
};

GamepadDevice::GamepadDevice() : impl_(std::make_unique<Impl>()) { impl_->cfg = default_config(); }

DeviceConfig GamepadDevice::default_config() const {
  DeviceConfig d;
  d.scale = Vec6::Constant(0.1);  // 0.1 m at full stick deflection
  d.scale.tail<3>().setConstant(0.5);  // 0.5 rad
  d.deadband = Vec6::Constant(0.08);  // sticks rest within a few % of centre
  return d;
}

GamepadDevice::~GamepadDevice() { deactivate(); }

DeviceCapabilities GamepadDevice::capabilities() const {
  DeviceCapabilities c;
  c.name = "game controller (SDL2)";
  c.spring_centred = true;
  c.has_vibration = true;
  Vec6 full = impl_->cfg.scale.cwiseAbs() * 1.01;
  if (impl_->cfg.rate_mode) full = Vec6::Constant(1.0);
  c.x_min = -full.cwiseMax(1e-6);
  c.x_max = full.cwiseMax(1e-6);
  c.nominal_rate_hz = 1000.0;
  return c;
}

void GamepadDevice::configure(const DeviceConfig& config) {
  if (impl_->active) throw std::logic_error("GamepadDevice: deactivate before configure");
  detail::check_common(config);
  detail::check_known(config, "gamepad", {"index", "axis_map", "clutch_button", "gripper_button", "rumble_full_N"});
  impl_->index = detail::get_int(config, "index", 0, 0, 63);
  impl_->axis_map = detail::get_axis_map(config, "axis_map", "-2,-1,-4,0,0,-3", 32);
  impl_->clutch_button = detail::get_int(config, "clutch_button", 4, -1, 63);
  impl_->gripper_button = detail::get_int(config, "gripper_button", 0, -1, 63);
  impl_->rumble_full_N = detail::get_double(config, "rumble_full_N", 20.0, 1e-3, 1e4);
  impl_->cfg = config;
  impl_->caps = capabilities();
  impl_->shaper.configure(config, impl_->caps.x_min, impl_->caps.x_max);
  impl_->configured = true;
}

void GamepadDevice::activate() {
  if (!impl_->configured) throw std::logic_error("GamepadDevice: configure() before activate()");
  if (impl_->active) return;
  impl_->stop = false;
  impl_->shaper.reset();
  impl_->current = MasterSample{};
  std::promise<void> ready;
  auto fut = ready.get_future();
  impl_->io = std::thread([this, p = std::move(ready)]() mutable { impl_->run(std::move(p)); });
  try {
    fut.get();  // rethrows the I/O thread's setup error
  } catch (...) {
    impl_->io.join();
    throw;
  }
  impl_->active = true;
}

void GamepadDevice::deactivate() noexcept {
  impl_->stop = true;
  if (impl_->io.joinable()) impl_->io.join();
  impl_->active = false;
}

bool GamepadDevice::active() const noexcept { return impl_->active; }

bool GamepadDevice::read(MasterSample& out, TimeNs) noexcept {
  if (!impl_->active.load(std::memory_order_acquire)) return false;
  impl_->samples.read(impl_->current);
  out = impl_->current;
  return true;
}

bool GamepadDevice::write(const Wrench& tau) noexcept {
  if (!impl_->active.load(std::memory_order_acquire)) return false;
  impl_->wrench_in.publish(tau);
  return true;
}

double GamepadDevice::last_rumble() const noexcept { return impl_->last_rumble; }
std::uint64_t GamepadDevice::rumble_calls() const noexcept { return impl_->rumble_calls; }
std::uint64_t GamepadDevice::polls() const noexcept { return impl_->polls; }

void GamepadDevice::Impl::run(std::promise<void> ready) noexcept {
  SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
  if (SDL_InitSubSystem(SDL_INIT_JOYSTICK) != 0) {
    ready.set_exception(std::make_exception_ptr(
        std::runtime_error(std::string("GamepadDevice: SDL_INIT_JOYSTICK failed: ") + SDL_GetError())));
    return;
  }
  SDL_JoystickUpdate();
  SDL_Joystick* js = index < SDL_NumJoysticks() ? SDL_JoystickOpen(index) : nullptr;
  if (!js) {
    const int n = SDL_NumJoysticks();
    SDL_QuitSubSystem(SDL_INIT_JOYSTICK);
    ready.set_exception(std::make_exception_ptr(std::runtime_error(
        "GamepadDevice: no joystick at index " + std::to_string(index) + " (" + std::to_string(n) + " found)")));
    return;
  }
  const int naxes = SDL_JoystickNumAxes(js), nbuttons = SDL_JoystickNumButtons(js);
  for (int src : axis_map)
    if (std::abs(src) > naxes) {
      SDL_JoystickClose(js);
      SDL_QuitSubSystem(SDL_INIT_JOYSTICK);
      ready.set_exception(std::make_exception_ptr(std::runtime_error(
          "GamepadDevice: axis_map uses axis " + std::to_string(std::abs(src)) + " but the joystick has " +
          std::to_string(naxes))));
      return;
    }
  ready.set_value();

  TimeNs last = runtime::steady_now_ns(), next = last;
  std::uint16_t rumble_sent = 0;
  TimeNs rumble_refresh = 0;
  Wrench tau = Wrench::Zero();
  while (!stop.load(std::memory_order_acquire)) {
    next += 1'000'000;  // ~1 kHz polling
    const TimeNs now0 = runtime::steady_now_ns();
    if (next < now0) next = now0;
    std::this_thread::sleep_for(std::chrono::nanoseconds(next - now0));
    SDL_JoystickUpdate();
    polls.fetch_add(1, std::memory_order_relaxed);
    const bool attached = SDL_JoystickGetAttached(js) == SDL_TRUE;
    const TimeNs now = runtime::steady_now_ns();
    Vec6 mapped;
    for (int j = 0; j < 6; ++j) {
      const int src = axis_map[static_cast<std::size_t>(j)];
      const double v = src == 0 ? 0.0 : SDL_JoystickGetAxis(js, std::abs(src) - 1) / 32767.0;
      mapped[j] = src > 0 ? v : -v;
    }
    std::uint32_t bits = 0;
    for (int b = 0; b < nbuttons && b < 32; ++b)
      if (SDL_JoystickGetButton(js, b)) bits |= 1u << b;
    MasterSample& s = samples.write_slot();
    shaper.update(mapped, static_cast<double>(now - last) * 1e-9, s.x, s.xd);
    last = now;
    s.buttons = bits;
    s.clutch = clutch_button >= 0 && clutch_button < 32 && ((bits >> clutch_button) & 1u);
    s.gripper = gripper_button >= 0 && gripper_button < 32 && ((bits >> gripper_button) & 1u);
    s.valid = attached;
    if (attached) s.t_ns = now;  // an unplugged pad stops the stamps: the watchdog trips
    samples.publish();

    // Rumble: strength from the cue force |f|, refreshed every 100 ms (SDL rumble has a duration).
    wrench_in.read(tau);
    const double f = tau.allFinite() ? tau.head<3>().norm() : 0.0;
    const double strength = std::min(1.0, f / rumble_full_N);
    const auto level = static_cast<std::uint16_t>(std::lround(strength * 65535.0));
    if (level != rumble_sent || now >= rumble_refresh) {
      SDL_JoystickRumble(js, level, level, 200);
      rumble_sent = level;
      rumble_refresh = now + 100'000'000;
      last_rumble.store(strength, std::memory_order_relaxed);
      rumble_calls.fetch_add(1, std::memory_order_relaxed);
    }
  }
  SDL_JoystickRumble(js, 0, 0, 0);
  SDL_JoystickClose(js);
  SDL_QuitSubSystem(SDL_INIT_JOYSTICK);
}

}  // namespace nudge::devices
