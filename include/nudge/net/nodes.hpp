#pragma once
// The tick logic of the two processes, independent of the transport: `nudge slave` and
// `nudge master` run them over DDS, tests run them over the in-process ChannelModel with a
// fake clock.
//
// Where the law runs: on the slave. SlaveNode::step runs Controller::step with the newest
// master sample, so the cues f = −∇H(q)ᵀ J_G⁻¹ n_i use the slave's current q and the
// commands act on the robot without a second network hop; it sends back q, poses and the
// cues. MasterNode renders the cues with its local spring and damping (which need no
// network), through a fader (stale state) and a time-domain passivity controller (delay).
// docs/distributed.md explains the choice.
#include <cstdint>

#include "nudge/control/controller.hpp"
#include "nudge/hw/master_device.hpp"
#include "nudge/hw/object_source.hpp"
#include "nudge/hw/slave.hpp"
#include "nudge/net/link.hpp"
#include "nudge/net/messages.hpp"
#include "nudge/net/passivity.hpp"
#include "nudge/net/transport.hpp"
#include "nudge/runtime/timing.hpp"

namespace nudge::net {

struct SlaveNodeConfig {
  LinkParams link;
  PassivityParams passivity;
  double resume_ramp_s = 0.2;  // operator input ramps in after each (re)start...
  // ...except after a short gap of the same session (a burst of losses): the operator has
  // kept commanding, and the CommandGuard already accelerates from rest at its limits.
  double short_gap_s = 0.1;
  // PV: the position offset the slave-side passivity controller has accumulated is pulled
  // back with this time constant, through the passivity controller (so never actively).
  double pv_drift_tau_s = 0.5;
  Vec6 pv_drift_max_rate = (Vec6() << 0.05, 0.05, 0.05, 0.2, 0.2, 0.2).finished();  // m/s, rad/s
  bool hold_on_grasp = true;   // Controller::set_hold(true) while the slave holds the object
};

struct SlaveNodeCounters {
  std::uint64_t ticks = 0, following_ticks = 0, stops = 0, resumes = 0, controller_stops = 0;
  std::uint64_t short_gap_resumes = 0;  // resumes without the input ramp (short gap)
};

class SlaveNode {
 public:
  // controller and slave must outlive the node; the slave must be reset. session: random.
  SlaveNode(control::Controller& controller, hw::Slave& slave, const SlaveNodeConfig& config, std::uint64_t session);

  // One tick (real-time). have/cmd: the newest accepted command, if any ever arrived.
  // Fills `state` for publication.
  void step(std::int64_t now_ns, bool have, const Received<CommandMsg>& cmd, StateMsg& state) noexcept;

  // A constraint cost of the slave backend (slaves::SlaveSetup::extra_cost, e.g. MuJoCo's
  // table), added to H(q) like the joint limits; null: none. Non-RT; not owned.
  void set_extra_cost(const control::CostTerm* cost) noexcept { in_.extra_cost = cost; }
  // Where the controller gets the object pose (a ROS 2 tracker, a simulated camera), as
  // runtime::ControlLoop::set_object_source: no pose from it (none yet, stale) -> the
  // autonomy holds still. The state then carries the source's newest pose (the slave's own
  // before the source's first). Null (the default): the slave's own object pose. Non-RT;
  // not owned; it must outlive the node.
  void set_object_source(hw::ObjectPoseSource* source) noexcept { object_source_ = source; }

  bool following() const noexcept { return gate_.following(); }
  const SlaveNodeCounters& counters() const noexcept { return c_; }
  const SlavePassivity& passivity() const noexcept { return pc_; }
  const control::ControlOutput& output() const noexcept { return out_; }
  // PV: offset added to the received x_M by the slave-side passivity controller (master axes).
  const Vec6& pv_offset() const noexcept { return pv_offset_; }
  // Cue force (master axes) the slave port applied in the last tick.
  const Wrench& cue_force() const noexcept { return f_prev_; }
  // Velocity the slave port delivered in the last tick (after the passivity controller).
  const Vec6& port_velocity() const noexcept { return v_port_; }

 private:
  control::Controller& controller_;
  hw::Slave& slave_;
  SlaveNodeConfig cfg_;
  std::uint64_t session_;
  std::uint64_t seq_ = 0;
  CommandGate gate_;
  SlavePassivity pc_;
  control::ControlInput in_;
  control::ControlOutput out_;
  hw::ObjectPoseSource* object_source_ = nullptr;
  Pose sensed_T_object_ = Pose::Identity();  // the source's newest pose (valid once have_sensed_)
  bool have_sensed_ = false;
  Wrench f_prev_ = Wrench::Zero();  // cue force of the previous tick (master axes)
  Vec6 pv_offset_ = Vec6::Zero();
  Vec6 v_port_ = Vec6::Zero();
  std::int64_t resume_ns_ = 0, stop_ns_ = 0;
  std::uint64_t last_session_ = 0;
  bool was_following_ = false;
  bool close_gripper_ = false;
  bool hold_ = false;
  SlaveNodeCounters c_;
};

struct MasterNodeConfig {
  LinkParams link;
  PassivityParams passivity;
  double dt_s = 1e-3;
  control::CouplingParams coupling;
  control::AxisMap map;
};

struct MasterNodeCounters {
  std::uint64_t ticks = 0, missed_reads = 0, states = 0, fresh_ticks = 0;
};

class MasterNode {
 public:
  MasterNode(hw::MasterDevice& device, const MasterNodeConfig& config, std::uint64_t session);

  // One tick (real-time): reads the device, renders τ from the newest state, writes the
  // device, fills the command. Returns false when the device gave no valid sample: then
  // publish nothing, so that the slave stops.
  bool step(std::int64_t now_ns, bool have, const Received<StateMsg>& state, CommandMsg& cmd) noexcept;

  // Handover::kTakeOver: ask a slave bound to a master that went silent to follow this one
  // (kept until the slave acknowledges); kRelease: release the link (the last commands at
  // exit). Non-real-time callers, between ticks.
  void set_handover(Handover h) noexcept { handover_ = h; }
  Handover handover() const noexcept { return handover_; }
  // A command that releases the link (neutral handle, the next sequence number): the slave
  // stops at once and is free for another master. Send a few at exit (best effort).
  void release_command(std::int64_t now_ns, CommandMsg& cmd) noexcept;
  std::uint64_t session() const noexcept { return session_; }

  const hw::MasterSample& sample() const noexcept { return sample_; }
  const Wrench& wrench() const noexcept { return tau_; }
  // The channel's part of it in the last tick: the cues after fader and passivity controller.
  const Wrench& channel_force() const noexcept { return f_channel_; }
  double cue_gain() const noexcept { return fader_.gain(); }
  const MasterPassivity& passivity() const noexcept { return pc_; }
  const MasterNodeCounters& counters() const noexcept { return c_; }
  // Round trips measured from the slave's echoes (transport only: the command's time at the
  // slave is subtracted) and end to end (command send -> state arrival, includes the ticks).
  const runtime::TimingHistogram& rtt_transport() const noexcept { return rtt_transport_; }
  const runtime::TimingHistogram& rtt_end_to_end() const noexcept { return rtt_total_; }

 private:
  hw::MasterDevice& device_;
  MasterNodeConfig cfg_;
  std::uint64_t session_;
  std::uint64_t seq_ = 0, last_state_seq_ = 0;
  Handover handover_ = Handover::kNone;
  CueFader fader_;
  MasterPassivity pc_;
  hw::MasterSample sample_;
  Wrench tau_ = Wrench::Zero();
  Wrench f_channel_ = Wrench::Zero();
  DirVec zero_cues_;
  runtime::TimingHistogram rtt_transport_{20000, 10000}, rtt_total_{20000, 10000};  // 10 µs bins to 200 ms
  MasterNodeCounters c_;
};

// f (λ space) -> force on the master axes: axis map and cue gain, as master_feedback does.
Wrench cue_wrench(const control::CouplingParams& p, const control::AxisMap& map, const DirVec& cues) noexcept;
// Norm saturation of force and torque as the controller's coupling does.
bool saturate(const control::CouplingParams& p, Wrench& tau) noexcept;

}  // namespace nudge::net
