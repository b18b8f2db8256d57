#pragma once
// --object-source ros2 and its options, for the commands whose controller may take the object
// pose from a ROS 2 tracker (loop, slave): ros2::Ros2ObjectSource (docs/ros2.md), built here
// from the options, its counters printed and put in the JSON summary in one way.
#include <CLI/CLI.hpp>

#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "command.hpp"
#include "nudge/hw/object_source.hpp"
#ifdef NUDGE_HAVE_ROS2
#include "nudge/ros2/ros2_object_source.hpp"
#endif

namespace nudge::app {

struct ObjectArgs {
  std::string source;                 // the command's default, or "ros2"
  std::string ros2_topic, ros2_frame;  // "" = the source's default (/object_pose, any frame)
  std::vector<std::string> options;    // KEY=VALUE (ros2::Ros2ObjectSourceOptions::from_options)
  bool ros2() const { return source == "ros2"; }
};

// own_source: the command's own source ("sim" for loop, "slave" for slave), described by
// own_help; "ros2" is the other choice.
inline void add_object_options(CLI::App& sub, ObjectArgs& a, const std::string& own_source, const std::string& own_help) {
  a.source = own_source;
  sub.add_option("--object-source", a.source,
                 "Object pose the controller sees: " + own_source + " (" + own_help +
                     ") or ros2 (a tracker's geometry_msgs/PoseStamped, docs/ros2.md)")
      ->check(CLI::IsMember({own_source, std::string("ros2")}))
      ->capture_default_str();
  sub.add_option("--ros2-object-topic", a.ros2_topic, "--object-source ros2: the PoseStamped topic (default /object_pose)");
  sub.add_option("--ros2-object-frame", a.ros2_frame, "--object-source ros2: header.frame_id a pose must have (default: any)");
  sub.add_option("--object-option", a.options,
                 "--object-source ros2: KEY=VALUE, repeated (domain, interface, peers, insecure, partition, "
                 "base_T_tracker, stale_after_s, connect_timeout_s; docs/ros2.md)");
}

// Usage errors, before anything is set up.
inline void check_object_args(const ObjectArgs& a) {
  if (!a.ros2() && (!a.ros2_topic.empty() || !a.ros2_frame.empty() || !a.options.empty()))
    throw std::invalid_argument("--ros2-object-topic, --ros2-object-frame and --object-option need --object-source ros2");
#ifndef NUDGE_HAVE_ROS2
  if (a.ros2()) throw std::invalid_argument("--object-source ros2: module ros2 not in this build");
#endif
}

// The tracker of --object-source ros2 (null otherwise). Waits connect_timeout_s for a first
// pose: a silent tracker fails here (std::runtime_error naming the topic).
class ObjectTracker {
 public:
  explicit ObjectTracker(const ObjectArgs& a) {
    check_object_args(a);
#ifdef NUDGE_HAVE_ROS2
    if (!a.ros2()) return;
    auto opts = parse_device_options(a.options, "--object-option");
    if (!a.ros2_topic.empty()) opts["topic"] = a.ros2_topic;
    if (!a.ros2_frame.empty()) opts["frame_id"] = a.ros2_frame;
    tracker_ = std::make_unique<ros2::Ros2ObjectSource>(ros2::Ros2ObjectSourceOptions::from_options(opts));
#endif
  }
  // The source to give the loop or node; null without --object-source ros2.
  hw::ObjectPoseSource* source() noexcept {
#ifdef NUDGE_HAVE_ROS2
    return tracker_.get();
#else
    return nullptr;
#endif
  }
  // "object poses (TOPIC): ..." on os, and the counters into summary (a JSON object); nothing
  // without a tracker.
  void report(std::ostream& os, nlohmann::json& summary) const {
#ifdef NUDGE_HAVE_ROS2
    if (!tracker_) return;
    const auto oc = tracker_->counters();
    os << "object poses (" << tracker_->options().topic << "): " << oc.accepted << " accepted of " << oc.received
       << " (non-finite " << oc.non_finite << ", not unit " << oc.not_unit << ", wrong frame " << oc.wrong_frame
       << ", out of order " << oc.out_of_order << ", malformed " << oc.malformed << "); sensed fresh " << oc.fresh_senses
       << ", stale " << oc.stale_senses << ", none yet " << oc.empty_senses << "\n";
    summary.update({{"topic", tracker_->options().topic},
                    {"frame_id", tracker_->options().frame_id},
                    {"received", oc.received},
                    {"accepted", oc.accepted},
                    {"non_finite", oc.non_finite},
                    {"not_unit", oc.not_unit},
                    {"wrong_frame", oc.wrong_frame},
                    {"out_of_order", oc.out_of_order},
                    {"malformed", oc.malformed},
                    {"fresh_senses", oc.fresh_senses},
                    {"stale_senses", oc.stale_senses},
                    {"empty_senses", oc.empty_senses}});
#else
    (void)os;
    (void)summary;
#endif
  }

 private:
#ifdef NUDGE_HAVE_ROS2
  std::unique_ptr<ros2::Ros2ObjectSource> tracker_;
#endif
};

}  // namespace nudge::app
