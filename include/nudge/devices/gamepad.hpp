#pragma once
// Game controller through SDL2's joystick API (SDL_INIT_JOYSTICK only, no video). See
// master_device.hpp for the axis conventions and options. Sticks are spring-centred; the
// force cues are displayed as rumble: intensity = min(1, |f| / rumble_full_N).
#include <memory>

#include "nudge/devices/backends.hpp"

namespace nudge::devices {

class GamepadDevice final : public MasterDevice {
 public:
  GamepadDevice();
  ~GamepadDevice() override;
  std::string_view name() const noexcept override { return "gamepad"; }
  DeviceCapabilities capabilities() const override;
  DeviceConfig default_config() const override;
  void configure(const DeviceConfig& config) override;
  void activate() override;  // SDL_Init(SDL_INIT_JOYSTICK), opens the joystick; throws if none
  void deactivate() noexcept override;
  bool active() const noexcept override;
  bool read(MasterSample& out, TimeNs now_ns) noexcept override;
  bool write(const Wrench& tau) noexcept override;  // sets the rumble target (applied by the I/O thread)

  // Diagnostics: the last rumble strength sent (0..1) and the number of SDL rumble calls.
  double last_rumble() const noexcept;
  std::uint64_t rumble_calls() const noexcept;
  std::uint64_t polls() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nudge::devices
