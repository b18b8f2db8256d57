// C++ <-> IDL (C) conversion of the nudge messages, shared by the DDS endpoints and the
// raw-CDR fuzz target.
#include "wire.hpp"

#include <dds/ddsi/ddsi_serdata.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

namespace nudge::net::wire {

char kEmptyFrame[] = "";

const char* to_sample(const ddsi_serdata* sd, const dds_topic_descriptor_t* desc, void* sample, std::size_t sample_size) {
  std::memset(sample, 0, sample_size);
  if (sd == nullptr) return "malformed CDR (rejected by the deserializer)";
  if (ddsi_serdata_size(sd) < 4) return "no encapsulation header";
  unsigned char hdr[4];
  ddsi_serdata_to_ser(sd, 0, 4, hdr);
  // RTPS encapsulation identifier, big-endian on the wire: 0x0000 CDR_BE, 0x0001 CDR_LE.
  if (hdr[0] != 0 || hdr[1] > 1) return "unsupported encapsulation (only XCDR1 CDR_BE/CDR_LE)";
  if (!ddsi_serdata_to_sample(sd, sample, nullptr, nullptr)) {
    dds_sample_free(sample, desc, DDS_FREE_CONTENTS);
    return "CDR does not deserialize into the type";
  }
  return nullptr;
}

void to_ros_time(builtin_interfaces_msg_dds__Time_& t) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  t.sec = static_cast<std::int32_t>(ns / 1000000000);
  t.nanosec = static_cast<std::uint32_t>(ns % 1000000000);
}

namespace {

void to_wire(const Pose& p, geometry_msgs_msg_dds__Pose_& w) {
  const Eigen::Quaterniond q(p.rotation());
  w.position = {p.translation().x(), p.translation().y(), p.translation().z()};
  w.orientation = {q.x(), q.y(), q.z(), q.w()};
}
Pose from_wire(const geometry_msgs_msg_dds__Pose_& w) {
  Pose p = Pose::Identity();
  Eigen::Quaterniond q(w.orientation.w, w.orientation.x, w.orientation.y, w.orientation.z);
  const double n = q.norm();
  // A malformed quaternion must not turn into a shear; NaN propagates and is rejected by
  // the consumer's finiteness checks.
  if (std::isfinite(n) && n > 1e-9)
    q.coeffs() /= n;
  else
    q.coeffs().setConstant(std::numeric_limits<double>::quiet_NaN());
  p.linear() = q.toRotationMatrix();
  p.translation() = Vec3(w.position.x, w.position.y, w.position.z);
  return p;
}
template <int N>
void copy_out(const Eigen::Matrix<double, N, 1>& v, double (&a)[N]) {
  for (int i = 0; i < N; ++i) a[i] = v[i];
}
template <int N>
void copy_in(const double (&a)[N], Eigen::Matrix<double, N, 1>& v) {
  for (int i = 0; i < N; ++i) v[i] = a[i];
}
int clamp_dof(int k) { return k < 0 ? 0 : (k > 6 ? 6 : k); }

char kMasterFrame[] = "master";
char kBaseFrame[] = "base";

}  // namespace

void to_wire(const CommandMsg& m, nudge_msgs_msg_dds__OperatorCommand_& w) {
  to_ros_time(w.header.stamp);
  w.header.frame_id = kMasterFrame;
  w.send_steady_ns = m.stamp_ns;
  w.session = m.session;
  w.sequence_number = m.sequence;
  copy_out(m.master.x, w.handle_x);
  copy_out(m.master.xd, w.handle_xd);
  w.handle_twist.linear = {m.master.xd[0], m.master.xd[1], m.master.xd[2]};
  w.handle_twist.angular = {m.master.xd[3], m.master.xd[4], m.master.xd[5]};
  w.lambda_dof = static_cast<std::uint8_t>(clamp_dof(m.lambda_dof));
  copy_out(m.lambda, w.operator_lambda);
  w.clutch = m.master.clutch;
  w.close_gripper = m.close_gripper;
  copy_out(m.energy_in_J, w.energy_in_j);
  w.state_sequence_echo = m.state_sequence_echo;
  w.handover = static_cast<std::uint8_t>(m.handover);
  w.link_alarms = m.link_alarms;
  w.protocol_version = kProtocolVersion;
}
void from_wire(const nudge_msgs_msg_dds__OperatorCommand_& w, CommandMsg& m) {
  m.stamp_ns = w.send_steady_ns;
  m.session = w.session;
  m.sequence = w.sequence_number;
  copy_in(w.handle_x, m.master.x);
  copy_in(w.handle_xd, m.master.xd);
  m.master.clutch = w.clutch;
  m.lambda_dof = clamp_dof(w.lambda_dof);
  copy_in(w.operator_lambda, m.lambda);
  m.close_gripper = w.close_gripper;
  copy_in(w.energy_in_j, m.energy_in_J);
  m.state_sequence_echo = w.state_sequence_echo;
  m.handover = static_cast<Handover>(w.handover);  // out-of-range values: invalid_reason()
  m.link_alarms = w.link_alarms;
}
void to_wire(const StateMsg& m, nudge_msgs_msg_dds__SlaveState_& w) {
  to_ros_time(w.header.stamp);
  w.header.frame_id = kBaseFrame;
  w.send_steady_ns = m.stamp_ns;
  w.session = m.session;
  w.sequence_number = m.sequence;
  w.command_sequence_echo = m.command_sequence_echo;
  w.command_stamp_echo_ns = m.command_stamp_echo_ns;
  w.command_hold_ns = m.command_hold_ns;
  copy_out(m.q, w.q);
  copy_out(m.qd, w.qd);
  copy_out(m.qd_command, w.qd_command);
  w.gripper_opening_m = m.gripper_opening_m;
  w.gripper_closed = m.gripper_closed;
  w.object_grasped = m.object_grasped;
  to_wire(m.base_T_tool, w.base_pose_tool);
  to_wire(m.base_T_object, w.base_pose_object);
  w.cue_dof = static_cast<std::uint8_t>(clamp_dof(m.cue_dof));
  copy_out(m.cues, w.cues);
  for (int i = 0; i < 36; ++i) w.operator_basis[i] = m.operator_basis.data()[i];
  copy_out(m.cue_wrench, w.cue_wrench);
  w.cost = m.cost;
  w.link_state = static_cast<std::uint8_t>(m.link_state);
  w.step_result = m.step_result;
  w.guard_flags = m.guard_flags;
  copy_out(m.energy_in_J, w.energy_in_j);
  w.commander_session = m.commander_session;
  w.link_alarms = m.link_alarms;
  w.protocol_version = kProtocolVersion;
}
void from_wire(const nudge_msgs_msg_dds__SlaveState_& w, StateMsg& m) {
  m.stamp_ns = w.send_steady_ns;
  m.session = w.session;
  m.sequence = w.sequence_number;
  m.command_sequence_echo = w.command_sequence_echo;
  m.command_stamp_echo_ns = w.command_stamp_echo_ns;
  m.command_hold_ns = w.command_hold_ns;
  copy_in(w.q, m.q);
  copy_in(w.qd, m.qd);
  copy_in(w.qd_command, m.qd_command);
  m.gripper_opening_m = w.gripper_opening_m;
  m.gripper_closed = w.gripper_closed;
  m.object_grasped = w.object_grasped;
  m.base_T_tool = from_wire(w.base_pose_tool);
  m.base_T_object = from_wire(w.base_pose_object);
  m.cue_dof = clamp_dof(w.cue_dof);
  copy_in(w.cues, m.cues);
  for (int i = 0; i < 36; ++i) m.operator_basis.data()[i] = w.operator_basis[i];
  copy_in(w.cue_wrench, m.cue_wrench);
  m.cost = w.cost;
  m.link_state = w.link_state == 1 ? LinkState::kFollowing : LinkState::kWaiting;
  m.step_result = w.step_result;
  m.guard_flags = w.guard_flags;
  copy_in(w.energy_in_j, m.energy_in_J);
  m.commander_session = w.commander_session;
  m.link_alarms = w.link_alarms;
}

}  // namespace nudge::net::wire
