#pragma once
// The slave monitor (a drive's following-error monitor): is the slave alive, and does it
// follow its command? See loop.hpp for the rules. Real-time safe, fixed size.
#include <array>
#include <cstdint>

#include "nudge/hw/master_device.hpp"
#include "nudge/hw/slave.hpp"
#include "nudge/math/types.hpp"

namespace nudge::runtime {

enum class StallReason : std::uint8_t {
  kNone,
  kHeartbeat,   // SlaveState::t_s stopped advancing
  kTracking,    // a commanded joint did not follow
  kSlaveFault,  // Slave::step returned kFault, or the slave's joints are not finite
};
const char* to_string(StallReason r) noexcept;

// The loop owns one.
struct SlaveMonitorConfig {
  double heartbeat_timeout_s = 0.010;
  double stall_timeout_s = 0.020;
  double qd_min_rad_s = 0.01;
  double follow_fraction = 0.1;
  double error_rad = 0.01;
};
class SlaveMonitor {
 public:
  SlaveMonitor() = default;
  explicit SlaveMonitor(const SlaveMonitorConfig& config);  // throws std::invalid_argument
  // Forget all evidence; the heartbeat counts from now_ns.
  void reset(hw::TimeNs now_ns) noexcept;
  // After Slave::step(qd_cmd, dt_s): q_before = measured joints before the step, `after`
  // = the state it left. Returns the first reason found (kNone: healthy).
  StallReason update(hw::TimeNs now_ns, const JointVec& qd_cmd, double dt_s, const JointVec& q_before,
                     const hw::SlaveState& after) noexcept;
  // Heartbeat advanced within the timeout as of the last update (for acknowledgements).
  bool heartbeat_fresh(hw::TimeNs now_ns) const noexcept;
  int stalled_joint() const noexcept { return joint_; }  // last tracking stall, -1: none
  double heartbeat_age_s(hw::TimeNs now_ns) const noexcept;
  const SlaveMonitorConfig& config() const noexcept { return cfg_; }

 private:
  SlaveMonitorConfig cfg_{};
  std::int64_t hb_timeout_ns_ = 10'000'000;
  bool have_t_ = false;
  double last_t_s_ = 0.0;
  hw::TimeNs last_advance_ns_ = 0;
  std::array<bool, kMaxDof> active_{};
  std::array<double, kMaxDof> cmd_disp_{}, window_s_{}, q0_{};
  int joint_ = -1;
};

}  // namespace nudge::runtime
