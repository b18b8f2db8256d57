// Game controller through SDL2 with a virtual joystick (SDL_JoystickAttachVirtualEx):
// axes and buttons in, rumble out. SDL_INIT_JOYSTICK only, no video.
#include <SDL.h>
#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <chrono>
#include <thread>

#include "nudge/devices/gamepad.hpp"

using namespace nudge;
using namespace std::chrono_literals;

namespace {
std::atomic<int> g_rumble_calls{0};
std::atomic<int> g_rumble_low{0};
int rumble_cb(void*, Uint16 low, Uint16) {
  g_rumble_calls++;
  g_rumble_low = low;
  return 0;
}

struct VirtualPad {
  int index = -1;
  SDL_Joystick* js = nullptr;
  VirtualPad() {
    SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
    if (SDL_Init(SDL_INIT_JOYSTICK) != 0) return;
    SDL_VirtualJoystickDesc d;
    SDL_zero(d);
    d.version = SDL_VIRTUAL_JOYSTICK_DESC_VERSION;
    d.type = SDL_JOYSTICK_TYPE_GAMECONTROLLER;
    d.naxes = 6;
    d.nbuttons = 11;
    d.name = "nudge virtual pad";
    d.Rumble = rumble_cb;
    index = SDL_JoystickAttachVirtualEx(&d);
    if (index >= 0) js = SDL_JoystickOpen(index);
  }
  void axis(int a, Sint16 v) { SDL_JoystickSetVirtualAxis(js, a, v); }
  void button(int b, bool on) { SDL_JoystickSetVirtualButton(js, b, on ? 1 : 0); }
  ~VirtualPad() {
    if (js) SDL_JoystickClose(js);
    if (index >= 0) SDL_JoystickDetachVirtual(index);
    SDL_Quit();
  }
};

bool wait_for(const std::function<bool()>& c, std::chrono::milliseconds t) {
  const auto end = std::chrono::steady_clock::now() + t;
  while (std::chrono::steady_clock::now() < end) {
    if (c()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return c();
}
}  // namespace

TEST(GamepadDevice, VirtualJoystickAxesButtonsAndRumble) {
  VirtualPad pad;
  if (!pad.js) GTEST_SKIP() << "SDL virtual joystick unavailable: " << SDL_GetError();

  devices::GamepadDevice gp;
  hw::DeviceConfig cfg = gp.default_config();  // XInput layout map, scale 0.1 m, deadband 0.08
  cfg.options["index"] = std::to_string(pad.index);
  gp.configure(cfg);
  gp.activate();
  hw::MasterSample s;

  // Left stick pushed forward (SDL: negative y) half way: x_M = 0.1 · (0.5 − 0.08).
  pad.axis(1, -16384);
  pad.axis(0, 32767);  // full right: y_M = −0.1 · (1 − 0.08)
  ASSERT_TRUE(wait_for([&] {
    gp.read(s, 0);
    return s.valid && std::abs(s.x[0] - 0.1 * (16384.0 / 32767.0 - 0.08)) < 1e-9 &&
           std::abs(s.x[1] + 0.1 * (1.0 - 0.08)) < 1e-9;
  }, 2s)) << s.x.transpose();
  EXPECT_EQ(s.x[2], 0.0);
  // Within the deadband: zero.
  pad.axis(3, 2000);
  std::this_thread::sleep_for(20ms);
  gp.read(s, 0);
  EXPECT_EQ(s.x[2], 0.0);

  // LB (button 4) = clutch, A (button 0) = gripper.
  pad.button(4, true);
  ASSERT_TRUE(wait_for([&] { gp.read(s, 0); return s.clutch && !s.gripper; }, 2s));
  pad.button(4, false);
  pad.button(0, true);
  ASSERT_TRUE(wait_for([&] { gp.read(s, 0); return !s.clutch && s.gripper; }, 2s));

  // A 10 N cue with rumble_full_N = 20: half strength.
  Wrench tau = Wrench::Zero();
  tau.head<3>() << 6.0, 8.0, 0.0;
  gp.write(tau);
  ASSERT_TRUE(wait_for([&] { return std::abs(gp.last_rumble() - 0.5) < 1e-9 && g_rumble_calls > 0; }, 2s));
  EXPECT_NEAR(g_rumble_low.load(), 32768, 2);
  gp.write(Wrench::Zero());
  ASSERT_TRUE(wait_for([&] { return gp.last_rumble() == 0.0 && g_rumble_low == 0; }, 2s));
  EXPECT_GT(gp.polls(), 10u);
  gp.deactivate();
}

TEST(GamepadDevice, MissingJoystickFailsClearly) {
  devices::GamepadDevice gp;
  hw::DeviceConfig cfg;
  cfg.options["index"] = "40";
  gp.configure(cfg);
  EXPECT_THROW(gp.activate(), std::runtime_error);
  cfg.options["index"] = "x";
  EXPECT_THROW(gp.configure(cfg), std::invalid_argument);
}
