// mcap::fill_from_slave / fill_from_master (`nudge slave --record`, `nudge master --record`):
// every field of hand-built node state lands where docs/recording.md says, what a side
// does not have is NaN or flagged unavailable, and the two sides' channel options give the
// channels the documentation lists (the device wrench NaN on the slave, /nudge/cue_wrench).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "nudge/mcap/node_fill.hpp"

using namespace nudge;
using namespace nudge::mcap;

namespace {

std::size_t gi(std::string_view f) {
  return static_cast<std::size_t>(std::find(kGuidanceFields.begin(), kGuidanceFields.end(), f) - kGuidanceFields.begin());
}

net::StateMsg hand_built_state() {
  net::StateMsg s;
  for (int i = 0; i < kMaxDof; ++i) {
    s.q[i] = 0.1 * (i + 1);
    s.qd[i] = -0.01 * (i + 1);
    s.qd_command[i] = 0.02 * (i + 1);
  }
  s.gripper_opening_m = 0.031;
  s.gripper_closed = true;
  s.object_grasped = true;
  s.base_T_tool = Eigen::Translation3d(0.4, -0.1, 0.3) * Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitX());
  s.base_T_object = Eigen::Translation3d(0.5, 0.2, 0.02) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  s.cue_dof = 3;
  s.cues << -1.5, 2.5, -3.5, 0, 0, 0;
  s.cue_wrench << 1, 2, 3, 0.1, 0.2, 0.3;
  s.cost = 0.625;
  s.step_result = 2;
  s.guard_flags = 0x5;
  s.lambda << 0.11, 0.22, 0.33, 0, 0, 0;
  s.distance_m = 0.075;
  s.task_status = 1;
  s.slave_status = 3;
  s.close_gripper = true;
  s.table_contact = true;
  return s;
}

net::CommandMsg hand_built_command() {
  net::CommandMsg c;
  c.master.x << 0.01, -0.02, 0.03, 0.0, 0.0, 0.4;  // 0.4 rad about z
  c.master.xd << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  c.master.clutch = true;
  c.lambda_dof = 3;
  c.lambda << 0.7, 0.8, 0.9, 0, 0, 0;
  c.close_gripper = true;
  return c;
}

net::PortEnergy energies() {
  net::PortEnergy e;
  e.in << 1, 2, 3, 4, 5, 6;
  e.out << 0.5, 1.5, 2.5, 3.5, 4.5, 5.5;
  return e;
}

// The 41 doubles of an encoded /nudge/guidance message (the end of the Float64MultiArray CDR).
std::array<double, kGuidanceFields.size()> guidance_of(const std::vector<RecordChannel>& ch, const TickRecord& r) {
  std::array<double, kGuidanceFields.size()> v{};
  for (const auto& c : ch)
    if (c.topic == "/nudge/guidance") {
      std::vector<std::uint8_t> out;
      EXPECT_TRUE(c.encode(r, out));
      EXPECT_GE(out.size(), sizeof v);
      std::memcpy(v.data(), out.data() + out.size() - sizeof v, sizeof v);
    }
  return v;
}

std::array<double, 6> wrench_of(const std::vector<RecordChannel>& ch, const std::string& topic, const TickRecord& r) {
  std::array<double, 6> v{};
  bool found = false;
  for (const auto& c : ch)
    if (c.topic == topic) {
      std::vector<std::uint8_t> out;
      EXPECT_TRUE(c.encode(r, out));
      std::memcpy(v.data(), out.data() + out.size() - sizeof v, sizeof v);
      found = true;
    }
  EXPECT_TRUE(found) << topic;
  return v;
}

}  // namespace

TEST(McapNodeFill, SlaveEveryFieldLandsInItsPlace) {
  const net::StateMsg s = hand_built_state();
  const net::CommandMsg c = hand_built_command();
  TickRecord r;
  fill_from_slave({42, 5'000'000'123, 1'000'321}, 6, s, true, c, energies(), r);
  EXPECT_EQ(r.tick, 42u);
  EXPECT_EQ(r.t_ns, 5'000'000'123);
  EXPECT_EQ(r.period_ns, 1'000'321);
  EXPECT_EQ(r.n_joints, 6);
  for (std::size_t i = 0; i < static_cast<std::size_t>(kMaxDof); ++i) {
    EXPECT_DOUBLE_EQ(r.q_rad[i], 0.1 * (i + 1));
    EXPECT_DOUBLE_EQ(r.qd_rad_s[i], -0.01 * (i + 1));
    EXPECT_DOUBLE_EQ(r.qd_command_rad_s[i], 0.02 * (i + 1));
  }
  EXPECT_DOUBLE_EQ(r.master_x[2], 0.03);
  EXPECT_DOUBLE_EQ(r.master_p_m[1], -0.02);
  EXPECT_NEAR(r.master_q_wxyz[0], std::cos(0.2), 1e-12);
  EXPECT_NEAR(r.master_q_wxyz[3], std::sin(0.2), 1e-12);
  EXPECT_DOUBLE_EQ(r.master_twist[4], 0.5);
  EXPECT_EQ(r.clutch, 1);
  for (double w : r.master_wrench) EXPECT_TRUE(std::isnan(w));  // the device is the master's
  EXPECT_EQ(r.cue_wrench, (std::array<double, 6>{1, 2, 3, 0.1, 0.2, 0.3}));
  EXPECT_DOUBLE_EQ(r.base_p_tool_m[0], 0.4);
  EXPECT_NEAR(r.base_q_tool_wxyz[1], std::sin(0.3), 1e-12);
  EXPECT_DOUBLE_EQ(r.base_p_object_m[1], 0.2);
  EXPECT_NEAR(r.base_q_object_wxyz[3], std::sin(0.25), 1e-12);
  EXPECT_EQ(r.lambda, (std::array<double, 6>{0.11, 0.22, 0.33, 0, 0, 0}));  // the slave's λ, not the master's
  EXPECT_EQ(r.cues, (std::array<double, 6>{-1.5, 2.5, -3.5, 0, 0, 0}));
  EXPECT_EQ(r.operator_dof, 3);
  EXPECT_DOUBLE_EQ(r.cost_H, 0.625);
  EXPECT_DOUBLE_EQ(r.distance_m, 0.075);
  EXPECT_DOUBLE_EQ(r.gripper_opening_m, 0.031);
  EXPECT_EQ(r.step_result, 2);
  EXPECT_EQ(r.guard_flags, 0x5u);
  EXPECT_EQ(r.task_status, 1);
  EXPECT_EQ(r.slave_status, 3);
  EXPECT_EQ(r.close_gripper, 1);
  EXPECT_EQ(r.gripper_closed, 1);
  EXPECT_EQ(r.object_grasped, 1);
  EXPECT_EQ(r.table_contact, 1);
  EXPECT_EQ(r.energy_in_J, (std::array<double, 6>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(r.energy_out_J, (std::array<double, 6>{0.5, 1.5, 2.5, 3.5, 4.5, 5.5}));
  EXPECT_EQ(r.guidance_unavailable, guidance_bit("mode") | guidance_bit("compute_s"));

  // Before the first command: no master pose or twist (NaN), no clutch.
  fill_from_slave({0, 1, 0}, 6, s, false, c, energies(), r);
  for (double v : r.master_x) EXPECT_TRUE(std::isnan(v));
  for (double v : r.master_twist) EXPECT_TRUE(std::isnan(v));
  for (double v : r.master_q_wxyz) EXPECT_TRUE(std::isnan(v));
  EXPECT_EQ(r.clutch, 0);
  EXPECT_DOUBLE_EQ(r.q_rad[0], 0.1);  // the slave's own state is there

  // Through the slave's channels: ten, /nudge/master/wrench NaN and marked, the cue wrench
  // on its own topic, mode and compute_s NaN in /nudge/guidance, the rest as filled.
  fill_from_slave({42, 5'000'000'123, 1'000'321}, 6, s, true, c, energies(), r);
  const auto ch = ros2_channels({"a", "b", "c", "d", "e", "f"}, slave_channel_options(Pose::Identity()));
  ASSERT_EQ(ch.size(), 10u);
  EXPECT_EQ(ch.back().topic, "/nudge/cue_wrench");
  for (const auto& x : ch) {
    if (x.topic == "/nudge/master/wrench") {
      EXPECT_EQ(x.metadata.at("unavailable"), "wrench");
    }
  }
  for (double w : wrench_of(ch, "/nudge/master/wrench", r)) EXPECT_TRUE(std::isnan(w));
  EXPECT_EQ(wrench_of(ch, "/nudge/cue_wrench", r), r.cue_wrench);
  const auto g = guidance_of(ch, r);
  EXPECT_TRUE(std::isnan(g[gi("mode")]));
  EXPECT_TRUE(std::isnan(g[gi("compute_s")]));
  EXPECT_DOUBLE_EQ(g[gi("lambda_2")], 0.33);
  EXPECT_DOUBLE_EQ(g[gi("cue_1")], 2.5);
  EXPECT_DOUBLE_EQ(g[gi("cost_H")], 0.625);
  EXPECT_DOUBLE_EQ(g[gi("slave_status")], 3);
  EXPECT_DOUBLE_EQ(g[gi("table_contact")], 1);
  EXPECT_DOUBLE_EQ(g[gi("energy_in_J_5")], 6);
  EXPECT_DOUBLE_EQ(g[gi("energy_out_J_0")], 0.5);
  EXPECT_DOUBLE_EQ(g[gi("tick")], 42);
  EXPECT_DOUBLE_EQ(g[gi("period_s")], 1'000'321e-9);
}

TEST(McapNodeFill, MasterEveryFieldLandsInItsPlace) {
  const net::StateMsg s = hand_built_state();
  const net::CommandMsg c = hand_built_command();
  hw::MasterSample m;
  m.valid = true;
  m.x << 0.05, 0.04, 0.03, 0.4, 0.0, 0.0;  // 0.4 rad about x
  m.xd << -1, -2, -3, -4, -5, -6;
  m.clutch = true;
  const Wrench tau = (Wrench() << 4, 5, 6, 0.4, 0.5, 0.6).finished();
  const Wrench f = (Wrench() << 0.1, 0.2, 0.3, 0.01, 0.02, 0.03).finished();
  TickRecord r;
  fill_from_master({9, 77, 999'000}, 6, m, tau, f, c, energies(), true, s, r);
  EXPECT_EQ(r.tick, 9u);
  EXPECT_EQ(r.t_ns, 77);
  EXPECT_EQ(r.period_ns, 999'000);
  EXPECT_EQ(r.n_joints, 6);
  EXPECT_EQ(r.master_x, (std::array<double, 6>{0.05, 0.04, 0.03, 0.4, 0, 0}));
  EXPECT_DOUBLE_EQ(r.master_p_m[0], 0.05);
  EXPECT_NEAR(r.master_q_wxyz[0], std::cos(0.2), 1e-12);
  EXPECT_NEAR(r.master_q_wxyz[1], std::sin(0.2), 1e-12);
  EXPECT_EQ(r.master_twist, (std::array<double, 6>{-1, -2, -3, -4, -5, -6}));
  EXPECT_EQ(r.clutch, 1);
  EXPECT_EQ(r.master_wrench, (std::array<double, 6>{4, 5, 6, 0.4, 0.5, 0.6}));
  EXPECT_EQ(r.cue_wrench, (std::array<double, 6>{0.1, 0.2, 0.3, 0.01, 0.02, 0.03}));
  EXPECT_EQ(r.lambda, (std::array<double, 6>{0.7, 0.8, 0.9, 0, 0, 0}));  // the master's own λ
  EXPECT_EQ(r.operator_dof, 3);
  EXPECT_EQ(r.close_gripper, 1);  // the gripper command it sent
  EXPECT_EQ(r.energy_in_J, (std::array<double, 6>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(r.energy_out_J, (std::array<double, 6>{0.5, 1.5, 2.5, 3.5, 4.5, 5.5}));
  // The slave's state as received.
  EXPECT_DOUBLE_EQ(r.q_rad[5], 0.6);
  EXPECT_DOUBLE_EQ(r.qd_rad_s[1], -0.02);
  EXPECT_DOUBLE_EQ(r.qd_command_rad_s[2], 0.06);
  EXPECT_DOUBLE_EQ(r.base_p_tool_m[2], 0.3);
  EXPECT_DOUBLE_EQ(r.base_p_object_m[0], 0.5);
  EXPECT_EQ(r.cues, (std::array<double, 6>{-1.5, 2.5, -3.5, 0, 0, 0}));
  EXPECT_DOUBLE_EQ(r.cost_H, 0.625);
  EXPECT_DOUBLE_EQ(r.gripper_opening_m, 0.031);
  EXPECT_EQ(r.step_result, 2);
  EXPECT_EQ(r.guard_flags, 0x5u);
  EXPECT_EQ(r.gripper_closed, 1);
  EXPECT_EQ(r.object_grasped, 1);
  // Not on the link: never the slave-local values of the hand-built state.
  EXPECT_TRUE(std::isnan(r.distance_m));
  EXPECT_EQ(r.table_contact, 0);
  EXPECT_EQ(r.slave_status, 0);
  std::uint64_t never = 0;
  for (auto n : kMasterUnavailable) never |= guidance_bit(n);
  EXPECT_EQ(r.guidance_unavailable, never);

  const auto ch = ros2_channels({"a", "b", "c", "d", "e", "f"}, master_channel_options());
  ASSERT_EQ(ch.size(), 10u);
  EXPECT_EQ(wrench_of(ch, "/nudge/master/wrench", r), r.master_wrench);
  EXPECT_EQ(wrench_of(ch, "/nudge/cue_wrench", r), r.cue_wrench);
  auto g = guidance_of(ch, r);
  for (auto n : kMasterUnavailable) EXPECT_TRUE(std::isnan(g[gi(n)])) << n;
  EXPECT_DOUBLE_EQ(g[gi("cue_2")], -3.5);
  EXPECT_DOUBLE_EQ(g[gi("object_grasped")], 1);
  EXPECT_DOUBLE_EQ(g[gi("lambda_0")], 0.7);

  // Before the first state, and with an invalid device sample: the slave's fields and the
  // handle are NaN (flagged in /nudge/guidance), the master's own fields are there.
  m.valid = false;
  fill_from_master({10, 78, 1'000'000}, 6, m, tau, f, c, energies(), false, s, r);
  for (const auto* a : {&r.q_rad, &r.qd_rad_s, &r.qd_command_rad_s})
    for (double v : *a) EXPECT_TRUE(std::isnan(v));
  for (double v : r.base_p_tool_m) EXPECT_TRUE(std::isnan(v));
  for (double v : r.base_q_object_wxyz) EXPECT_TRUE(std::isnan(v));
  for (double v : r.master_x) EXPECT_TRUE(std::isnan(v));
  for (double v : r.master_q_wxyz) EXPECT_TRUE(std::isnan(v));
  EXPECT_TRUE(std::isnan(r.cost_H));
  EXPECT_EQ(r.object_grasped, 0);
  EXPECT_EQ(r.clutch, 0);
  EXPECT_EQ(r.master_wrench, (std::array<double, 6>{4, 5, 6, 0.4, 0.5, 0.6}));
  g = guidance_of(ch, r);
  for (auto n : {"cue_0", "cost_H", "step_result", "guard_flags", "gripper_opening_m", "gripper_closed",
                 "object_grasped"})
    EXPECT_TRUE(std::isnan(g[gi(n)])) << n;
  EXPECT_DOUBLE_EQ(g[gi("lambda_1")], 0.8);
  EXPECT_DOUBLE_EQ(g[gi("close_gripper")], 1);
  EXPECT_DOUBLE_EQ(g[gi("tick")], 10);
}
