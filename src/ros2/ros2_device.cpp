#include "nudge/ros2/ros2_device.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <Eigen/Geometry>
#include <charconv>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "geometry_msgs/msg/PoseStamped.h"
#include "geometry_msgs/msg/TwistStamped.h"
#include "geometry_msgs/msg/WrenchStamped.h"
#include "nudge/math/lie.hpp"
#include "nudge/net/mailbox.hpp"
#include "nudge/ros2/ros2_slave.hpp"
#include "sensor_msgs/msg/Joy.h"
#include "std_msgs/msg/Float64MultiArray.h"
#include "dds_node.hpp"
#include "option_parser.hpp"
#include "wire.hpp"  // src/net: the hardened CDR -> sample conversion (XCDR1 only)

namespace nudge::ros2 {

namespace {

[[noreturn]] void fail(const std::string& what, dds_return_t rc) {
  throw std::runtime_error("ros2 device: " + what + ": " + dds_strretcode(rc));
}
dds_entity_t check(dds_entity_t e, const std::string& what) {
  if (e < 0) fail(what, e);
  return e;
}

// KEY=VALUE parsing (option_parser.hpp), refusals worded "device option 'key' = 'value': why".
constexpr detail::OptionParser kOptions{"device option"};
[[noreturn]] void bad(const std::string& k, const std::string& v, const std::string& why) { kOptions.bad(k, v, why); }
int parse_int(const std::string& k, const std::string& s, int lo, int hi) { return kOptions.to_int(k, s, lo, hi); }
double parse_double(const std::string& k, const std::string& s) { return kOptions.to_double(k, s); }

// Integer nanoseconds: a double of seconds since 1970 resolves only ~0.2 µs, too coarse for
// the finite difference of 1 kHz poses.
std::int64_t stamp_ns(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<std::int64_t>(t.sec) * 1000000000LL + static_cast<std::int64_t>(t.nanosec);
}

struct PoseSample {
  Vec6 x = Vec6::Zero();   // [p; log R] (m, rad), driver frame
  Vec6 xd = Vec6::Zero();  // finite difference (used only without a twist topic)
};
struct TwistSample {
  Vec6 xd = Vec6::Zero();
};
struct ButtonSample {
  std::uint32_t bits = 0;
  bool clutch = false, gripper = false;
};

// Per-topic listener-side state and counters.
struct Stream {
  bool have_stamp = false;
  std::int64_t last_stamp_ns = 0;
  std::atomic<std::uint64_t> received{0}, accepted{0}, non_finite{0}, out_of_order{0}, malformed{0};
  // Listener thread: true (and the stamp kept) when `s` is not older than the last accepted one.
  bool in_order(std::int64_t s) {
    if (have_stamp && s < last_stamp_ns) {
      out_of_order.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    have_stamp = true;
    last_stamp_ns = s;
    return true;
  }
  void fill(Ros2StreamCounters& c, dds_entity_t reader) const {
    c.received = received.load();
    c.accepted = accepted.load();
    c.non_finite = non_finite.load();
    c.out_of_order = out_of_order.load();
    c.malformed = malformed.load();
    dds_subscription_matched_status_t sm{};
    if (reader > 0 && dds_get_subscription_matched_status(reader, &sm) == DDS_RETCODE_OK)
      c.matched_writers = static_cast<int>(sm.current_count);
  }
};

}  // namespace

// ---------------------------------------------------------------------------- options

net::DdsOptions Ros2DeviceOptions::default_device_dds() { return Ros2SlaveOptions::default_dds(); }

Ros2DeviceOptions Ros2DeviceOptions::from_device_options(const std::map<std::string, std::string>& options) {
  static const std::set<std::string> known = {
      "domain",      "interface",     "peers",          "insecure",      "partition",
      "pose_topic",  "twist_topic",   "buttons_topic",  "wrench_topic",  "wrench_type",
      "frame_id",    "clutch_button", "gripper_button", "stale_after_s", "connect_timeout_s",
      "max_force_N", "max_torque_Nm"};
  Ros2DeviceOptions o;
  detail::OptionParser::check_known(options, known, "device 'ros2'");
  for (const auto& [k, v] : options) {
    if (kOptions.dds_option(k, v, o.dds, o.partition))
      continue;
    if (k == "pose_topic")
      o.pose_topic = v;
    else if (k == "twist_topic")
      o.twist_topic = v;
    else if (k == "buttons_topic")
      o.buttons_topic = v;
    else if (k == "wrench_topic")
      o.wrench_topic = v;
    else if (k == "wrench_type") {
      if (v == "wrench")
        o.wrench_type = WrenchType::kWrenchStamped;
      else if (v == "array")
        o.wrench_type = WrenchType::kFloat64MultiArray;
      else
        bad(k, v, "expected wrench (geometry_msgs/WrenchStamped) or array (std_msgs/Float64MultiArray)");
    } else if (k == "frame_id")
      o.frame_id = v;
    else if (k == "clutch_button")
      o.clutch_button = parse_int(k, v, -1, 1023);
    else if (k == "gripper_button")
      o.gripper_button = parse_int(k, v, -1, 1023);
    else if (k == "stale_after_s")
      o.stale_after_s = parse_double(k, v);
    else if (k == "connect_timeout_s")
      o.connect_timeout_s = parse_double(k, v);
    else if (k == "max_force_N")
      o.max_force_N = parse_double(k, v);
    else if (k == "max_torque_Nm")
      o.max_torque_Nm = parse_double(k, v);
  }
  o.validate();
  return o;
}

std::string Ros2DeviceOptions::effective_wrench_topic() const {
  if (!wrench_topic.empty()) return wrench_topic;
  return wrench_type == WrenchType::kWrenchStamped ? "/fd/wrench_command" : "/fd/fd_controller/commands";
}

void Ros2DeviceOptions::validate() const {
  net::DdsOptions d = dds;
  d.partition = partition.empty() ? "ros2" : partition;  // "" is ours to mean the default partition
  try {
    d.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(
        std::string("ros2 device: ") + e.what() +
        " (device options: interface=lo, or insecure=true; DDS Security through CYCLONEDDS_URI)");
  }
  auto topic = [](const char* what, const std::string& t) {
    try {
      dds_topic_name(t);
    } catch (const std::invalid_argument&) {
      throw std::invalid_argument("ros2 device: " + std::string(what) + " '" + t + "' is not a valid ROS 2 topic name");
    }
  };
  topic("pose_topic", pose_topic);
  if (!twist_topic.empty()) topic("twist_topic", twist_topic);
  if (!buttons_topic.empty()) topic("buttons_topic", buttons_topic);
  topic("wrench_topic", effective_wrench_topic());
  if (clutch_button < -1 || gripper_button < -1)
    throw std::invalid_argument("ros2 device: button indices must be >= 0 (or -1: none)");
  if (clutch_button >= 0 && clutch_button == gripper_button)
    throw std::invalid_argument("ros2 device: clutch_button and gripper_button are both " +
                                std::to_string(clutch_button));
  if (!(stale_after_s > 0.0 && stale_after_s <= 10.0))
    throw std::invalid_argument("ros2 device: stale_after_s must be in (0, 10] s, got " +
                                std::to_string(stale_after_s));
  if (!(connect_timeout_s >= 0.0 && connect_timeout_s <= 600.0))
    throw std::invalid_argument("ros2 device: connect_timeout_s must be in [0, 600] s, got " +
                                std::to_string(connect_timeout_s));
  if (!(max_force_N > 0.0 && max_force_N <= 1000.0) || !(max_torque_Nm > 0.0 && max_torque_Nm <= 100.0))
    throw std::invalid_argument("ros2 device: max_force_N must be in (0, 1000] N and max_torque_Nm in (0, 100] N·m");
}

// ---------------------------------------------------------------------------- DDS side

struct Ros2Device::Impl {
  Impl(const Ros2DeviceOptions& o, const hw::DeviceConfig& c) : opt(o), cfg(c) {
    // Shared with the nudge link's endpoints when they use the same domain id (and network).
    domain.emplace(opt.dds.domain_id, opt.dds.cyclone_config());
    try {
      const detail::DdsNode node = detail::make_dds_node(opt.dds.domain_id, opt.partition, "ros2 device");
      participant = node.participant;
      publisher = node.publisher;
      subscriber = node.subscriber;

      // The topics' own QoS: reliable, volatile, keep last 1 (rclcpp's default but depth).
      dds_qos_t* tq = dds_create_qos();
      dds_qset_reliability(tq, DDS_RELIABILITY_RELIABLE, DDS_MSECS(1));
      dds_qset_durability(tq, DDS_DURABILITY_VOLATILE);
      dds_qset_history(tq, DDS_HISTORY_KEEP_LAST, 1);
      // Pose and twist readers best effort: match best-effort (sensor data QoS) and reliable
      // writers; a lost pose is replaced by the next one.
      dds_qos_t* bq = dds_create_qos();
      dds_qset_reliability(bq, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(bq, DDS_DURABILITY_VOLATILE);
      dds_qset_history(bq, DDS_HISTORY_KEEP_LAST, 1);

      pose_reader = make_reader(opt.pose_topic, &geometry_msgs_msg_dds__PoseStamped__desc, tq, bq, &Impl::on_pose);
      if (!opt.twist_topic.empty())
        twist_reader =
            make_reader(opt.twist_topic, &geometry_msgs_msg_dds__TwistStamped__desc, tq, bq, &Impl::on_twist);
      if (!opt.buttons_topic.empty())  // reliable: a lost clutch edge would stick
        buttons_reader = make_reader(opt.buttons_topic, &sensor_msgs_msg_dds__Joy__desc, tq, tq, &Impl::on_buttons);
      const std::string w = dds_topic_name(opt.effective_wrench_topic());
      const dds_topic_descriptor_t* wd = opt.wrench_type == WrenchType::kWrenchStamped
                                             ? &geometry_msgs_msg_dds__WrenchStamped__desc
                                             : &std_msgs_msg_dds__Float64MultiArray__desc;
      const dds_entity_t wt = check(dds_create_topic(participant, wd, w.c_str(), tq, nullptr), "topic " + w);
      wrench_writer = check(dds_create_writer(publisher, wt, tq, nullptr), "writer " + w);
      dds_delete_qos(bq);
      dds_delete_qos(tq);
    } catch (...) {
      teardown();
      throw;
    }
    writer = std::thread([this] { write_loop(); });
  }
  ~Impl() { teardown(); }

  dds_entity_t make_reader(const std::string& ros_topic, const dds_topic_descriptor_t* desc, const dds_qos_t* topic_qos,
                           const dds_qos_t* reader_qos, void (*on_data)(dds_entity_t, void*)) {
    const std::string name = dds_topic_name(ros_topic);
    const dds_entity_t t =
        check(dds_create_topic(participant, desc, name.c_str(), topic_qos, nullptr), "topic " + name);
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, on_data);
    const dds_entity_t r = dds_create_reader(subscriber, t, reader_qos, l);
    dds_delete_listener(l);
    return check(r, "reader " + name);
  }

  void teardown() {
    if (writer.joinable()) {
      stop.store(true, std::memory_order_release);
      ticket.fetch_add(1, std::memory_order_release);
      ticket.notify_all();
      writer.join();  // its last act: a zero wrench
    }
    if (participant > 0) dds_delete(participant);  // its children, and stops the listeners
    participant = 0;
    domain.reset();
  }

  // --- listener threads --------------------------------------------------------------
  template <class Msg>
  static void take_all(dds_entity_t reader, Impl* self, const dds_topic_descriptor_t* desc, Stream& stream,
                       void (Impl::*use)(const Msg&)) {
    ddsi_serdata* samples[4] = {nullptr, nullptr, nullptr, nullptr};
    dds_sample_info_t infos[4];
    for (;;) {
      const dds_return_t k = dds_takecdr(reader, samples, 4, infos, 0);
      if (k <= 0) break;
      for (int i = 0; i < k; ++i) {
        if (infos[i].valid_data) {
          stream.received.fetch_add(1, std::memory_order_relaxed);
          Msg m;
          if (net::wire::to_sample(samples[i], desc, &m, sizeof m) != nullptr) {
            stream.malformed.fetch_add(1, std::memory_order_relaxed);
          } else {
            (self->*use)(m);
            dds_sample_free(&m, desc, DDS_FREE_CONTENTS);
          }
        }
        ddsi_serdata_unref(samples[i]);
      }
    }
  }
  static void on_pose(dds_entity_t r, void* arg) {
    auto* self = static_cast<Impl*>(arg);
    take_all<geometry_msgs_msg_dds__PoseStamped_>(r, self, &geometry_msgs_msg_dds__PoseStamped__desc, self->pose,
                                                  &Impl::use_pose);
  }
  static void on_twist(dds_entity_t r, void* arg) {
    auto* self = static_cast<Impl*>(arg);
    take_all<geometry_msgs_msg_dds__TwistStamped_>(r, self, &geometry_msgs_msg_dds__TwistStamped__desc, self->twist,
                                                   &Impl::use_twist);
  }
  static void on_buttons(dds_entity_t r, void* arg) {
    auto* self = static_cast<Impl*>(arg);
    take_all<sensor_msgs_msg_dds__Joy_>(r, self, &sensor_msgs_msg_dds__Joy__desc, self->buttons, &Impl::use_buttons);
  }

  void use_pose(const geometry_msgs_msg_dds__PoseStamped_& m) {
    const auto& p = m.pose.position;
    const auto& q = m.pose.orientation;
    const Eigen::Vector4d qv(q.x, q.y, q.z, q.w);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !qv.allFinite()) {
      pose.non_finite.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    // Drivers send unit quaternions; one far from it (a zeroed message) is not a rotation.
    if (std::abs(qv.norm() - 1.0) > 0.01) {
      pose.malformed.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    const std::int64_t s = stamp_ns(m.header.stamp);
    if (!pose.in_order(s)) return;
    PoseSample ps;
    ps.x.head<3>() << p.x, p.y, p.z;
    ps.x.tail<3>() = log_so3(Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix());
    if (twist_reader == 0) {
      // No twist topic: low-passed finite difference over the stamps (cutoff velocity_filter_hz).
      const double dt = 1e-9 * static_cast<double>(s - prev_pose_ns);
      if (have_prev_pose && dt > 0.0 && dt < 1.0) {
        const double tau = 1.0 / (2.0 * std::numbers::pi * cfg.velocity_filter_hz);
        fd_xd += dt / (dt + tau) * ((ps.x - prev_x) / dt - fd_xd);
      } else {
        fd_xd.setZero();
      }
      have_prev_pose = true;
      prev_pose_ns = s;
      prev_x = ps.x;
      ps.xd = fd_xd;
    }
    poses.write(ps);
    pose.accepted.fetch_add(1, std::memory_order_relaxed);
  }

  void use_twist(const geometry_msgs_msg_dds__TwistStamped_& m) {
    const auto& v = m.twist.linear;
    const auto& w = m.twist.angular;
    TwistSample t;
    t.xd << v.x, v.y, v.z, w.x, w.y, w.z;
    if (!t.xd.allFinite()) {
      twist.non_finite.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    if (!twist.in_order(stamp_ns(m.header.stamp))) return;
    twists.write(t);
    twist.accepted.fetch_add(1, std::memory_order_relaxed);
  }

  void use_buttons(const sensor_msgs_msg_dds__Joy_& m) {
    if (!buttons.in_order(stamp_ns(m.header.stamp))) return;
    ButtonSample b;
    const std::uint32_t n = m.buttons._length;
    for (std::uint32_t i = 0; i < n && i < 32; ++i)
      if (m.buttons._buffer[i] != 0) b.bits |= 1u << i;
    auto pressed = [&](int k) { return k >= 0 && static_cast<std::uint32_t>(k) < n && m.buttons._buffer[k] != 0; };
    b.clutch = pressed(opt.clutch_button);
    b.gripper = pressed(opt.gripper_button);
    button_states.write(b);
    buttons.accepted.fetch_add(1, std::memory_order_relaxed);
  }

  // --- writer thread -----------------------------------------------------------------
  void publish(const Wrench& f) {
    dds_return_t rc;
    if (opt.wrench_type == WrenchType::kWrenchStamped) {
      geometry_msgs_msg_dds__WrenchStamped_ w{};
      const auto wall =
          std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
              .count();
      w.header.stamp.sec = static_cast<std::int32_t>(wall / 1000000000);
      w.header.stamp.nanosec = static_cast<std::uint32_t>(wall % 1000000000);
      w.header.frame_id = const_cast<char*>(opt.frame_id.c_str());
      w.wrench.force = {f[0], f[1], f[2]};
      w.wrench.torque = {f[3], f[4], f[5]};
      rc = dds_write(wrench_writer, &w);
    } else {
      double data[6];
      for (int i = 0; i < 6; ++i) data[i] = f[i];
      std_msgs_msg_dds__Float64MultiArray_ a{};
      a.layout.dim = {0, 0, nullptr, false};
      a.layout.data_offset = 0;
      a.data = {6, 6, data, false};
      rc = dds_write(wrench_writer, &a);
    }
    if (rc < 0)
      write_errors.fetch_add(1, std::memory_order_relaxed);
    else
      published.fetch_add(1, std::memory_order_relaxed);
  }

  void write_loop() {
    std::uint32_t seen = ticket.load(std::memory_order_acquire);
    for (;;) {
      ticket.wait(seen, std::memory_order_acquire);
      seen = ticket.load(std::memory_order_acquire);
      if (stop.load(std::memory_order_acquire)) break;
      Wrench f;
      if (wrenches.read(f)) publish(f);
    }
    publish(Wrench::Zero());  // deactivated: the handle is left without a force
  }

  Ros2DeviceOptions opt;
  hw::DeviceConfig cfg;
  std::optional<net::DomainShare> domain;
  dds_entity_t participant = 0, publisher = 0, subscriber = 0;
  dds_entity_t pose_reader = 0, twist_reader = 0, buttons_reader = 0, wrench_writer = 0;

  // Pose listener only.
  bool have_prev_pose = false;
  std::int64_t prev_pose_ns = 0;
  Vec6 prev_x = Vec6::Zero(), fd_xd = Vec6::Zero();

  Stream pose, twist, buttons;
  net::Mailbox<PoseSample> poses;            // pose listener -> tick
  net::Mailbox<TwistSample> twists;          // twist listener -> tick
  net::Mailbox<ButtonSample> button_states;  // buttons listener -> tick
  net::Mailbox<Wrench> wrenches;             // tick -> writer thread
  std::atomic<std::uint32_t> ticket{0};
  std::atomic<bool> stop{false};
  std::thread writer;
  std::atomic<std::uint64_t> published{0}, write_errors{0}, non_finite_wrenches{0}, saturated{0}, stale_reads{0};
};

// ---------------------------------------------------------------------------- device

Ros2Device::Ros2Device() = default;
Ros2Device::~Ros2Device() { deactivate(); }

hw::DeviceCapabilities Ros2Device::capabilities() const {
  hw::DeviceCapabilities c;
  c.name = "ROS 2 haptic device driver (" + opt_.pose_topic + ")";
  c.has_force_output = true;
  c.max_force_N = opt_.max_force_N;
  c.max_torque_Nm = opt_.max_torque_Nm;
  // A grounded desktop device's few cm; rotations up to π (the rotation vector's range).
  c.x_min << -0.2, -0.2, -0.2, -std::numbers::pi, -std::numbers::pi, -std::numbers::pi;
  c.x_max = -c.x_min;
  c.nominal_rate_hz = 1000.0;  // forcedimension_ros2's hardware interface runs at 1 kHz
  return c;
}

void Ros2Device::configure(const hw::DeviceConfig& config) {
  if (active()) throw std::logic_error("ros2 device: configure() while active");
  if (!(config.period_s > 0.0 && config.period_s <= 0.1))
    throw std::invalid_argument("device period_s must be in (0, 0.1]");
  if (!config.scale.allFinite()) throw std::invalid_argument("device scale must be finite");
  if (!config.deadband.allFinite() || (config.deadband.array() < 0.0).any())
    throw std::invalid_argument("device deadband must be finite and >= 0");
  if (!(config.velocity_filter_hz > 0.0) || !std::isfinite(config.velocity_filter_hz))
    throw std::invalid_argument("device velocity_filter_hz must be positive");
  opt_ = Ros2DeviceOptions::from_device_options(config.options);
  cfg_ = config;
  configured_ = true;
}

void Ros2Device::activate() {
  if (!configured_) throw std::logic_error("ros2 device: configure() before activate()");
  if (active()) return;
  impl_ = std::make_unique<Impl>(opt_, cfg_);
  current_ = hw::MasterSample{};
  twist_.setZero();
  twist_fresh_ns_ = 0;
  buttons_ = 0;
  clutch_ = gripper_ = false;
  have_pose_ = false;
  fresh_ns_ = 0;
  if (opt_.connect_timeout_s > 0.0 && !wait_for_driver(opt_.connect_timeout_s)) {
    const auto c = counters();
    impl_.reset();
    throw std::runtime_error("ros2 device: no usable geometry_msgs/PoseStamped on " + opt_.pose_topic + " within " +
                             std::to_string(opt_.connect_timeout_s) + " s (" + std::to_string(c.pose.matched_writers) +
                             " writers matched, " + std::to_string(c.pose.received) + " samples received)");
  }
  active_.store(true, std::memory_order_release);
}

void Ros2Device::deactivate() noexcept {
  active_.store(false, std::memory_order_release);
  impl_.reset();  // the writer thread publishes a zero wrench before it ends
}

bool Ros2Device::read(hw::MasterSample& out, hw::TimeNs now_ns) noexcept {
  if (!active()) {
    out.valid = false;
    return false;
  }
  Impl& i = *impl_;
  PoseSample p;
  if (i.poses.read(p)) {
    have_pose_ = true;
    fresh_ns_ = now_ns;
    for (int k = 0; k < 6; ++k) {
      const double d = cfg_.deadband[k], v = p.x[k];
      current_.x[k] = cfg_.scale[k] * (std::abs(v) <= d ? 0.0 : v - std::copysign(d, v));
    }
    if (i.twist_reader == 0) twist_ = p.xd;
  }
  TwistSample t;
  if (i.twists.read(t)) {
    twist_ = t.xd;
    twist_fresh_ns_ = now_ns;
  } else if (i.twist_reader != 0 && 1e-9 * static_cast<double>(now_ns - twist_fresh_ns_) > opt_.stale_after_s) {
    twist_.setZero();  // a silent twist topic: no phantom velocity (the coupling would damp it)
  }
  ButtonSample b;
  if (i.button_states.read(b)) {
    buttons_ = b.bits;
    clutch_ = b.clutch;
    gripper_ = b.gripper;
  }
  current_.xd = cfg_.scale.cwiseProduct(twist_);
  current_.clutch = clutch_;
  current_.gripper = gripper_;
  current_.buttons = buttons_;
  current_.t_ns = fresh_ns_;
  const double age_s = 1e-9 * static_cast<double>(now_ns - fresh_ns_);
  current_.valid = have_pose_ && age_s <= opt_.stale_after_s;
  if (have_pose_ && !current_.valid) i.stale_reads.fetch_add(1, std::memory_order_relaxed);
  out = current_;
  return current_.valid;
}

bool Ros2Device::write(const Wrench& tau) noexcept {
  if (!active()) return false;
  Impl& i = *impl_;
  Wrench f = Wrench::Zero();
  if (tau.allFinite()) {
    f = cfg_.scale.cwiseProduct(tau);  // f_device = scale ⊙ f_M: the same power on each axis
  } else {
    i.non_finite_wrenches.fetch_add(1, std::memory_order_relaxed);  // never published: zero is
  }
  bool limited = false;
  if (const double n = f.head<3>().norm(); n > opt_.max_force_N) {
    f.head<3>() *= opt_.max_force_N / n;
    limited = true;
  }
  if (const double n = f.tail<3>().norm(); n > opt_.max_torque_Nm) {
    f.tail<3>() *= opt_.max_torque_Nm / n;
    limited = true;
  }
  if (limited) i.saturated.fetch_add(1, std::memory_order_relaxed);
  i.wrenches.write(f);
  i.ticket.fetch_add(1, std::memory_order_release);
  i.ticket.notify_one();
  return true;
}

Ros2DeviceCounters Ros2Device::counters() const {
  Ros2DeviceCounters c;
  if (!impl_) return c;
  const Impl& i = *impl_;
  i.pose.fill(c.pose, i.pose_reader);
  i.twist.fill(c.twist, i.twist_reader);
  i.buttons.fill(c.buttons, i.buttons_reader);
  c.wrenches_published = i.published.load();
  c.write_errors = i.write_errors.load();
  c.non_finite_wrenches = i.non_finite_wrenches.load();
  c.saturated_wrenches = i.saturated.load();
  c.stale_reads = i.stale_reads.load();
  dds_publication_matched_status_t pm{};
  if (dds_get_publication_matched_status(i.wrench_writer, &pm) == DDS_RETCODE_OK)
    c.matched_wrench_readers = static_cast<int>(pm.current_count);
  return c;
}

std::vector<std::pair<std::string, std::int64_t>> Ros2Device::diagnostics() const {
  const Ros2DeviceCounters c = counters();
  std::vector<std::pair<std::string, std::int64_t>> d;
  const auto n = [](std::uint64_t v) { return static_cast<std::int64_t>(v); };
  for (const auto& [name, s] : {std::pair<const char*, const Ros2StreamCounters&>{"pose", c.pose},
                                {"twist", c.twist}, {"buttons", c.buttons}}) {
    const std::string p(name);
    d.emplace_back(p + ".received", n(s.received));
    d.emplace_back(p + ".accepted", n(s.accepted));
    d.emplace_back(p + ".non_finite", n(s.non_finite));
    d.emplace_back(p + ".out_of_order", n(s.out_of_order));
    d.emplace_back(p + ".malformed", n(s.malformed));
    d.emplace_back(p + ".matched_writers", s.matched_writers);
  }
  d.emplace_back("wrenches_published", n(c.wrenches_published));
  d.emplace_back("write_errors", n(c.write_errors));
  d.emplace_back("non_finite_wrenches", n(c.non_finite_wrenches));
  d.emplace_back("saturated_wrenches", n(c.saturated_wrenches));
  d.emplace_back("stale_reads", n(c.stale_reads));
  d.emplace_back("matched_wrench_readers", c.matched_wrench_readers);
  return d;
}

bool Ros2Device::wait_for_driver(double timeout_s, bool with_wrench_reader) const {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (impl_ && std::chrono::steady_clock::now() < deadline) {
    const auto c = counters();
    if (c.pose.accepted > 0 && (!with_wrench_reader || c.matched_wrench_readers > 0)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

}  // namespace nudge::ros2
