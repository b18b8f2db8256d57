#pragma once
// `nudge console --device sim`: the page's axes push hand forces on the simulated haptic
// master (eq. 6). The simulated master itself stamps its samples with the loop's clock, so
// a page that goes silent with its socket open would leave its last hand force on the
// handle for good (issue 17: the arm moved 2 rad in 4 s). This wrapper stamps each sample
// with the time of the newest push instead: the loop's watchdog then sees the input age and
// stops the robot, exactly as for the browser's own handle samples (RemoteInputDevice).
#include <atomic>
#include <memory>

#include "nudge/devices/backends.hpp"
#include "nudge/hw/master_device.hpp"
#include "nudge/runtime/loop.hpp"  // runtime::steady_now_ns

namespace nudge::console {

class PushedHandDevice final : public hw::MasterDevice {
 public:
  PushedHandDevice() : sim_(std::make_unique<devices::SimMasterDevice>()) {}
  std::string_view name() const noexcept override { return "sim (pushed hand forces)"; }
  hw::DeviceCapabilities capabilities() const override { return sim_->capabilities(); }
  void configure(const hw::DeviceConfig& config) override { sim_->configure(config); }
  void activate() override { sim_->activate(); }
  void deactivate() noexcept override { sim_->deactivate(); }
  bool active() const noexcept override { return sim_->active(); }
  // The simulated master's state, stamped with the newest push (0 before the first one:
  // no input yet).
  bool read(hw::MasterSample& out, hw::TimeNs now_ns) noexcept override {
    const bool ok = sim_->read(out, now_ns);
    out.t_ns = last_push_ns_.load(std::memory_order_acquire);
    return ok;
  }
  bool write(const Wrench& tau) noexcept override { return sim_->write(tau); }

  // From ONE producer thread (the server's).
  void push(const devices::HandInput& in) noexcept {
    sim_->push_hand_input(in);
    last_push_ns_.store(runtime::steady_now_ns(), std::memory_order_release);
  }
  devices::SimMasterDevice& sim() noexcept { return *sim_; }

 private:
  std::unique_ptr<devices::SimMasterDevice> sim_;
  std::atomic<hw::TimeNs> last_push_ns_{0};
};

}  // namespace nudge::console
