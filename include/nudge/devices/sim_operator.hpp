#pragma once
// The simulated operator (sim::VirtualOperator, docs/operator_model.md) as the hand on the
// simulated haptic master, so a whole trial runs through the real-time loop and the same
// MasterDevice interface as a person with a real device:
//
//   VirtualOperator --hand wrench--> SimMasterDevice (eq. 6) --read()--> ControlLoop
//          ^                                   ^--write(τ): cues--------------'
//          '-- sees: gripper pose + operator basis (loop output), object + grasp (slave)
//
// The operator's own perception model (delay, noise) applies on top of what it is shown,
// exactly as in sim::run_trial. Built only with the sim module.
#include "nudge/control/controller.hpp"
#include "nudge/devices/backends.hpp"
#include "nudge/hw/slave.hpp"
#include "nudge/sim/operator.hpp"

namespace nudge::devices {

class OperatorHand final : public HandModel {
 public:
  // Neither is owned; both must outlive the hand.
  OperatorHand(sim::VirtualOperator& op, const hw::Slave& slave) noexcept : op_(op), slave_(slave) {}
  // The controller output the operator looks at (ControlLoop::output()); before this the
  // hand is relaxed (zero wrench). Non-RT.
  void attach(const control::ControlOutput* out) noexcept { out_ = out; }
  // Real-time, from SimMasterDevice::write() inside the tick (after the controller step).
  Wrench hand_wrench(const control::MasterState& handle, const Wrench& device_tau, TimeNs now_ns) noexcept override;
  bool clutch(TimeNs) const noexcept override { return act_.clutch; }
  bool gripper(TimeNs) const noexcept override { return act_.close_gripper; }
  // Non-RT: the operator's time restarts at the next call.
  void restart() noexcept {
    t0_ns_ = -1;
    act_ = sim::OperatorAction{};
  }
  const sim::OperatorAction& action() const noexcept { return act_; }
  double time_s() const noexcept { return t_s_; }

 private:
  sim::VirtualOperator& op_;
  const hw::Slave& slave_;
  const control::ControlOutput* out_ = nullptr;
  sim::OperatorAction act_;
  TimeNs t0_ns_ = -1;
  double t_s_ = 0.0;
};

}  // namespace nudge::devices
