// Recorder::push (called from the 1 kHz tick) allocates nothing: neither when the ring has
// room nor when it is full and the record is dropped. The recorder thread is held inside an
// encoder during the measurement, so only the producer's work is counted.
#include <gtest/gtest.h>

#include "support/alloc_counter.hpp"
#include "mcap_test_util.hpp"
#include "nudge/mcap/recorder.hpp"
#include "nudge/mcap/ros2_channels.hpp"
#include "nudge/mcap/node_fill.hpp"
#include "nudge/mcap/tick_fill.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

using namespace nudge::mcap;

TEST(McapRecorderNoAlloc, PushAllocatesNothing) {
  const auto dir = mcap_test::scratch_dir("noalloc");
  std::atomic<bool> entered{false}, release{false};
  RecordChannel c = mcap_test::json_tick_channel("/t");
  auto inner = c.encode;
  c.encode = [&, inner](const TickRecord& r, std::vector<std::uint8_t>& out) {
    if (r.tick == 0) {
      entered = true;
      while (!release.load()) {
      }
    }
    return inner(r, out);
  };
  RecorderOptions o;
  o.ring_capacity = 1024;
  {
    Recorder rec(dir / "n.mcap", {c}, o);
    ASSERT_TRUE(rec.push(mcap_test::make_record(0)));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!entered.load()) ASSERT_LT(std::chrono::steady_clock::now(), deadline);
    TickRecord r = mcap_test::make_record(1);
    int accepted = 0, refused = 0;
    const auto counts = nudge_test::count_allocations([&] {
      for (std::uint64_t i = 1; i < 3000; ++i) {
        r.tick = i;
        r.t_ns += 1'000'000;
        if (rec.push(r))
          ++accepted;
        else
          ++refused;
      }
    });
    EXPECT_EQ(counts.news, 0);
    EXPECT_EQ(counts.mallocs, 0);
    EXPECT_EQ(accepted, 1024);
    EXPECT_EQ(refused, 3000 - 1 - 1024);
    release = true;
    const auto rep = rec.close();
    EXPECT_EQ(rep.written, 1025u);
    EXPECT_EQ(rep.dropped, static_cast<std::uint64_t>(refused));
  }
  std::filesystem::remove_all(dir);
}

// fill_from_log (called by nudge loop --record for every drained log record) allocates
// nothing, and copies every tick's state, the measured velocities and the master pose too.
TEST(McapRecorderNoAlloc, FillFromLogCopiesAndAllocatesNothing) {
  nudge::runtime::LogRecord l;
  l.tick = 7;
  l.t_ns = 987'654'321;
  l.period_ns = 1'000'123;
  l.compute_ns = 4'567;
  l.mode = nudge::runtime::LoopMode::kRunning;
  l.step_result = nudge::control::StepResult::kLimited;
  l.slave_status = nudge::hw::SlaveStatus::kClamped;
  l.guard_flags = 0x9;
  for (int i = 0; i < nudge::kMaxDof; ++i) {
    l.q[i] = 0.1 * i;
    l.qd[i] = 0.3 * i;
    l.qd_command[i] = -0.2 * i;
  }
  l.master_x << 0.01, 0.02, 0.03, 0.0, 0.0, 0.4;  // 0.4 rad about z
  l.master_xd << 7, 8, 9, 10, 11, 12;
  l.master_wrench << 1, -2, 3, -0.1, 0.2, -0.3;
  l.lambda = {0.1, 0.2, 0.3, 0.4, 0.0, 0.0};
  l.cues = {-1, -2, -3, -4, 0, 0};
  l.operator_dof = 4;
  l.cost = 0.75;
  l.distance_m = 0.33;
  l.gripper_opening_m = 0.04;
  l.base_T_object = Eigen::Translation3d(0.5, 0.1, 0.02) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  l.table_contact = true;
  TickRecord r;
  const auto counts = nudge_test::count_allocations([&] { fill_from_log(l, 6, r); });
  EXPECT_EQ(counts.news, 0);
  EXPECT_EQ(counts.mallocs, 0);
  EXPECT_EQ(r.tick, 7u);
  EXPECT_EQ(r.t_ns, 987'654'321);
  EXPECT_EQ(r.period_ns, 1'000'123);
  EXPECT_EQ(r.compute_ns, 4'567);
  EXPECT_EQ(r.mode, static_cast<std::uint8_t>(nudge::runtime::LoopMode::kRunning));
  EXPECT_EQ(r.step_result, static_cast<std::uint8_t>(nudge::control::StepResult::kLimited));
  EXPECT_EQ(r.slave_status, static_cast<std::uint8_t>(nudge::hw::SlaveStatus::kClamped));
  EXPECT_EQ(r.guard_flags, 0x9u);
  EXPECT_EQ(r.n_joints, 6);
  EXPECT_EQ(r.operator_dof, 4);
  EXPECT_DOUBLE_EQ(r.q_rad[3], 0.3);
  EXPECT_DOUBLE_EQ(r.qd_rad_s[2], 0.6);
  EXPECT_DOUBLE_EQ(r.qd_command_rad_s[2], -0.4);
  EXPECT_DOUBLE_EQ(r.master_p_m[2], 0.03);
  EXPECT_NEAR(r.master_q_wxyz[0], std::cos(0.2), 1e-12);
  EXPECT_NEAR(r.master_q_wxyz[3], std::sin(0.2), 1e-12);
  EXPECT_DOUBLE_EQ(r.master_twist[5], 12.0);
  EXPECT_DOUBLE_EQ(r.master_wrench[1], -2.0);
  EXPECT_DOUBLE_EQ(r.lambda[3], 0.4);
  EXPECT_DOUBLE_EQ(r.cues[1], -2.0);
  EXPECT_DOUBLE_EQ(r.cost_H, 0.75);
  EXPECT_DOUBLE_EQ(r.distance_m, 0.33);
  EXPECT_DOUBLE_EQ(r.gripper_opening_m, 0.04);
  EXPECT_DOUBLE_EQ(r.base_p_object_m[0], 0.5);
  EXPECT_NEAR(r.base_q_object_wxyz[3], std::sin(0.25), 1e-12);
  EXPECT_EQ(r.table_contact, 1);
  EXPECT_EQ(r.object_grasped, 0);
  // At x_M = 0 the handle pose is the identity.
  l.master_x.setZero();
  fill_from_log(l, 6, r);
  EXPECT_DOUBLE_EQ(r.master_q_wxyz[0], 1.0);
  EXPECT_DOUBLE_EQ(r.master_q_wxyz[3], 0.0);
  // More joints than a record holds are clamped.
  fill_from_log(l, 99, r);
  EXPECT_EQ(r.n_joints, nudge::kMaxDof);
}

// The ROS 2 encoders (run by the recorder thread, once per channel per tick, into the one
// reused buffer) allocate nothing once the buffer has held the largest message: every
// channel, the trial ones and /tf with two, one and no transforms (the poses not finite).
TEST(McapRecorderNoAlloc, Ros2EncodersAllocateNothingOnceTheBufferHasGrown) {
  nudge::mcap::Ros2ChannelOptions o;
  o.trial = true;
  o.guidance_unavailable = {"mode"};
  const auto channels = ros2_channels({"j1", "j2", "j3", "j4", "j5", "j6"}, o);
  ASSERT_EQ(channels.size(), 11u);
  std::vector<std::uint8_t> buffer;
  std::size_t tf_warm = 0;
  for (const auto& c : channels) {
    ASSERT_TRUE(c.encode(mcap_test::make_record(0), buffer));
    if (c.topic == "/tf") tf_warm = buffer.size();
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t bytes = 0, tf_min = SIZE_MAX, tf_max = 0;
  const auto counts = nudge_test::count_allocations([&] {
    for (std::uint64_t k = 1; k < 300; ++k) {
      TickRecord r = mcap_test::make_record(k);
      if (k % 3 == 1) r.base_q_object_wxyz[0] = nan;
      if (k % 3 == 2) r.base_p_tool_m[0] = nan, r.base_p_object_m[1] = nan;
      for (const auto& c : channels) {
        if (!c.encode(r, buffer)) continue;
        bytes += buffer.size();
        if (c.topic == "/tf") tf_min = std::min(tf_min, buffer.size()), tf_max = std::max(tf_max, buffer.size());
      }
    }
  });
  EXPECT_EQ(counts.news, 0);
  EXPECT_EQ(counts.mallocs, 0);
  EXPECT_GT(bytes, 0u);
  // The three /tf cases were encoded: two transforms (k % 3 == 0), one, none (8 bytes).
  EXPECT_EQ(tf_max, tf_warm);
  EXPECT_EQ(tf_min, 8u);
}

// fill_from_slave / fill_from_master run inside the 1 kHz tick of `nudge slave --record` and
// `nudge master --record`: no allocation, with and without the peer's message.
TEST(McapRecorderNoAlloc, NodeFillsAllocateNothing) {
  nudge::net::StateMsg s;
  s.q.setConstant(0.3);
  s.base_T_tool = Eigen::Translation3d(0.1, 0.2, 0.3) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY());
  nudge::net::CommandMsg c;
  c.master.x << 0.01, 0.02, 0.03, 0.1, 0.2, 0.3;
  nudge::hw::MasterSample m;
  m.valid = true;
  m.x = c.master.x;
  nudge::net::PortEnergy e;
  const nudge::Wrench w = nudge::Wrench::Constant(0.5);
  TickRecord r;
  const auto counts = nudge_test::count_allocations([&] {
    for (std::uint64_t k = 0; k < 1000; ++k) {
      fill_from_slave({k, static_cast<std::int64_t>(k) * 1'000'000, 1'000'000}, 6, s, k % 2 == 0, c, e, r);
      fill_from_master({k, static_cast<std::int64_t>(k) * 1'000'000, 1'000'000}, 6, m, w, w, c, e, k % 3 != 1, s, r);
    }
  });
  EXPECT_EQ(counts.news, 0);
  EXPECT_EQ(counts.mallocs, 0);
  EXPECT_DOUBLE_EQ(r.q_rad[0], 0.3);  // k = 999: the state was there
  EXPECT_EQ(r.tick, 999u);
}
