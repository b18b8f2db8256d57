#pragma once
// Where the loop's controller gets the object pose from (paper Sect. II-A: an exteroceptive
// camera). The default (no source) is the slave's true pose; SimulatedCamera applies the
// camera model of the offline trials (sim::ObjectSensorSpec, as in sim::run_trial): a
// per-trial constant bias (position and yaw), per-sample white noise, new samples at
// rate_hz and a zero-order hold in between.
#include <cstdint>
#include <random>

#include "nudge/math/types.hpp"
#include "nudge/runtime/master_device.hpp"
#include "nudge/sim/scene.hpp"
#include "nudge/sim/slave.hpp"

namespace nudge::runtime {

class ObjectPoseSource {
 public:
  virtual ~ObjectPoseSource() = default;
  // Real-time (no allocation, lock, I/O or exception): the pose the controller sees this
  // tick. Returns false when there is none (the autonomy then holds still).
  virtual bool sense(const sim::SlaveState& slave, TimeNs now_ns, Pose& base_T_object) noexcept = 0;
};

class SimulatedCamera final : public ObjectPoseSource {
 public:
  // Seeded like sim::run_trial's camera (trial_seed, subject_seed). Throws
  // std::invalid_argument on a non-positive rate or negative noise.
  SimulatedCamera(const sim::ObjectSensorSpec& spec, std::uint64_t trial_seed, std::uint64_t subject_seed);
  // Non-RT: redraw the per-trial bias from the seed, forget the held sample.
  void reset();
  bool sense(const sim::SlaveState& slave, TimeNs now_ns, Pose& base_T_object) noexcept override;

  const Vec3& bias_position_m() const noexcept { return bias_p_; }
  double bias_yaw_rad() const noexcept { return bias_yaw_; }
  std::uint64_t samples() const noexcept { return samples_; }

 private:
  sim::ObjectSensorSpec spec_;
  std::uint64_t seed_ = 0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> nd_{0.0, 1.0};
  Vec3 bias_p_ = Vec3::Zero();
  double bias_yaw_ = 0.0;
  std::int64_t period_ns_ = 33'333'333;
  bool have_ = false;
  TimeNs last_sample_ns_ = 0;
  Pose sensed_ = Pose::Identity();
  std::uint64_t samples_ = 0;
};

}  // namespace nudge::runtime
