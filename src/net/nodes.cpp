#include "nudge/net/nodes.hpp"

#include <cmath>
#include <stdexcept>

namespace nudge::net {

Wrench cue_wrench(const control::CouplingParams& p, const control::AxisMap& map, const DirVec& cues) noexcept {
  Wrench w = Wrench::Zero();
  if (cues.size() != map.dof || !cues.allFinite()) return w;
  for (int i = 0; i < map.dof; ++i) w[map.axis[i]] += p.cue_gain * map.sign[i] * cues[i];
  return w;
}

bool saturate(const control::CouplingParams& p, Wrench& tau) noexcept {
  bool sat = false;
  const double f = tau.head<3>().norm(), t = tau.tail<3>().norm();
  if (f > p.max_force_N) {
    tau.head<3>() *= p.max_force_N / f;
    sat = true;
  }
  if (t > p.max_torque_Nm) {
    tau.tail<3>() *= p.max_torque_Nm / t;
    sat = true;
  }
  return sat;
}

// ------------------------------------------------------------------------------- slave

SlaveNode::SlaveNode(control::Controller& controller, hw::Slave& slave, const SlaveNodeConfig& config,
                     std::uint64_t session)
    : controller_(controller),
      slave_(slave),
      cfg_(config),
      session_(session),
      gate_(config.link),
      pc_(config.passivity, controller.config().dt_s) {
  if (!(std::isfinite(config.resume_ramp_s) && config.resume_ramp_s >= 0.0))
    throw std::invalid_argument("SlaveNode: resume_ramp_s must be >= 0");
  const int k = controller.axis_map().dof;
  out_.lambda.setZero(k);
  out_.cues.setZero(k);
}

void SlaveNode::step(std::int64_t now_ns, bool have, const Received<CommandMsg>& cmd, StateMsg& st) noexcept {
  ++c_.ticks;
  const double dt = controller_.config().dt_s;
  const bool follow = gate_.update(have, cmd.arrival, now_ns);
  if (follow && !was_following_) {
    // A short gap in the same session (a burst of losses) resumes where it left off: the
    // operator kept commanding and the CommandGuard accelerates from rest at its limits.
    // The input ramp is for starts, new sessions and long gaps, where the handle may be
    // anywhere.
    const bool short_gap = c_.resumes > 0 && cmd.arrival.session == last_session_ &&
                           static_cast<double>(now_ns - stop_ns_) * 1e-9 < cfg_.short_gap_s;
    if (short_gap) {
      ++c_.short_gap_resumes;
    } else {
      resume_ns_ = now_ns;
      pv_offset_.setZero();  // the input ramps in from zero: no jump
    }
    ++c_.resumes;
  }
  if (!follow && was_following_) {
    ++c_.stops;
    stop_ns_ = now_ns;
  }
  if (follow) last_session_ = cmd.arrival.session;
  was_following_ = follow;

  const hw::SlaveState& s = slave_.state();
  in_.q = s.q;
  // The object pose source is asked every tick (its staleness runs on this clock), followed or not.
  const bool object_sensed = object_source_ == nullptr || object_source_->sense(s, now_ns, sensed_T_object_);
  have_sensed_ = have_sensed_ || (object_source_ != nullptr && object_sensed);
  in_.base_T_object = have_sensed_ ? sensed_T_object_ : s.base_T_object;
  const bool vv = controller_.config().coupling.mode == control::CouplingMode::kVelocityVelocity;
  if (follow) {
    ++c_.following_ticks;
    in_.stop = false;
    // Ramp the operator's input in after a (re)start so a handle held off-centre (PV) or
    // moving (VV) does not step the robot.
    double g = 1.0;
    if (cfg_.resume_ramp_s > 0.0) {
      g = static_cast<double>(now_ns - resume_ns_) * 1e-9 / cfg_.resume_ramp_s;
      g = g < 0.0 ? 0.0 : (g > 1.0 ? 1.0 : g);
    }
    Vec6 x = cmd.msg.master.x;
    Vec6 xd = cmd.msg.master.xd;
    if (vv) {
      xd = pc_.filter(xd, f_prev_, cmd.msg.energy_in_J);  // the admittance-type PC acts on ẋ
    } else {
      // PV is a position-type command: λ follows x_M. The channel's slave port delivers
      // ẋ_M (the velocity the master port observed); the passivity controller corrects that
      // velocity and the correction is integrated into an offset on x_M (position-based
      // TDPA). A drift compensator pulls the offset back, through the same controller, so
      // the return can only use energy the channel has.
      Vec6 v_drift = Vec6::Zero();
      if (cfg_.pv_drift_tau_s > 0.0) {
        v_drift = -pv_offset_ / cfg_.pv_drift_tau_s;
        v_drift = v_drift.cwiseMax(-cfg_.pv_drift_max_rate).cwiseMin(cfg_.pv_drift_max_rate);
      }
      const Vec6 v_in = xd.allFinite() ? Vec6(xd + v_drift) : xd;
      const Vec6 v = pc_.filter(v_in, f_prev_, cmd.msg.energy_in_J);
      if (xd.allFinite() && v.allFinite()) pv_offset_ += (v - xd) * dt;
      x += pv_offset_;
      xd = v;
    }
    v_port_ = xd.allFinite() ? xd : Vec6::Zero();
    in_.master.x = g * x;
    in_.master.xd = g * xd;
    in_.master.clutch = cmd.msg.master.clutch;
    in_.object_valid = object_sensed;
    close_gripper_ = cmd.msg.close_gripper;
  } else {
    // Stale or not yet continuous: emergency stop. The controller ramps the joint command
    // to rest within stop_time_s (3 ms), all joints together, with zero cues; the stop
    // budget (last command -> zero velocity <= 10 ms) is in docs/distributed.md. The
    // gripper keeps its state (opening it would drop a lifted object).
    in_.stop = true;
    in_.master = control::MasterState{};
    in_.object_valid = false;
    v_port_.setZero();
    pc_.observe(Vec6::Zero(), f_prev_);
  }
  const control::StepResult r = controller_.step(in_, out_);
  if (control::is_error(r) && follow) ++c_.controller_stops;  // invalid input

  if (cfg_.hold_on_grasp && s.object_grasped != hold_) {
    hold_ = s.object_grasped;
    controller_.set_hold(hold_);
  }
  hw::SlaveCommand sc;
  sc.qd = out_.qd_command;
  sc.close_gripper = close_gripper_;
  const hw::SlaveStatus slave_status = slave_.step(sc, dt);

  const control::CouplingParams& cp = controller_.config().coupling;
  const control::AxisMap& map = controller_.axis_map();
  f_prev_ = cue_wrench(cp, map, out_.cues);

  const hw::SlaveState& s2 = slave_.state();
  st.session = session_;
  st.sequence = ++seq_;
  st.stamp_ns = now_ns;
  st.command_sequence_echo = have ? cmd.msg.sequence : 0;
  st.command_stamp_echo_ns = have ? cmd.msg.stamp_ns : 0;
  st.command_hold_ns = have ? now_ns - cmd.arrival.arrival_ns : 0;
  st.q = s2.q;
  st.qd = s2.qd;
  st.qd_command = out_.qd_command;
  st.gripper_opening_m = s2.gripper_opening_m;
  st.gripper_closed = s2.gripper_closed;
  st.object_grasped = s2.object_grasped;
  st.base_T_tool = out_.base_T_tool;
  st.base_T_object = have_sensed_ ? sensed_T_object_ : s2.base_T_object;
  st.cue_dof = map.dof;
  st.cues.setZero();
  st.operator_basis.setZero();
  for (int i = 0; i < map.dof && i < out_.cues.size(); ++i) st.cues[i] = out_.cues[i];
  for (int j = 0; j < out_.task.basis.cols() && j < 6; ++j) st.operator_basis.col(j) = out_.task.basis.col(j);
  st.cue_wrench = follow ? f_prev_ : Wrench::Zero();
  st.cost = out_.cost;
  st.link_state = follow ? LinkState::kFollowing : LinkState::kWaiting;
  st.step_result = static_cast<std::uint8_t>(r);
  st.guard_flags = out_.guard_flags;
  st.energy_in_J = pc_.energy().in;
  st.energy_out_J = pc_.energy().out;
  st.lambda.setZero();
  for (int i = 0; i < out_.lambda.size() && i < 6; ++i) st.lambda[i] = out_.lambda[i];
  st.distance_m = out_.task.distance_m;
  st.task_status = static_cast<std::uint8_t>(out_.task.status);
  st.slave_status = static_cast<std::uint8_t>(slave_status);
  st.close_gripper = close_gripper_;
  st.table_contact = s2.table_contact;
  // The acknowledgement: the master whose commands this slave accepts (the receiver's bound
  // sender; none after a release).
  st.commander_session = have && !cmd.arrival.released ? cmd.arrival.session : 0;
}

// ------------------------------------------------------------------------------ master

MasterNode::MasterNode(hw::MasterDevice& device, const MasterNodeConfig& config, std::uint64_t session)
    : device_(device),
      cfg_(config),
      session_(session),
      fader_(config.link, config.dt_s),
      pc_(config.passivity, config.dt_s) {
  if (!config.map.valid()) throw std::invalid_argument("MasterNode: invalid axis map");
  zero_cues_.setZero(config.map.dof);
}

bool MasterNode::step(std::int64_t now_ns, bool have, const Received<StateMsg>& st, CommandMsg& cmd) noexcept {
  ++c_.ticks;
  if (!device_.read(sample_, now_ns)) ++c_.missed_reads;
  const bool sample_ok = sample_.valid && sample_.x.allFinite() && sample_.xd.allFinite();

  if (have && st.msg.sequence != last_state_seq_) {
    last_state_seq_ = st.msg.sequence;
    ++c_.states;
    if (st.msg.session != 0 && st.msg.command_stamp_echo_ns > 0) {
      rtt_total_.add(st.arrival.arrival_ns - st.msg.command_stamp_echo_ns);
      rtt_transport_.add(st.arrival.arrival_ns - st.msg.command_stamp_echo_ns - st.msg.command_hold_ns);
    }
  }
  const double g = fader_.update(have, st.arrival, now_ns);
  if (fader_.fresh()) ++c_.fresh_ticks;

  control::MasterState m;
  if (sample_ok) {
    m.x = sample_.x;
    m.xd = sample_.xd;
    m.clutch = sample_.clutch;
  }
  // Local part (no network): centring spring, damping, blocked axes.
  Wrench tau;
  bool sat = false;
  control::master_feedback(cfg_.coupling, cfg_.map, m, zero_cues_, tau, sat);
  // Cues from the slave: faded when stale, passivity-controlled against delay.
  Wrench f = Wrench::Zero();
  if (have && !m.clutch && st.msg.cue_wrench.allFinite()) f = g * st.msg.cue_wrench;
  const Vec6 remote = have ? st.msg.energy_in_J : Vec6::Zero();
  f = pc_.filter(f, m.xd, remote);
  f_channel_ = f;
  tau_ = tau + f;
  saturate(cfg_.coupling, tau_);
  device_.write(tau_);

  cmd.session = session_;
  cmd.sequence = ++seq_;
  cmd.stamp_ns = now_ns;
  cmd.master = m;
  cmd.close_gripper = sample_ok && sample_.gripper;
  DirVec lambda;
  control::operator_commands(cfg_.coupling, cfg_.map, m, lambda);
  cmd.lambda_dof = static_cast<int>(lambda.size());
  cmd.lambda.setZero();
  for (int i = 0; i < lambda.size(); ++i) cmd.lambda[i] = lambda[i];
  cmd.energy_in_J = pc_.energy().in;
  cmd.state_sequence_echo = last_state_seq_;
  // A take-over request stands until the slave names this master as its commander.
  if (handover_ == Handover::kTakeOver && have && st.msg.commander_session == session_) handover_ = Handover::kNone;
  cmd.handover = handover_;
  // Without a usable device reading nothing is sent: the slave sees the stream go stale and
  // stops (a neutral command would leave the autonomy running without an operator).
  return sample_ok;
}

void MasterNode::release_command(std::int64_t now_ns, CommandMsg& cmd) noexcept {
  cmd = CommandMsg{};
  cmd.session = session_;
  cmd.sequence = ++seq_;
  cmd.stamp_ns = now_ns;
  cmd.lambda_dof = cfg_.map.dof;
  cmd.energy_in_J = pc_.energy().in;
  cmd.state_sequence_echo = last_state_seq_;
  cmd.handover = Handover::kRelease;
}

}  // namespace nudge::net
