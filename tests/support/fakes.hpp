#pragma once
// The project's test doubles, in one place: a joint-integrator slave (optionally clamped to a
// model's joint limits, with fault and stall injection), a wrapper that injects stalls into
// the kinematic slave, and a scripted master device whose samples and timestamps the test
// sets directly (fake clock) or that stamps them with the loop's time.
#include "nudge/control/condition.hpp"
#include "nudge/hw/slave.hpp"
#include "nudge/model/robots.hpp"
#include "nudge/runtime/loop.hpp"
#include "nudge/sim/kinematic_slave.hpp"

#include <atomic>

namespace nudge::test {

inline const JointVec kHome = model::viper850_home();

// q += follow·q̇ dt, records the last command. Stall injection: freeze_q (the joints stop
// moving, the clock runs: a blocked joint or a dropped drive), freeze_clock (nothing changes,
// t_s included: a remote slave that repeats its last state). Built with a model: drives that
// follow the command exactly (a non-finite one as zero) and stop at the joint limits.
class IntegratorSlave final : public hw::Slave {
 public:
  IntegratorSlave() = default;
  explicit IntegratorSlave(const model::Model& limits) : limits_(limits), clamp_(true) {}
  std::string_view name() const override { return "integrator"; }
  void reset(const JointVec& q0, const Pose& base_T_object) override {
    state_ = {};
    state_.q = q0;
    state_.base_T_object = base_T_object;
  }
  hw::SlaveStatus step(const hw::SlaveCommand& cmd, double dt_s) noexcept override {
    last_cmd = cmd;
    ++steps;
    if (fault_next) return hw::SlaveStatus::kFault;
    if (freeze_clock) return hw::SlaveStatus::kOk;
    state_.t_s += dt_s;
    if (freeze_q) {
      state_.qd.setZero();
      return hw::SlaveStatus::kOk;
    }
    if (clamp_) {
      state_.qd = cmd.qd.allFinite() ? JointVec(cmd.qd * follow) : JointVec::Zero();
      state_.q = (state_.q + state_.qd * dt_s).cwiseMax(limits_.q_min).cwiseMin(limits_.q_max);
      return hw::SlaveStatus::kOk;
    }
    state_.qd = cmd.qd * follow;
    state_.q += state_.qd * dt_s;
    return hw::SlaveStatus::kOk;
  }
  const hw::SlaveState& state() const noexcept override { return state_; }
  hw::SlaveCommand last_cmd;
  std::uint64_t steps = 0;
  bool fault_next = false;
  bool freeze_q = false, freeze_clock = false;
  double follow = 1.0;

 private:
  model::Model limits_;
  bool clamp_ = false;
  hw::SlaveState state_;
};

// The scene's kinematic slave with stall injection (any thread may switch it): kNone, or
// kJointsBlocked (its clock runs, the joints do not move: a blocked joint, a dropped drive),
// or kFrozen (the whole state repeats, clock included: a remote slave whose link died or
// whose controller hangs).
class StallableSlave final : public hw::Slave {
 public:
  enum Stall : int { kNone = 0, kJointsBlocked = 1, kFrozen = 2 };
  explicit StallableSlave(const sim::Scene& scene) : inner_(scene) {}
  std::string_view name() const override { return "stallable"; }
  void reset(const JointVec& q0, const Pose& base_T_object) override {
    inner_.reset(q0, base_T_object);
    state_ = inner_.state();
  }
  hw::SlaveStatus step(const hw::SlaveCommand& cmd, double dt_s) noexcept override {
    const int s = stall.load(std::memory_order_acquire);
    if (s == kFrozen) return hw::SlaveStatus::kOk;
    const double t = state_.t_s + dt_s;
    hw::SlaveStatus st = hw::SlaveStatus::kOk;
    if (s == kNone) {
      st = inner_.step(cmd, dt_s);
      state_ = inner_.state();
    }
    state_.t_s = t;
    return st;
  }
  const hw::SlaveState& state() const noexcept override { return state_; }
  std::atomic<int> stall{kNone};

 private:
  sim::KinematicSlave inner_;
  hw::SlaveState state_;
};

// The test writes `sample` (and whether read() succeeds, whether it is stamped with the
// loop's time); write() records the wrench.
class ScriptedDevice final : public hw::MasterDevice {
 public:
  std::string_view name() const noexcept override { return "scripted"; }
  hw::DeviceCapabilities capabilities() const override { return {}; }
  void configure(const hw::DeviceConfig&) override {}
  void activate() override { active_ = true; }
  void deactivate() noexcept override { active_ = false; }
  bool active() const noexcept override { return active_; }
  bool read(hw::MasterSample& out, hw::TimeNs now_ns) noexcept override {
    ++reads;
    if (!read_ok) return false;
    if (stamp_now) sample.t_ns = now_ns;
    out = sample;
    return true;
  }
  bool write(const Wrench& tau) noexcept override {
    last_wrench = tau;
    ++writes;
    return write_ok;
  }
  hw::MasterSample sample;
  bool read_ok = true;
  bool write_ok = true;
  bool stamp_now = false;  // stamp each sample with the loop's time (a live device)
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
