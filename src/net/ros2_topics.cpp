#include "nudge/net/ros2_topics.hpp"

#include <dds/dds.h>

#include <stdexcept>
#include <string>

#include "ros2_view_writer.hpp"
#include "wire.hpp"

namespace nudge::net {

void Ros2TopicsOptions::validate() const {
  if (every < 1 || every > 1000000) throw std::invalid_argument("ROS 2 topics: every must be in [1, 1000000]");
  DdsOptions d = dds;
  d.partition.clear();  // ROS 2's: not the link's
  d.validate();
}

struct Ros2TopicsPublisher::Impl {
  Impl(const Ros2TopicsOptions& o, const std::vector<std::string>& names)
      : opt(o), domain(o.dds.domain_id, o.dds.cyclone_config()), participant(make_participant(o)),
        view(participant, view_options(o, names), [](dds_entity_t e, const std::string& what) { return check(e, what); }) {}
  ~Impl() { dds_delete(participant); }

  static dds_entity_t check(dds_entity_t e, const std::string& what) {
    if (e == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
      throw std::runtime_error("DDS: " + what + ": not allowed by the DDS Security permissions");
    if (e < 0) throw std::runtime_error("DDS: " + what + ": " + dds_strretcode(e));
    return e;
  }
  static dds_entity_t make_participant(const Ros2TopicsOptions& o) {
    o.validate();
    return check(dds_create_participant(o.dds.domain_id, nullptr, nullptr), "create participant");
  }
  static detail::Ros2ViewWriterOptions view_options(const Ros2TopicsOptions& o, const std::vector<std::string>& names) {
    detail::Ros2ViewWriterOptions v;
    v.joint_names = names;
    v.ros_namespace = o.ros_namespace;
    v.joint_states = o.joint_states;
    v.tf_and_guidance = true;
    v.flange_T_tool = o.flange_T_tool;
    v.robot_description = o.robot_description;
    return v;
  }

  Ros2TopicsOptions opt;
  DomainShare domain;  // the domain with this configuration (interface, peers, security)
  dds_entity_t participant;
  detail::Ros2ViewWriter view;
  Ros2TopicsCounters c;
};

Ros2TopicsPublisher::Ros2TopicsPublisher(const Ros2TopicsOptions& options, const std::vector<std::string>& joint_names) {
  options.validate();
  impl_ = std::make_unique<Impl>(options, joint_names);
}

Ros2TopicsPublisher::~Ros2TopicsPublisher() = default;

void Ros2TopicsPublisher::publish(const Ros2TopicsSample& s) noexcept {
  Impl& m = *impl_;
  if (m.c.offered++ % static_cast<std::uint64_t>(m.opt.every) != 0) return;
  builtin_interfaces_msg_dds__Time_ stamp{};
  wire::to_ros_time(stamp);
  m.view.write_joint_states(s.q_rad.data(), s.qd_rad_s.data(), stamp);
  m.view.write_tf(s.tf, stamp);
  m.view.write_guidance(s.guidance);
  ++m.c.published;
}

Ros2TopicsCounters Ros2TopicsPublisher::counters() const noexcept { return impl_->c; }

}  // namespace nudge::net
