#include "nudge/mcap/node_fill.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>

#include "nudge/mcap/tick_fill.hpp"

namespace nudge::mcap {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void put_pose(const Pose& a_T_b, std::array<double, 3>& p_m, std::array<double, 4>& q_wxyz) noexcept {
  const Eigen::Quaterniond q(a_T_b.linear());
  for (int i = 0; i < 3; ++i) p_m[static_cast<std::size_t>(i)] = a_T_b.translation()[i];
  q_wxyz = {q.w(), q.x(), q.y(), q.z()};
}

template <std::size_t N>
void nan_fill(std::array<double, N>& a) noexcept {
  a.fill(kNaN);
}

template <std::size_t N>
void copy6(const Vec6& v, std::array<double, N>& a) noexcept {
  static_assert(N == 6);
  for (int i = 0; i < 6; ++i) a[static_cast<std::size_t>(i)] = v[i];
}

template <std::size_t N>
constexpr std::uint64_t bits_of(const std::array<std::string_view, N>& names) noexcept {
  std::uint64_t b = 0;
  for (const auto n : names) b |= guidance_bit(n);
  return b;
}

// The times and header fields both sides fill the same way.
void put_times(const TickTimes& t, int n_joints, TickRecord& out) noexcept {
  out.tick = t.tick;
  out.t_ns = t.t_ns;
  out.period_ns = t.period_ns;
  out.compute_ns = 0;  // flagged unavailable (compute_s)
  out.mode = 0;        // flagged unavailable (mode): no runtime::LoopMode in the networked nodes
  out.n_joints = std::clamp(n_joints, 0, kMaxDof);
}

// The slave's joints, poses, guidance and flags from a StateMsg.
void put_state(const net::StateMsg& s, TickRecord& out) noexcept {
  for (int i = 0; i < kMaxDof; ++i) {
    const auto j = static_cast<std::size_t>(i);
    out.q_rad[j] = s.q[i];
    out.qd_rad_s[j] = s.qd[i];
    out.qd_command_rad_s[j] = s.qd_command[i];
  }
  put_pose(s.base_T_tool, out.base_p_tool_m, out.base_q_tool_wxyz);
  put_pose(s.base_T_object, out.base_p_object_m, out.base_q_object_wxyz);
  copy6(s.cues, out.cues);
  out.operator_dof = s.cue_dof;
  out.cost_H = s.cost;
  out.gripper_opening_m = s.gripper_opening_m;
  out.gripper_closed = s.gripper_closed;
  out.object_grasped = s.object_grasped;
  out.step_result = s.step_result;
  out.guard_flags = s.guard_flags;
}

// The slave-state fields of a master record before the first state (and what they show in
// /nudge/guidance).
constexpr std::uint64_t kSlaveStateBits =
    bits_of(std::array<std::string_view, 12>{"cue_0", "cue_1", "cue_2", "cue_3", "cue_4", "cue_5", "cost_H",
                                             "step_result", "guard_flags", "gripper_opening_m", "gripper_closed",
                                             "object_grasped"});

}  // namespace

void fill_from_slave(const TickTimes& t, int n_joints, const net::StateMsg& s, bool have_command,
                     const net::CommandMsg& command, const net::PortEnergy& energy, TickRecord& out) noexcept {
  put_times(t, n_joints, out);
  put_state(s, out);
  copy6(s.lambda, out.lambda);
  out.distance_m = s.distance_m;
  out.slave_status = s.slave_status;
  out.task_status = s.task_status;
  out.close_gripper = s.close_gripper;
  out.table_contact = s.table_contact;
  copy6(energy.in, out.energy_in_J);
  copy6(energy.out, out.energy_out_J);
  copy6(s.cue_wrench, out.cue_wrench);
  nan_fill(out.master_wrench);  // the device is the master's
  if (have_command) {
    copy6(command.master.x, out.master_x);
    copy6(command.master.xd, out.master_twist);
    master_pose(command.master.x, out.master_p_m, out.master_q_wxyz);
  } else {
    nan_fill(out.master_x);
    nan_fill(out.master_twist);
    nan_fill(out.master_p_m);
    nan_fill(out.master_q_wxyz);
  }
  out.clutch = have_command && command.master.clutch;
  out.guidance_unavailable = bits_of(kSlaveUnavailable);
}

void fill_from_master(const TickTimes& t, int n_joints, const hw::MasterSample& sample, const Wrench& device_wrench,
                      const Wrench& channel_force, const net::CommandMsg& command, const net::PortEnergy& energy,
                      bool have_state, const net::StateMsg& s, TickRecord& out) noexcept {
  put_times(t, n_joints, out);
  if (sample.valid) {
    copy6(sample.x, out.master_x);
    copy6(sample.xd, out.master_twist);
    master_pose(sample.x, out.master_p_m, out.master_q_wxyz);
  } else {
    nan_fill(out.master_x);
    nan_fill(out.master_twist);
    nan_fill(out.master_p_m);
    nan_fill(out.master_q_wxyz);
  }
  out.clutch = sample.valid && sample.clutch;
  copy6(device_wrench, out.master_wrench);
  copy6(channel_force, out.cue_wrench);
  out.lambda.fill(0.0);
  for (int i = 0; i < 6; ++i) out.lambda[static_cast<std::size_t>(i)] = command.lambda[i];
  out.close_gripper = command.close_gripper;
  copy6(energy.in, out.energy_in_J);
  copy6(energy.out, out.energy_out_J);
  // Not on the link (net::StateMsg's slave-local fields) or not the master's: flagged in
  // every record by master_channel_options; the values are neutral.
  out.distance_m = kNaN;
  out.slave_status = 0;
  out.task_status = 0;
  out.table_contact = 0;
  out.guidance_unavailable = bits_of(kMasterUnavailable);
  if (have_state) {
    put_state(s, out);
    // λ and its dof are the master's own (command.lambda_dof), not the slave's cue_dof.
    out.operator_dof = command.lambda_dof;
    return;
  }
  nan_fill(out.q_rad);
  nan_fill(out.qd_rad_s);
  nan_fill(out.qd_command_rad_s);
  nan_fill(out.base_p_tool_m);
  nan_fill(out.base_q_tool_wxyz);
  nan_fill(out.base_p_object_m);
  nan_fill(out.base_q_object_wxyz);
  nan_fill(out.cues);
  out.operator_dof = command.lambda_dof;
  out.cost_H = kNaN;
  out.gripper_opening_m = kNaN;
  out.gripper_closed = out.object_grasped = 0;
  out.step_result = 0;
  out.guard_flags = 0;
  out.guidance_unavailable |= kSlaveStateBits;
}

namespace {
std::vector<std::string> names_of(const auto& a) { return {a.begin(), a.end()}; }
}  // namespace

Ros2ChannelOptions slave_channel_options(const Pose& flange_T_tool) {
  Ros2ChannelOptions o;
  o.flange_T_tool = flange_T_tool;
  o.master_wrench = false;
  o.cue_wrench = true;
  o.guidance_unavailable = names_of(kSlaveUnavailable);
  return o;
}

Ros2ChannelOptions master_channel_options() {
  Ros2ChannelOptions o;
  o.cue_wrench = true;
  o.guidance_unavailable = names_of(kMasterUnavailable);
  return o;
}

}  // namespace nudge::mcap
