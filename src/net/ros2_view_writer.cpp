#include "ros2_view_writer.hpp"

#include <stdexcept>
#include <utility>

#include "sensor_msgs/msg/JointState.h"
#include "std_msgs/msg/Float64MultiArray.h"
#include "std_msgs/msg/String.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "wire.hpp"

namespace nudge::net::detail {

namespace {

dds_qos_t* ros_qos(dds_durability_kind_t durability, std::int32_t depth) {
  dds_qos_t* q = dds_create_qos();
  // A reliable writer never blocks the calling thread for more than 1 ms on a slow reader.
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_durability(q, durability);
  return q;
}

}  // namespace

Ros2ViewWriter::Ros2ViewWriter(dds_entity_t participant, Ros2ViewWriterOptions options, const Check& check)
    : opt_(std::move(options)) {
  if (opt_.joint_names.empty() || opt_.joint_names.size() > static_cast<std::size_t>(kMaxDof))
    throw std::invalid_argument("ROS 2 topics: 1 to " + std::to_string(kMaxDof) + " joint names, got " +
                                std::to_string(opt_.joint_names.size()));
  std::string ns_prefix = "rt/";
  {
    std::string ns = opt_.ros_namespace;
    while (!ns.empty() && ns.front() == '/') ns.erase(ns.begin());
    while (!ns.empty() && ns.back() == '/') ns.pop_back();
    if (!ns.empty()) ns_prefix += ns + "/";
  }
  const auto make_writer = [&](const dds_topic_descriptor_t* desc, const std::string& topic, const dds_qos_t* q) {
    const dds_entity_t t = check(dds_create_topic(participant, desc, topic.c_str(), q, nullptr), "topic " + topic);
    return check(dds_create_writer(participant, t, q, nullptr), "writer " + topic);
  };
  for (std::size_t i = 0; i < frame_ids_.size(); ++i) frame_ids_[i] = std::string(runtime::kTfFrameIds[i]);
  if (opt_.joint_states) {
    // ROS 2 nodes use the default partition; reliable keep-last-1 matches both reliable and
    // best-effort subscribers and never blocks the writer (joint_state_broadcaster's QoS).
    dds_qos_t* q = ros_qos(DDS_DURABILITY_VOLATILE, 1);
    js_writer_ = make_writer(&sensor_msgs_msg_dds__JointState__desc, ns_prefix + "joint_states", q);
    dds_delete_qos(q);
    for (std::size_t i = 0; i < opt_.joint_names.size(); ++i) name_ptrs_[i] = opt_.joint_names[i].data();
  }
  if (opt_.tf_and_guidance) {
    // tf2_ros::TransformBroadcaster's QoS: reliable, volatile, keep last 100.
    dds_qos_t* q = ros_qos(DDS_DURABILITY_VOLATILE, 100);
    tf_writer_ = make_writer(&tf2_msgs_msg_dds__TFMessage__desc, "rt/tf", q);
    dds_delete_qos(q);
    // /nudge/guidance: as /joint_states (only the newest state matters).
    q = ros_qos(DDS_DURABILITY_VOLATILE, 1);
    guidance_writer_ = make_writer(&std_msgs_msg_dds__Float64MultiArray__desc, "rt/nudge/guidance", q);
    dds_delete_qos(q);
    guidance_dim_.label = guidance_label_.data();
    guidance_dim_.size = static_cast<std::uint32_t>(runtime::kGuidanceFields.size());
    guidance_dim_.stride = guidance_dim_.size;
    if (opt_.flange_T_tool) {
      // tf2_ros::StaticTransformBroadcaster's QoS: reliable, transient local, keep last 1;
      // one message with every static transform, sent once.
      q = ros_qos(DDS_DURABILITY_TRANSIENT_LOCAL, 1);
      const dds_entity_t w = make_writer(&tf2_msgs_msg_dds__TFMessage__desc, "rt/tf_static", q);
      dds_delete_qos(q);
      geometry_msgs_msg_dds__TransformStamped_ t{};
      wire::to_ros_time(t.header.stamp);
      fill_transform(runtime::tf_flange_tool(*opt_.flange_T_tool), t);
      tf2_msgs_msg_dds__TFMessage_ m{};
      m.transforms = {1, 1, &t, false};
      if (dds_write(w, &m) < 0) throw std::runtime_error("DDS: cannot write rt/tf_static");
    }
  }
  if (!opt_.robot_description.empty()) {
    // robot_state_publisher's QoS: reliable, transient local, keep last 1 (a node started
    // later still gets it). Written once; the writer keeps it for late joiners.
    dds_qos_t* q = ros_qos(DDS_DURABILITY_TRANSIENT_LOCAL, 1);
    const dds_entity_t w = make_writer(&std_msgs_msg_dds__String__desc, ns_prefix + "robot_description", q);
    dds_delete_qos(q);
    std_msgs_msg_dds__String_ m{};
    m.data = opt_.robot_description.data();
    if (dds_write(w, &m) < 0) throw std::runtime_error("DDS: cannot write robot_description");
  }
}

void Ros2ViewWriter::fill_transform(const runtime::TfTransform& t, geometry_msgs_msg_dds__TransformStamped_& out) noexcept {
  out.header.frame_id = frame_ids_[static_cast<std::size_t>(t.parent)].data();
  out.child_frame_id = frame_ids_[static_cast<std::size_t>(t.child)].data();
  out.transform.translation = {t.p[0], t.p[1], t.p[2]};
  out.transform.rotation = {t.q_wxyz[1], t.q_wxyz[2], t.q_wxyz[3], t.q_wxyz[0]};  // x y z w
}

void Ros2ViewWriter::write_joint_states(const double* q, const double* qd,
                                        const builtin_interfaces_msg_dds__Time_& stamp) noexcept {
  if (js_writer_ == 0) return;
  sensor_msgs_msg_dds__JointState_ js{};
  js.header.stamp = stamp;
  js.header.frame_id = wire::kEmptyFrame;
  double pos[kMaxDof], vel[kMaxDof];
  const auto n = static_cast<std::uint32_t>(opt_.joint_names.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    pos[i] = q[i];
    vel[i] = qd[i];
  }
  js.name = {n, n, name_ptrs_.data(), false};
  js.position = {n, n, pos, false};
  js.velocity = {n, n, vel, false};
  js.effort = {0, 0, nullptr, false};
  dds_write(js_writer_, &js);
}

void Ros2ViewWriter::write_tf(const runtime::TfInput& in, const builtin_interfaces_msg_dds__Time_& stamp) noexcept {
  if (tf_writer_ == 0) return;
  std::array<runtime::TfTransform, runtime::kMaxTfDynamic> list;
  const std::size_t n = runtime::tf_dynamic(in, flange_T_tool(), list);
  std::array<geometry_msgs_msg_dds__TransformStamped_, runtime::kMaxTfDynamic> ts{};
  for (std::size_t i = 0; i < n; ++i) {
    ts[i].header.stamp = stamp;
    fill_transform(list[i], ts[i]);
  }
  tf2_msgs_msg_dds__TFMessage_ msg{};
  msg.transforms = {static_cast<std::uint32_t>(n), static_cast<std::uint32_t>(n), ts.data(), false};
  dds_write(tf_writer_, &msg);
}

void Ros2ViewWriter::write_guidance(const runtime::GuidanceValues& g) noexcept {
  if (guidance_writer_ == 0) return;
  runtime::guidance_array(g, guidance_);
  std_msgs_msg_dds__Float64MultiArray_ msg{};
  msg.layout.dim = {1, 1, &guidance_dim_, false};
  msg.layout.data_offset = 0;
  const auto n = static_cast<std::uint32_t>(guidance_.size());
  msg.data = {n, n, guidance_.data(), false};
  dds_write(guidance_writer_, &msg);
}

}  // namespace nudge::net::detail
