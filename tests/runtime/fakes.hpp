#pragma once
// Test doubles for the loop: a joint integrator slave and a scripted master device whose
// samples and timestamps the test sets directly (fake clock).
#include "nudge/control/condition.hpp"
#include "nudge/model/robots.hpp"
#include "nudge/runtime/loop.hpp"
#include "nudge/sim/slave.hpp"

namespace nudge::test {

inline const JointVec kHome = (JointVec() << -0.20, -1.58, 3.50, 0.0, 1.02, 0.0).finished();

// q += follow·q̇ dt, records the last command. Stall injection: freeze_q (the joints stop
// moving, the clock runs: a blocked joint or a dropped drive), freeze_clock (nothing changes,
// t_s included: a remote slave that repeats its last state).
class IntegratorSlave final : public sim::Slave {
 public:
  std::string_view name() const override { return "integrator"; }
  void reset(const JointVec& q0, const Pose& base_T_object) override {
    state_ = {};
    state_.q = q0;
    state_.base_T_object = base_T_object;
  }
  sim::SlaveStatus step(const sim::SlaveCommand& cmd, double dt_s) noexcept override {
    last_cmd = cmd;
    ++steps;
    if (fault_next) return sim::SlaveStatus::kFault;
    if (freeze_clock) return sim::SlaveStatus::kOk;
    state_.t_s += dt_s;
    if (freeze_q) {
      state_.qd.setZero();
      return sim::SlaveStatus::kOk;
    }
    state_.qd = cmd.qd * follow;
    state_.q += state_.qd * dt_s;
    return sim::SlaveStatus::kOk;
  }
  const sim::SlaveState& state() const noexcept override { return state_; }
  sim::SlaveCommand last_cmd;
  std::uint64_t steps = 0;
  bool fault_next = false;
  bool freeze_q = false, freeze_clock = false;
  double follow = 1.0;

 private:
  sim::SlaveState state_;
};

// The test writes `sample` (and whether read() succeeds); write() records the wrench.
class ScriptedDevice final : public runtime::MasterDevice {
 public:
  std::string_view name() const noexcept override { return "scripted"; }
  runtime::DeviceCapabilities capabilities() const override { return {}; }
  void configure(const runtime::DeviceConfig&) override {}
  void activate() override { active_ = true; }
  void deactivate() noexcept override { active_ = false; }
  bool active() const noexcept override { return active_; }
  bool read(runtime::MasterSample& out, runtime::TimeNs) noexcept override {
    ++reads;
    if (!read_ok) return false;
    out = sample;
    return true;
  }
  void write(const Wrench& tau) noexcept override {
    last_wrench = tau;
    ++writes;
  }
  runtime::MasterSample sample;
  bool read_ok = true;
  Wrench last_wrench = Wrench::Constant(-1.0);
  std::uint64_t reads = 0, writes = 0;

 private:
  bool active_ = true;
};

// Object 0.35 m in front of the home tool pose, as in the paper's scene (roughly).
inline Pose object_in_front(const model::Model& m, const JointVec& q) {
  model::Data d;
  model::forward_kinematics(m, q, d);
  Pose p = d.base_T_tool;
  p.translation() += d.base_T_tool.linear().col(2) * 0.35;
  return p;
}

}  // namespace nudge::test
