#include "nudge/ros2/ros2_object_source.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <Eigen/Geometry>
#include <charconv>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "geometry_msgs/msg/PoseStamped.h"
#include "nudge/net/mailbox.hpp"
#include "nudge/ros2/ros2_slave.hpp"
#include "dds_node.hpp"
#include "option_parser.hpp"
#include "wire.hpp"  // src/net: the hardened CDR -> sample conversion (XCDR1 only)

namespace nudge::ros2 {

namespace {

constexpr const char* kWho = "ros2 object source";

dds_entity_t check(dds_entity_t e, const std::string& what) {
  if (e < 0) throw std::runtime_error(std::string(kWho) + ": " + what + ": " + dds_strretcode(e));
  return e;
}

// KEY=VALUE parsing (option_parser.hpp), refusals worded "object option 'key' = 'value': why".
constexpr detail::OptionParser kOptions{"object option"};
double parse_double(const std::string& k, const std::string& s) { return kOptions.to_double(k, s); }

std::int64_t stamp_ns(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<std::int64_t>(t.sec) * 1000000000LL + static_cast<std::int64_t>(t.nanosec);
}

struct ObjectSample {
  Pose base_T_object = Pose::Identity();
};

}  // namespace

// ---------------------------------------------------------------------------- options

net::DdsOptions Ros2ObjectSourceOptions::default_object_dds() { return Ros2SlaveOptions::default_dds(); }

Pose Ros2ObjectSourceOptions::parse_transform(const std::string& s) {
  const auto fail = [&](const std::string& why) {
    throw std::invalid_argument(std::string(kWho) + ": base_T_tracker '" + s + "': " + why);
  };
  std::vector<double> v;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(t, &used);
    } catch (const std::exception&) {
      fail("'" + t + "' is not a number");
    }
    while (used < t.size() && t[used] == ' ') ++used;
    if (used != t.size() || !std::isfinite(x)) fail("'" + t + "' is not a finite number");
    v.push_back(x);
  }
  if (v.size() != 6 && v.size() != 7)
    fail("expected x,y,z,roll,pitch,yaw (m, rad) or x,y,z,qx,qy,qz,qw; got " + std::to_string(v.size()) + " numbers");
  Pose t = Pose::Identity();
  t.translation() << v[0], v[1], v[2];
  if (v.size() == 6) {
    // Fixed axes x, y, z (roll, pitch, yaw): R = Rz(yaw) Ry(pitch) Rx(roll), as tf2 and URDF.
    t.linear() = (Eigen::AngleAxisd(v[5], Vec3::UnitZ()) * Eigen::AngleAxisd(v[4], Vec3::UnitY()) *
                  Eigen::AngleAxisd(v[3], Vec3::UnitX()))
                     .toRotationMatrix();
  } else {
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // (w, x, y, z)
    if (std::abs(q.norm() - 1.0) > 0.01) fail("the quaternion's norm is " + std::to_string(q.norm()) + ", not 1");
    t.linear() = q.normalized().toRotationMatrix();
  }
  return t;
}

Ros2ObjectSourceOptions Ros2ObjectSourceOptions::from_options(const std::map<std::string, std::string>& options) {
  static const std::set<std::string> known = {"domain",   "interface",      "peers",         "insecure",
                                              "partition", "topic",         "frame_id",      "base_T_tracker",
                                              "stale_after_s", "connect_timeout_s"};
  Ros2ObjectSourceOptions o;
  detail::OptionParser::check_known(options, known, "object source 'ros2'");
  for (const auto& [k, v] : options) {
    if (kOptions.dds_option(k, v, o.dds, o.partition))
      continue;
    if (k == "topic")
      o.topic = v;
    else if (k == "frame_id")
      o.frame_id = v;
    else if (k == "base_T_tracker")
      o.base_T_tracker = parse_transform(v);
    else if (k == "stale_after_s")
      o.stale_after_s = parse_double(k, v);
    else if (k == "connect_timeout_s")
      o.connect_timeout_s = parse_double(k, v);
  }
  o.validate();
  return o;
}

void Ros2ObjectSourceOptions::validate() const {
  net::DdsOptions d = dds;
  d.partition = partition.empty() ? "ros2" : partition;  // "" is ours to mean the default partition
  try {
    d.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(kWho) + ": " + e.what() +
                                " (object options: interface=lo, or insecure=true; DDS Security through CYCLONEDDS_URI)");
  }
  try {
    dds_topic_name(topic);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(std::string(kWho) + ": topic '" + topic + "' is not a valid ROS 2 topic name");
  }
  const Mat3 r = base_T_tracker.linear();
  if (!base_T_tracker.matrix().allFinite() || (r.transpose() * r - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      r.determinant() < 0.0)
    throw std::invalid_argument(std::string(kWho) + ": base_T_tracker is not a rigid transform");
  if (!(stale_after_s > 0.0 && stale_after_s <= 10.0))
    throw std::invalid_argument(std::string(kWho) + ": stale_after_s must be in (0, 10] s, got " +
                                std::to_string(stale_after_s));
  if (!(connect_timeout_s >= 0.0 && connect_timeout_s <= 600.0))
    throw std::invalid_argument(std::string(kWho) + ": connect_timeout_s must be in [0, 600] s, got " +
                                std::to_string(connect_timeout_s));
}

// ---------------------------------------------------------------------------- DDS side

struct Ros2ObjectSource::Impl {
  explicit Impl(const Ros2ObjectSourceOptions& o) : opt(o) {
    // Shared with the other ros2 backends and the nudge link when they use the same domain id.
    domain.emplace(opt.dds.domain_id, opt.dds.cyclone_config());
    try {
      const detail::DdsNode node = detail::make_dds_node(opt.dds.domain_id, opt.partition, kWho);
      participant = node.participant;
      // The topic's own QoS as rclcpp's default (reliable, volatile); the reader best effort,
      // volatile, keep last 1: it matches reliable and best-effort trackers, and a lost pose
      // is replaced by the next one.
      dds_qos_t* tq = dds_create_qos();
      dds_qset_reliability(tq, DDS_RELIABILITY_RELIABLE, DDS_MSECS(1));
      dds_qset_durability(tq, DDS_DURABILITY_VOLATILE);
      dds_qset_history(tq, DDS_HISTORY_KEEP_LAST, 1);
      dds_qos_t* rq = dds_create_qos();
      dds_qset_reliability(rq, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(rq, DDS_DURABILITY_VOLATILE);
      dds_qset_history(rq, DDS_HISTORY_KEEP_LAST, 1);
      const std::string name = dds_topic_name(opt.topic);
      const dds_entity_t t = dds_create_topic(participant, &geometry_msgs_msg_dds__PoseStamped__desc, name.c_str(),
                                              tq, nullptr);
      dds_listener_t* l = dds_create_listener(this);
      dds_lset_data_available(l, &Impl::on_pose);
      const dds_entity_t r = t < 0 ? t : dds_create_reader(node.subscriber, t, rq, l);
      dds_delete_listener(l);
      dds_delete_qos(rq);
      dds_delete_qos(tq);
      check(t, "topic " + name);
      reader = check(r, "reader " + name);
    } catch (...) {
      teardown();
      throw;
    }
  }
  ~Impl() { teardown(); }

  void teardown() {
    if (participant > 0) dds_delete(participant);  // its children, and stops the listener
    participant = 0;
    reader = 0;
    domain.reset();
  }

  // --- listener thread ---------------------------------------------------------------
  static void on_pose(dds_entity_t r, void* arg) {
    auto* self = static_cast<Impl*>(arg);
    ddsi_serdata* samples[4] = {nullptr, nullptr, nullptr, nullptr};
    dds_sample_info_t infos[4];
    for (;;) {
      const dds_return_t k = dds_takecdr(r, samples, 4, infos, 0);
      if (k <= 0) break;
      for (int i = 0; i < k; ++i) {
        if (infos[i].valid_data) {
          self->received.fetch_add(1, std::memory_order_relaxed);
          geometry_msgs_msg_dds__PoseStamped_ m;
          if (net::wire::to_sample(samples[i], &geometry_msgs_msg_dds__PoseStamped__desc, &m, sizeof m) != nullptr) {
            self->malformed.fetch_add(1, std::memory_order_relaxed);
          } else {
            self->use_pose(m);
            dds_sample_free(&m, &geometry_msgs_msg_dds__PoseStamped__desc, DDS_FREE_CONTENTS);
          }
        }
        ddsi_serdata_unref(samples[i]);
      }
    }
  }

  void use_pose(const geometry_msgs_msg_dds__PoseStamped_& m) {
    const char* frame = m.header.frame_id != nullptr ? m.header.frame_id : "";
    {
      std::lock_guard<std::mutex> g(frame_mutex);  // listener and counters() only, never sense()
      last_frame_id = frame;
    }
    const auto& p = m.pose.position;
    const auto& q = m.pose.orientation;
    const Eigen::Vector4d qv(q.x, q.y, q.z, q.w);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !qv.allFinite()) {
      non_finite.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    // Trackers send unit quaternions up to rounding; one far from it (a zeroed message, a
    // float32 pipeline gone wrong) is not a rotation.
    if (std::abs(qv.norm() - 1.0) > 0.01) {
      not_unit.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    if (!opt.frame_id.empty() && opt.frame_id != frame) {
      wrong_frame.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    const std::int64_t s = stamp_ns(m.header.stamp);
    if (forget_stamp.exchange(false, std::memory_order_acq_rel)) have_stamp = false;  // reset()
    if (have_stamp && s < last_stamp_ns) {
      out_of_order.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    have_stamp = true;
    last_stamp_ns = s;
    Pose tracker_T_object = Pose::Identity();
    tracker_T_object.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
    tracker_T_object.translation() << p.x, p.y, p.z;
    ObjectSample o;
    o.base_T_object = opt.base_T_tracker * tracker_T_object;
    poses.write(o);
    accepted.fetch_add(1, std::memory_order_relaxed);
  }

  Ros2ObjectSourceOptions opt;
  std::optional<net::DomainShare> domain;
  dds_entity_t participant = 0, reader = 0;

  // Listener only.
  bool have_stamp = false;
  std::int64_t last_stamp_ns = 0;
  std::atomic<bool> forget_stamp{false};  // set by reset(), taken by the listener

  net::Mailbox<ObjectSample> poses;  // listener -> sense()
  std::atomic<std::uint64_t> received{0}, accepted{0}, non_finite{0}, not_unit{0}, wrong_frame{0}, out_of_order{0},
      malformed{0};
  std::atomic<std::uint64_t> fresh_senses{0}, stale_senses{0}, empty_senses{0};
  mutable std::mutex frame_mutex;
  std::string last_frame_id;
};

// ---------------------------------------------------------------------------- source

Ros2ObjectSource::Ros2ObjectSource(const Ros2ObjectSourceOptions& options) : opt_(options) {
  opt_.validate();
  impl_ = std::make_unique<Impl>(opt_);
  if (opt_.connect_timeout_s > 0.0 && !wait_for_pose(opt_.connect_timeout_s)) {
    const auto c = counters();
    std::string why;
    if (c.wrong_frame > 0)
      why = ", " + std::to_string(c.wrong_frame) + " in frame '" + c.last_frame_id + "', not '" + opt_.frame_id + "'";
    if (c.non_finite > 0) why += ", " + std::to_string(c.non_finite) + " not finite";
    if (c.not_unit > 0) why += ", " + std::to_string(c.not_unit) + " with a quaternion off unit norm";
    if (c.out_of_order > 0) why += ", " + std::to_string(c.out_of_order) + " out of order";
    if (c.malformed > 0) why += ", " + std::to_string(c.malformed) + " undecodable";
    impl_.reset();
    throw std::runtime_error(std::string(kWho) + ": no usable geometry_msgs/PoseStamped on " + opt_.topic +
                             " within " + std::to_string(opt_.connect_timeout_s) + " s (" +
                             std::to_string(c.matched_writers) + " writers matched, " + std::to_string(c.received) +
                             " samples received" + why + ")");
  }
}

Ros2ObjectSource::~Ros2ObjectSource() = default;

bool Ros2ObjectSource::sense(const hw::SlaveState&, hw::TimeNs now_ns, Pose& base_T_object) noexcept {
  Impl& i = *impl_;
  ObjectSample s;
  if (i.poses.read(s)) {
    held_ = s.base_T_object;
    fresh_ns_ = now_ns;  // staleness runs on this clock, not the tracker's stamps
    have_ = true;
  }
  if (!have_) {
    i.empty_senses.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  const std::int64_t age_ns = now_ns - fresh_ns_;
  if (age_ns < 0 || 1e-9 * static_cast<double>(age_ns) > opt_.stale_after_s) {
    i.stale_senses.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  base_T_object = held_;
  i.fresh_senses.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void Ros2ObjectSource::reset() {
  ObjectSample s;
  impl_->poses.read(s);  // a pose taken before the reset is not a new one
  impl_->forget_stamp.store(true, std::memory_order_release);
  have_ = false;
  held_ = Pose::Identity();
  fresh_ns_ = 0;
}

Ros2ObjectSourceCounters Ros2ObjectSource::counters() const {
  Ros2ObjectSourceCounters c;
  if (!impl_) return c;
  const Impl& i = *impl_;
  c.received = i.received.load();
  c.accepted = i.accepted.load();
  c.non_finite = i.non_finite.load();
  c.not_unit = i.not_unit.load();
  c.wrong_frame = i.wrong_frame.load();
  c.out_of_order = i.out_of_order.load();
  c.malformed = i.malformed.load();
  c.fresh_senses = i.fresh_senses.load();
  c.stale_senses = i.stale_senses.load();
  c.empty_senses = i.empty_senses.load();
  dds_subscription_matched_status_t sm{};
  if (i.reader > 0 && dds_get_subscription_matched_status(i.reader, &sm) == DDS_RETCODE_OK)
    c.matched_writers = static_cast<int>(sm.current_count);
  std::lock_guard<std::mutex> g(i.frame_mutex);
  c.last_frame_id = i.last_frame_id;
  return c;
}

bool Ros2ObjectSource::wait_for_pose(double timeout_s) const {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (impl_ && std::chrono::steady_clock::now() < deadline) {
    if (impl_->accepted.load() > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return impl_ && impl_->accepted.load() > 0;
}

}  // namespace nudge::ros2
