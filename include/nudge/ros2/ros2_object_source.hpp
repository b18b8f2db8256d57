#pragma once
// The object pose from a ROS 2 tracker as nudge's object pose source (hw::ObjectPoseSource,
// docs/ros2.md), over Cyclone DDS with rmw_cyclonedds's wire names, without a ROS 2
// installation:
//
//   in   <topic>   geometry_msgs/PoseStamped   the object's pose (m, unit quaternion)   /object_pose
//
// Frames. base_T_object = base_T_tracker * tracker_T_object, tracker_T_object the message's
// pose and base_T_tracker a fixed transform of the options (identity by default: the tracker
// publishes in the arm's base frame). If frame_id is set, a pose whose header.frame_id
// differs is dropped (counted): a tracker publishing in its own camera frame is a classic
// integration bug, better seen in a counter than as an arm reaching for the wrong place.
//
// QoS: reader best effort, volatile, keep last 1 — it matches reliable and best-effort
// (sensor data QoS) writers alike, and only the newest pose matters.
//
// Threads (as the ros2 master device, ros2_device.hpp): construction makes the participant,
// the topic and a reader listener. Cyclone's listener thread deserializes (allocating there),
// drops bad samples — NaN/inf, a quaternion off unit norm by more than 1 % (within it:
// normalised), a frame other than frame_id, a stamp older than the last accepted one: all
// counted — composes base_T_tracker and leaves the pose in a triple buffer (net::Mailbox).
// sense() takes it: no allocation, lock or I/O (tests/ros2/test_ros2_object_source.cpp).
//
// Semantics, as sim::SimulatedCamera's where they apply: between poses sense() holds the
// newest one (a zero-order hold; no prediction: the latency is the tracker's); before the
// first pose sense() returns false (the camera always has one; a tracker may not yet), and so
// the autonomy holds still. Staleness: once stale_after_s of sense()'s clock (now_ns) passed
// since sense() first saw the newest pose, sense() returns false until a new one comes. The
// default 0.2 s is an assumption: trackers publish at 30-240 Hz, so it is several periods of
// the slowest. A clock step back (now_ns before the pose was seen) counts as stale too.
// On false, base_T_object is left as it was.
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "nudge/hw/object_source.hpp"
#include "nudge/math/types.hpp"
#include "nudge/net/transport.hpp"

namespace nudge::ros2 {

struct Ros2ObjectSourceOptions {
  net::DdsOptions dds = default_object_dds();  // domain, interface, peers, insecure (as ros2 slave)
  std::string partition;                       // "" = the default partition (ROS 2's)
  std::string topic = "/object_pose";
  std::string frame_id;                        // "" = any header.frame_id is accepted
  Pose base_T_tracker = Pose::Identity();      // the tracker's frame in the arm's base frame
  double stale_after_s = 0.2;                  // (0, 10]
  double connect_timeout_s = 10.0;             // construction waits this long for a pose; 0 = no wait

  // ROS_DOMAIN_ID and ROS_LOCALHOST_ONLY, as Ros2SlaveOptions::default_dds().
  static net::DdsOptions default_object_dds();
  // KEY=VALUE options (keys as the field names; domain, interface, peers "a,b", insecure
  // true|false, base_T_tracker as parse_transform). Throws std::invalid_argument for an
  // unknown key (listing the known ones) or a bad value (naming key and value).
  static Ros2ObjectSourceOptions from_options(const std::map<std::string, std::string>& options);
  // "x,y,z,roll,pitch,yaw" (m, rad; R = Rz(yaw) Ry(pitch) Rx(roll), as tf2's setRPY and URDF)
  // or "x,y,z,qx,qy,qz,qw" (geometry_msgs order; unit within 1 %, then normalised). Throws
  // std::invalid_argument otherwise.
  static Pose parse_transform(const std::string& s);
  // Throws std::invalid_argument: bad topic name, transform, stale or connect time, DDS settings.
  void validate() const;
};

struct Ros2ObjectSourceCounters {
  std::uint64_t received = 0, accepted = 0;
  std::uint64_t non_finite = 0;    // dropped: NaN/inf position or quaternion
  std::uint64_t not_unit = 0;      // dropped: quaternion norm off 1 by more than 1 %
  std::uint64_t wrong_frame = 0;   // dropped: header.frame_id is not the frame_id option
  std::uint64_t out_of_order = 0;  // dropped: stamp older than the last accepted one
  std::uint64_t malformed = 0;     // dropped: undecodable sample
  std::uint64_t fresh_senses = 0;  // sense() calls that returned a pose
  std::uint64_t stale_senses = 0;  // ... that found the held pose stale (false)
  std::uint64_t empty_senses = 0;  // ... before the first pose (false)
  int matched_writers = 0;
  std::string last_frame_id;       // header.frame_id of the last sample received (any verdict)
};

class Ros2ObjectSource final : public hw::ObjectPoseSource {
 public:
  // Validates the options (std::invalid_argument), makes the DDS entities and, if
  // connect_timeout_s > 0, waits that long for a pose: std::runtime_error naming the topic
  // and what came (writers matched, samples received, why they were dropped) if none did.
  explicit Ros2ObjectSource(const Ros2ObjectSourceOptions& options);
  ~Ros2ObjectSource() override;
  Ros2ObjectSource(const Ros2ObjectSource&) = delete;
  Ros2ObjectSource& operator=(const Ros2ObjectSource&) = delete;

  // Real-time: the newest accepted pose, held; false before the first and when stale.
  bool sense(const hw::SlaveState& slave, hw::TimeNs now_ns, Pose& base_T_object) noexcept override;
  // Non-real-time, on sense()'s thread with the loop stopped: forget the held pose and the
  // last accepted stamp (a tracker restarted with an earlier clock is accepted again).
  void reset();

  Ros2ObjectSourceCounters counters() const;  // non-real-time (any thread)
  const Ros2ObjectSourceOptions& options() const noexcept { return opt_; }
  // Blocks (bounded) until a pose was accepted. Non-real-time.
  bool wait_for_pose(double timeout_s) const;

  struct Impl;

 private:
  Ros2ObjectSourceOptions opt_;
  std::unique_ptr<Impl> impl_;
  // Tick side (sense()'s thread).
  bool have_ = false;
  Pose held_ = Pose::Identity();
  hw::TimeNs fresh_ns_ = 0;  // sense()'s now_ns when the held pose was first seen
};

}  // namespace nudge::ros2
