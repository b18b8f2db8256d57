#pragma once
// 3Dconnexion SpaceMouse through spacenavd's AF_UNIX protocol (libspnav). See
// master_device.hpp for the axis conventions and options. Spring-centred, no force output.
#include <memory>

#include "nudge/devices/backends.hpp"

namespace nudge::devices {

class SpaceMouseDevice final : public MasterDevice {
 public:
  SpaceMouseDevice();
  ~SpaceMouseDevice() override;
  std::string_view name() const noexcept override { return "spacemouse"; }
  DeviceCapabilities capabilities() const override;
  DeviceConfig default_config() const override;
  void configure(const DeviceConfig& config) override;
  void activate() override;  // connects to spacenavd; throws std::runtime_error if it cannot
  void deactivate() noexcept override;
  bool active() const noexcept override;
  bool read(MasterSample& out, TimeNs now_ns) noexcept override;
  bool write(const Wrench& tau) noexcept override;  // no force output: ignored

  // Raw counters of the reader thread, for tests and diagnostics.
  std::uint64_t motion_events() const noexcept;
  std::uint64_t button_events() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nudge::devices
