#pragma once
// --ros2-topics and --ros2-topics-option for `nudge loop`: the loop's ticks live on ROS 2
// topics (net::Ros2TopicsPublisher: /joint_states, /tf, /tf_static, /nudge/guidance,
// /robot_description; docs/ros2.md), from the thread that drains the loop's log, through the
// same TickRecord as --record (mcap::fill_from_log, mcap::guidance_values, mcap::tf_input), so
// that the live topics and a recording show the same numbers.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "command.hpp"
#include "nudge/mcap/ros2_channels.hpp"
#include "nudge/mcap/tick_fill.hpp"
#include "nudge/model/model.hpp"
#include "nudge/model/urdf.hpp"
#include "nudge/runtime/loop.hpp"
#if NUDGE_HAVE_NET
#include "nudge/net/ros2_topics.hpp"
#endif

namespace nudge::app {

struct Ros2TopicsArgs {
  bool on = false;
  std::vector<std::string> options;  // KEY=VALUE
};

inline void add_ros2_topics_options(CLI::App& sub, Ros2TopicsArgs& a) {
  sub.add_flag("--ros2-topics", a.on,
               "Publish the loop live for ROS 2 tools: /joint_states, /tf, /tf_static, /nudge/guidance, "
               "/robot_description (docs/ros2.md)");
  sub.add_option("--ros2-topics-option", a.options,
                 "--ros2-topics: KEY=VALUE, repeated: domain (default ROS_DOMAIN_ID or 0), interface (lo with "
                 "ROS_LOCALHOST_ONLY=1), peers a,b, insecure true|false, security DIR, every N (default 10: 100 Hz), "
                 "namespace NS");
}

#if NUDGE_HAVE_NET
// The options of --ros2-topics-option over the ROS 2 environment's defaults. Throws
// std::invalid_argument naming the key for an unknown key or a bad value.
inline net::Ros2TopicsOptions ros2_topics_options(const Ros2TopicsArgs& a) {
  net::Ros2TopicsOptions o;
  const auto to_int = [](const std::string& key, const std::string& v, long lo, long hi) {
    char* end = nullptr;
    const long x = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || x < lo || x > hi)
      throw std::invalid_argument("--ros2-topics-option " + key + "=" + v + ": expected an integer in [" +
                                  std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return x;
  };
  if (const char* id = std::getenv("ROS_DOMAIN_ID"); id != nullptr && *id != '\0')
    o.dds.domain_id = static_cast<std::uint32_t>(to_int("ROS_DOMAIN_ID", id, 0, 232));
  if (const char* lo = std::getenv("ROS_LOCALHOST_ONLY"); lo != nullptr && std::string(lo) == "1")
    o.dds.network_interface = "lo";
  for (const auto& [k, v] : parse_device_options(a.options, "--ros2-topics-option")) {
    if (k == "domain") o.dds.domain_id = static_cast<std::uint32_t>(to_int(k, v, 0, 232));
    else if (k == "interface") o.dds.network_interface = v;
    else if (k == "security") o.dds.security_dir = v;
    else if (k == "every") o.every = static_cast<int>(to_int(k, v, 1, 1000000));
    else if (k == "namespace") o.ros_namespace = v;
    else if (k == "insecure") {
      if (v != "true" && v != "false")
        throw std::invalid_argument("--ros2-topics-option insecure=" + v + ": expected true or false");
      o.dds.insecure = v == "true";
    } else if (k == "peers") {
      std::stringstream ss(v);
      for (std::string p; std::getline(ss, p, ',');) o.dds.peers.push_back(p);
    } else {
      throw std::invalid_argument("--ros2-topics-option: unknown key '" + k +
                                  "' (domain, interface, peers, insecure, security, every, namespace)");
    }
  }
  try {
    o.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--ros2-topics: ") + e.what() +
                                " (here: --ros2-topics-option interface=lo, security=DIR or insecure=true)");
  }
  return o;
}

// The publisher of one loop run, fed from the log drain.
class LoopRos2Topics {
 public:
  // urdf_file: the arm's URDF (its text is /robot_description), "" for the built-in arm (its
  // chain as URDF). joint_states: false when the arm's driver publishes them.
  LoopRos2Topics(const Ros2TopicsArgs& a, const model::Model& robot, const std::string& urdf_file, bool joint_states)
      : nq_(robot.nq), robot_(robot) {
    net::Ros2TopicsOptions o = ros2_topics_options(a);
    o.joint_states = joint_states;
    o.flange_T_tool = robot.flange_T_tool;
    if (urdf_file.empty()) {
      o.robot_description = model::to_urdf(robot);
    } else {
      std::ifstream f(urdf_file, std::ios::binary);
      std::ostringstream text;
      if (f) text << f.rdbuf();
      if (!f || text.str().empty()) throw std::runtime_error("--ros2-topics: cannot read " + urdf_file + " for /robot_description");
      o.robot_description = text.str();
    }
    std::vector<std::string> names;
    for (int i = 0; i < robot.nq; ++i) names.push_back(robot.joints[static_cast<std::size_t>(i)].name);
    pub_ = std::make_unique<net::Ros2TopicsPublisher>(o, names);
  }
  void push(const runtime::LogRecord& r) noexcept {
    mcap::fill_from_log(r, nq_, tick_);
    sample_.q_rad = tick_.q_rad;
    sample_.qd_rad_s = tick_.qd_rad_s;
    sample_.tf = mcap::tf_input(tick_);
    // /tf: the forward kinematics of the q this sample's /joint_states carries (as `nudge
    // slave`'s), not the record's tool pose: the controller's, from the q before the slave's
    // step, one tick older (docs/ros2.md).
    model::forward_kinematics(robot_, r.q, fk_);
    runtime::pose_to_arrays(fk_.base_T_tool, sample_.tf.base_p_tool, sample_.tf.base_q_tool_wxyz);
    sample_.guidance = mcap::guidance_values(tick_);
    pub_->publish(sample_);
  }
  net::Ros2TopicsCounters counters() const noexcept { return pub_->counters(); }

 private:
  int nq_;
  model::Model robot_;
  model::Data fk_;
  mcap::TickRecord tick_;
  net::Ros2TopicsSample sample_;
  std::unique_ptr<net::Ros2TopicsPublisher> pub_;
};
#endif

}  // namespace nudge::app
