#pragma once
// Filling a TickRecord from what `nudge slave` and `nudge master` have in their tick (the
// networked nodes, net::SlaveNode / net::MasterNode, docs/recording.md): called by the tick
// itself, after the node's step, before mcap::Recorder::push. Real-time safe: no
// allocation, lock, I/O or exception (tests/mcap/test_recorder_no_alloc.cpp).
//
// What a side does not have is never written as a made-up value: doubles are NaN, and the
// /nudge/guidance fields are flagged unavailable, for every record (the channel options
// below) or for this record (TickRecord::guidance_unavailable, e.g. on the master before
// the first slave state arrived).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "nudge/hw/master_device.hpp"
#include "nudge/math/types.hpp"
#include "nudge/mcap/recorder.hpp"
#include "nudge/mcap/ros2_channels.hpp"
#include "nudge/net/messages.hpp"
#include "nudge/net/passivity.hpp"

namespace nudge::mcap {

// The program's own tick counter and times (steady clock ns).
struct TickTimes {
  std::uint64_t tick = 0;       // consecutive, from 0
  std::int64_t t_ns = 0;        // the tick's time (run_periodic's `now`)
  std::int64_t period_ns = 0;   // since the previous tick (0 for the first)
};

// Bit of a /nudge/guidance field in TickRecord::guidance_unavailable (kGuidanceFields order).
constexpr std::uint64_t guidance_bit(std::string_view field) noexcept {
  for (std::size_t k = 0; k < kGuidanceFields.size(); ++k)
    if (kGuidanceFields[k] == field) return std::uint64_t{1} << k;
  return 0;
}

// `nudge slave`, after SlaveNode::step(now, have, cmd, state):
//   state         the StateMsg the step filled (published): q, measured qd, qd_command, λ,
//                 cues, cue_dof, H(q), distance, tool and object poses, gripper and contact
//                 flags, step result, slave and task status, guard flags, cue_wrench
//   have_command  a command ever arrived; command: the newest one. Its x_M and ẋ_M (as
//                 received, before the slave's resume ramp and PV offset) are the master
//                 pose and twist; NaN before the first command
//   energy        node.passivity().energy(): the slave port's energies
// master_wrench (the device's wrench: the device is remote) is not the slave's: it is set
// to NaN here, and slave_channel_options marks it unavailable; mode and compute_s are
// flagged unavailable in every record.
void fill_from_slave(const TickTimes& t, int n_joints, const net::StateMsg& state, bool have_command,
                     const net::CommandMsg& command, const net::PortEnergy& energy, TickRecord& out) noexcept;

// `nudge master`, after MasterNode::step(now, have, received, cmd):
//   sample         node.sample(): the handle's x_M and ẋ_M (NaN while the sample is invalid)
//   device_wrench  node.wrench(): what the device was sent
//   channel_force  node.channel_force(): the cues after the fader and passivity controller
//   command        the command the step filled: λ as the master computed it, lambda_dof,
//                  the gripper command
//   energy         node.passivity().energy(): the master port's energies
//   have_state     a slave state ever arrived; state: the newest one (q, qd, qd_command,
//                  cues, cue_dof, H(q), poses, gripper flags, step result, guard flags).
//                  Before the first: those fields NaN / flagged unavailable in this record.
// What the slave's state does not carry on the link (slave and task status, distance, table
// contact) and what the master has no notion of (mode, compute_s): master_channel_options.
void fill_from_master(const TickTimes& t, int n_joints, const hw::MasterSample& sample, const Wrench& device_wrench,
                      const Wrench& channel_force, const net::CommandMsg& command, const net::PortEnergy& energy,
                      bool have_state, const net::StateMsg& state, TickRecord& out) noexcept;

// The /nudge/guidance fields each side never has.
inline constexpr std::array<std::string_view, 2> kSlaveUnavailable = {"mode", "compute_s"};
inline constexpr std::array<std::string_view, 6> kMasterUnavailable = {"mode",       "slave_status",  "task_status",
                                                                      "distance_m", "table_contact", "compute_s"};

// Channel options of the two recordings (stamp_offset_ns still to be set by the caller).
// slave: flange_T_tool (the model's, so that /tf in the file is the live /tf's), no device
// wrench, kSlaveUnavailable, /nudge/cue_wrench. master: kMasterUnavailable, /nudge/cue_wrench.
Ros2ChannelOptions slave_channel_options(const Pose& flange_T_tool);
Ros2ChannelOptions master_channel_options();

}  // namespace nudge::mcap
