// Backends without hardware: simulated master (against MasterDynamics directly), remote
// input (pushed from another thread), axis shaping, options, factory.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "nudge/devices/backends.hpp"
#include "nudge/runtime/loop.hpp"

using namespace nudge;
using namespace nudge::devices;

TEST(SimMasterDevice, FollowsEquationSixUnderDeviceAndHandWrenches) {
  SimMasterDevice dev;
  EXPECT_THROW(dev.activate(), std::logic_error);
  dev.configure({});
  dev.activate();
  control::MasterDynamics ref;  // the same eq. 6 integrated independently
  HandInput h;
  h.tau_h << 2.0, 0, 0, 0, 0, 0.01;
  dev.push_hand_input(h);
  Wrench tau = Wrench::Zero();
  tau[1] = -1.0;
  hw::MasterSample s;
  for (int k = 0; k < 200; ++k) {
    ASSERT_TRUE(dev.read(s, 1000 + k));
    EXPECT_EQ(s.t_ns, 1000 + k);
    EXPECT_TRUE(s.valid);
    ASSERT_LT((s.x - ref.state().x).norm(), 1e-15);
    ASSERT_LT((s.xd - ref.state().xd).norm(), 1e-15);
    dev.write(tau);
    ref.step(tau, h.tau_h, 1e-3);
  }
  dev.read(s, 5000);
  EXPECT_TRUE(s.x.isApprox(ref.state().x, 1e-12));
  EXPECT_GT(s.x[0], 0.0);  // pushed forward by the hand
  EXPECT_LT(s.x[1], 0.0);  // pulled by the device
  EXPECT_TRUE(dev.capabilities().has_force_output);
}

namespace {
struct SpringHand final : HandModel {
  Wrench hand_wrench(const control::MasterState& m, const Wrench&, hw::TimeNs) noexcept override {
    Wrench w = Wrench::Zero();
    w[2] = 100.0 * (0.05 - m.x[2]);  // holds the handle 5 cm up
    return w;
  }
  bool gripper(hw::TimeNs t) const noexcept override { return t > 500; }
};
}  // namespace

TEST(SimMasterDevice, HandModelDrivesTheHandleAndButtons) {
  SimMasterDevice dev;
  SpringHand hand;
  dev.set_hand_model(&hand);
  dev.configure({});
  dev.activate();
  hw::MasterSample s;
  for (int k = 0; k < 5000; ++k) {
    dev.read(s, k);
    dev.write(Wrench::Zero());
  }
  EXPECT_NEAR(s.x[2], 0.05, 1e-3);
  EXPECT_TRUE(s.gripper);
  EXPECT_FALSE(s.clutch);
}

TEST(RemoteInputDevice, PushedSamplesReachReadWithTheirTimestamps) {
  RemoteInputDevice dev;
  hw::DeviceConfig cfg;
  cfg.scale = Vec6::Constant(2.0);
  cfg.deadband = Vec6::Constant(0.01);
  dev.configure(cfg);
  hw::MasterSample s;
  s.x[0] = 0.5;
  EXPECT_FALSE(dev.push(s));  // not active yet
  dev.activate();
  hw::MasterSample out;
  ASSERT_TRUE(dev.read(out, 0));
  EXPECT_FALSE(out.valid);  // nothing pushed yet: the loop waits
  s.valid = true;
  s.t_ns = 12345;
  s.x << 0.5, 0.005, -0.2, 0, 0, 0;
  ASSERT_TRUE(dev.push(s));
  ASSERT_TRUE(dev.read(out, 0));
  EXPECT_EQ(out.t_ns, 12345);
  EXPECT_NEAR(out.x[0], 2.0 * 0.49, 1e-12);  // deadband then scale
  EXPECT_EQ(out.x[1], 0.0);
  EXPECT_NEAR(out.x[2], -2.0 * 0.19, 1e-12);
  s.t_ns = 0;  // stamped at push
  const auto before = runtime::steady_now_ns();
  dev.push(s);
  dev.read(out, 0);
  EXPECT_GE(out.t_ns, before);
  EXPECT_LE(out.t_ns, runtime::steady_now_ns());
  // The loop's wrench goes back to the sender.
  Wrench w = Wrench::Constant(3.0), got;
  dev.write(w);
  ASSERT_TRUE(dev.latest_wrench(got));
  EXPECT_TRUE(got.isApprox(w));
}

TEST(RemoteInputDevice, ThreadedPushesAreSeenInOrder) {
  RemoteInputDevice dev;
  dev.configure({});
  dev.activate();
  std::atomic<bool> done{false};
  std::thread producer([&] {
    hw::MasterSample s;
    s.valid = true;
    for (int i = 1; i <= 50000; ++i) {
      s.t_ns = i;
      s.x.setConstant(i);
      dev.push(s);
    }
    done = true;
  });
  hw::MasterSample out;
  std::int64_t last = 0;
  while (!done || last < 50000) {
    dev.read(out, 0);
    if (!out.valid) continue;
    ASSERT_GE(out.t_ns, last);
    ASSERT_TRUE((out.x.array() == static_cast<double>(out.t_ns)).all()) << "torn sample";
    last = out.t_ns;
  }
  producer.join();
  EXPECT_EQ(dev.pushes(), 50000u);
}

TEST(AxisShaper, DeadbandIsContinuousAndRateModeIntegrates) {
  EXPECT_EQ(apply_deadband(0.05, 0.1), 0.0);
  EXPECT_NEAR(apply_deadband(0.15, 0.1), 0.05, 1e-15);
  EXPECT_NEAR(apply_deadband(-0.15, 0.1), -0.05, 1e-15);
  AxisShaper sh;
  hw::DeviceConfig cfg;
  cfg.scale = Vec6::Constant(0.5);
  cfg.rate_mode = true;
  sh.configure(cfg, Vec6::Constant(-0.2), Vec6::Constant(0.2));
  Vec6 x, xd;
  Vec6 raw = Vec6::Zero();
  raw[0] = 0.2;  // 0.1 units/s
  for (int i = 0; i < 1000; ++i) sh.update(raw, 1e-3, x, xd);
  EXPECT_NEAR(xd[0], 0.1, 1e-12);
  EXPECT_NEAR(x[0], 0.1, 1e-9);
  for (int i = 0; i < 5000; ++i) sh.update(raw, 1e-3, x, xd);
  EXPECT_DOUBLE_EQ(x[0], 0.2);  // clamped to the workspace

  // Position mode: x follows the deflection, the filtered velocity approaches the true rate.
  cfg.rate_mode = false;
  cfg.scale = Vec6::Ones();
  cfg.velocity_filter_hz = 30.0;
  sh.configure(cfg, Vec6::Constant(-1), Vec6::Constant(1));
  for (int i = 0; i < 300; ++i) {
    raw[0] = 0.3 * i * 1e-3;  // 0.3 units/s ramp
    sh.update(raw, 1e-3, x, xd);
  }
  EXPECT_NEAR(x[0], 0.3 * 299e-3, 1e-12);
  EXPECT_NEAR(xd[0], 0.3, 1e-3);
}

TEST(DeviceFactory, KnownBackendsAndClearErrors) {
  EXPECT_NE(make_master_device("sim"), nullptr);
  EXPECT_NE(make_master_device("remote"), nullptr);
  EXPECT_THROW(make_master_device("virtuose9000"), std::invalid_argument);
  auto names = available_backends();
  EXPECT_GE(names.size(), 2u);
  auto dev = make_master_device("remote");
  hw::DeviceConfig cfg;
  cfg.options["spring_centerd"] = "true";  // typo
  EXPECT_THROW(dev->configure(cfg), std::invalid_argument);
  cfg.options.clear();
  cfg.deadband[0] = -1.0;
  EXPECT_THROW(dev->configure(cfg), std::invalid_argument);
  cfg.deadband[0] = 0.0;
  cfg.options["force_output"] = "maybe";
  EXPECT_THROW(dev->configure(cfg), std::invalid_argument);
}
