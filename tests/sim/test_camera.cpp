// The simulated camera: one model for the offline trials and the real-time loop.
#include <gtest/gtest.h>

#include <cmath>

#include "nudge/sim/camera.hpp"

using namespace nudge;
using nudge::sim::SimulatedCamera;

namespace {
hw::SlaveState at(const Vec3& p, double yaw) {
  hw::SlaveState s;
  s.base_T_object = Pose::Identity();
  s.base_T_object.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  s.base_T_object.translation() = p;
  return s;
}
double yaw_of(const Pose& p) { return std::atan2(p.linear()(1, 0), p.linear()(0, 0)); }
}  // namespace

TEST(SimulatedCamera, HoldsSamplesAtItsRateWithConstantBiasAndWhiteNoise) {
  sim::ObjectSensorSpec spec;
  spec.rate_hz = 30.0;
  spec.bias_position_m = 0.004;
  spec.bias_angle_rad = 0.02;
  spec.noise_position_m = 0.002;
  spec.noise_angle_rad = 0.01;
  SimulatedCamera cam(spec, 11, 5);
  const hw::SlaveState s = at(Vec3(0.55, 0.10, 0.015), 0.5);
  constexpr hw::TimeNs kMs = 1'000'000;
  Pose prev, p;
  int changes = 0;
  double sx = 0, sxx = 0, syaw = 0, syy = 0;
  const int ticks = 100'000;  // 100 s at 1 kHz -> 3000 samples
  for (int k = 0; k < ticks; ++k) {
    ASSERT_TRUE(cam.sense(s, 1000 * kMs + k * kMs, p));
    if (k == 0 || !p.isApprox(prev, 0.0)) {
      ++changes;
      const double ex = p.translation().x() - s.base_T_object.translation().x() - cam.bias_position_m().x();
      const double ey = yaw_of(p) - 0.5 - cam.bias_yaw_rad();
      sx += ex, sxx += ex * ex, syaw += ey, syy += ey * ey;
    }
    prev = p;
  }
  // 30 Hz: a new pose every 33.3 ms, held in between.
  EXPECT_NEAR(changes, ticks / 1000.0 * 30.0, 2);
  EXPECT_EQ(cam.samples(), static_cast<std::uint64_t>(changes));
  const double n = changes;
  // Noise about the biased pose: mean ~0, SD as specified (3000 samples: SE of SD ~1.3 %).
  EXPECT_NEAR(sx / n, 0.0, 4 * spec.noise_position_m / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sxx / n - (sx / n) * (sx / n)), spec.noise_position_m, 0.06 * spec.noise_position_m);
  EXPECT_NEAR(std::sqrt(syy / n - (syaw / n) * (syaw / n)), spec.noise_angle_rad, 0.06 * spec.noise_angle_rad);
  // The bias is a per-trial constant drawn from the seed: same seed, same bias; another, not.
  SimulatedCamera same(spec, 11, 5), other(spec, 12, 5);
  EXPECT_EQ(same.bias_position_m(), cam.bias_position_m());
  EXPECT_NE(other.bias_position_m(), cam.bias_position_m());
  EXPECT_GT(cam.bias_position_m().norm(), 0.0);
  // The rotation stays a rotation (yaw applied about Z_B).
  EXPECT_NEAR((p.linear().transpose() * p.linear() - Mat3::Identity()).norm(), 0.0, 1e-12);
  sim::ObjectSensorSpec bad = spec;
  bad.rate_hz = 0.0;
  EXPECT_THROW(SimulatedCamera(bad, 1, 1), std::invalid_argument);
  bad = spec;
  bad.noise_position_m = -1.0;
  EXPECT_THROW(SimulatedCamera(bad, 1, 1), std::invalid_argument);
}
