#pragma once
// `nudge loop --ros2-topics`: the loop's ticks shown live to ROS 2 tools, the topics of
// `nudge slave` (docs/ros2.md, "nudge's topics for ROS 2 tools"): /joint_states, /tf,
// /tf_static, /nudge/guidance and /robot_description, in the default partition of a domain,
// with rmw_cyclonedds's names and the QoS of tf2_ros, robot_state_publisher and
// joint_state_broadcaster. The same writers as SlaveEndpoint's (src/net/ros2_view_writer).
//
// Threads: construct and publish from a non-real-time thread (the one that drains the loop's
// log): Cyclone serializes and allocates inside publish(). The 1 kHz tick is not involved.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nudge/math/types.hpp"
#include "nudge/net/transport.hpp"
#include "nudge/runtime/ros2_view.hpp"

namespace nudge::net {

struct Ros2TopicsOptions {
  DdsOptions dds;               // domain, interface, peers, security; its partition is not used (ROS 2's)
  int every = 10;               // publish every N-th sample given (1 kHz / 10 = 100 Hz), >= 1
  bool joint_states = true;     // false when the arm's driver publishes them (--slave ros2)
  std::string ros_namespace;    // /<ns>/joint_states, /<ns>/robot_description
  std::string robot_description;  // the URDF text; "" = not published
  std::optional<Pose> flange_T_tool;  // /tf_static flange -> tool and /tf base -> flange; none: base -> tool
  void validate() const;        // throws std::invalid_argument
};

// One tick as the topics show it.
struct Ros2TopicsSample {
  std::array<double, kMaxDof> q_rad{}, qd_rad_s{};
  runtime::TfInput tf;
  runtime::GuidanceValues guidance;
};

struct Ros2TopicsCounters {
  std::uint64_t offered = 0, published = 0;
};

class Ros2TopicsPublisher {
 public:
  // Makes the participant and the writers, writes /tf_static and /robot_description. Throws
  // std::invalid_argument (options) or std::runtime_error (DDS, permissions).
  Ros2TopicsPublisher(const Ros2TopicsOptions& options, const std::vector<std::string>& joint_names);
  ~Ros2TopicsPublisher();
  Ros2TopicsPublisher(const Ros2TopicsPublisher&) = delete;
  Ros2TopicsPublisher& operator=(const Ros2TopicsPublisher&) = delete;

  // Every sample is offered; every `every`-th is written (one wall-clock stamp for all its
  // topics). Non-real-time.
  void publish(const Ros2TopicsSample& s) noexcept;
  Ros2TopicsCounters counters() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nudge::net
