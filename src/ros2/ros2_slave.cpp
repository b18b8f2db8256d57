#include "nudge/ros2/ros2_slave.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <thread>

#include "nudge/net/mailbox.hpp"
#include "sensor_msgs/msg/JointState.h"
#include "std_msgs/msg/Bool.h"
#include "std_msgs/msg/Float64MultiArray.h"
#include "dds_node.hpp"
#include "wire.hpp"  // src/net: the hardened CDR -> sample conversion (XCDR1 only)

namespace nudge::ros2 {

namespace {

bool valid_name_token(const std::string& s) {
  // ROS 2 names: [A-Za-z0-9_/~], no "//", tokens not starting with a digit.
  if (s.empty()) return false;
  if (s.find("//") != std::string::npos) return false;
  if (s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_/") != std::string::npos)
    return false;
  for (std::size_t i = 0; i < s.size(); ++i)
    if ((i == 0 || s[i - 1] == '/') && s[i] >= '0' && s[i] <= '9') return false;
  return true;
}

[[noreturn]] void fail(const std::string& what, dds_return_t rc) {
  throw std::runtime_error("ros2: " + what + ": " + dds_strretcode(rc));
}
dds_entity_t check(dds_entity_t e, const std::string& what) {
  if (e < 0) fail(what, e);
  return e;
}

struct JointSample {
  JointVec q = JointVec::Zero(), qd = JointVec::Zero();
  double stamp_s = 0.0;
};
struct CommandSample {
  std::array<double, kMaxDof> qd{};
  bool close_gripper = false;
};

}  // namespace

net::DdsOptions Ros2SlaveOptions::default_dds() {
  net::DdsOptions d;
  if (const char* id = std::getenv("ROS_DOMAIN_ID"); id != nullptr && *id != '\0') {
    char* end = nullptr;
    const long v = std::strtol(id, &end, 10);
    if (end == id || *end != '\0' || v < 0 || v > 232)
      throw std::invalid_argument(std::string("ros2: ROS_DOMAIN_ID '") + id + "' is not a domain id in [0, 232]");
    d.domain_id = static_cast<std::uint32_t>(v);
  }
  if (const char* lo = std::getenv("ROS_LOCALHOST_ONLY"); lo != nullptr && std::string(lo) == "1")
    d.network_interface = "lo";
  return d;
}

std::string dds_topic_name(const std::string& ros_topic) {
  std::string t = ros_topic;
  if (!t.empty() && t.front() == '/') t.erase(t.begin());
  if (!valid_name_token(t) || t.back() == '/' || t.front() == '/')
    throw std::invalid_argument("ros2: '" + ros_topic + "' is not a valid ROS 2 topic name");
  return "rt/" + t;
}

void Ros2SlaveOptions::validate() const {
  net::DdsOptions d = dds;
  d.partition = partition.empty() ? "ros2" : partition;  // "" is ours to mean the default partition
  d.validate();
  dds_topic_name(joint_states_topic);
  dds_topic_name(commands_topic());
  if (controller.empty() || controller.find('/') != std::string::npos || !valid_name_token(controller))
    throw std::invalid_argument("ros2: controller name '" + controller + "' is not a valid ROS 2 node name");
  if (!gripper_topic.empty()) dds_topic_name(gripper_topic);
  if (!(stale_after_s > 0.0 && stale_after_s <= 10.0))
    throw std::invalid_argument("ros2: stale_after_s must be in (0, 10] s, got " + std::to_string(stale_after_s));
  if (!(connect_timeout_s > 0.0 && connect_timeout_s <= 600.0))
    throw std::invalid_argument("ros2: connect_timeout_s must be in (0, 600] s, got " + std::to_string(connect_timeout_s));
  if (joint_names.size() > static_cast<std::size_t>(kMaxDof))
    throw std::invalid_argument("ros2: at most " + std::to_string(kMaxDof) + " joint names");
  for (std::size_t i = 0; i < joint_names.size(); ++i) {
    if (joint_names[i].empty()) throw std::invalid_argument("ros2: empty joint name");
    for (std::size_t j = 0; j < i; ++j)
      if (joint_names[i] == joint_names[j])
        throw std::invalid_argument("ros2: joint name '" + joint_names[i] + "' given twice");
  }
}

struct Ros2Slave::Impl {
  Impl(const Ros2SlaveOptions& o, const std::vector<std::string>& joint_names)
      : opt(o), names(joint_names), n(joint_names.size()) {
    // Shared with the nudge link's endpoints when they use the same domain id (and network).
    domain.emplace(opt.dds.domain_id, opt.dds.cyclone_config());
    try {
      const detail::DdsNode node = detail::make_dds_node(opt.dds.domain_id, opt.partition, "ros2");
      participant = node.participant;
      publisher = node.publisher;
      subscriber = node.subscriber;

      // ros2_control's QoS: rclcpp's default (reliable, volatile, keep last) for the command
      // subscriptions of forward_command_controller and for joint_state_broadcaster.
      dds_qos_t* q = dds_create_qos();
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(1));
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      const std::string js = dds_topic_name(opt.joint_states_topic), cmd = dds_topic_name(opt.commands_topic());
      js_topic = check(dds_create_topic(participant, &sensor_msgs_msg_dds__JointState__desc, js.c_str(), q, nullptr),
                       "topic " + js);
      cmd_topic = check(dds_create_topic(participant, &std_msgs_msg_dds__Float64MultiArray__desc, cmd.c_str(), q, nullptr),
                        "topic " + cmd);
      cmd_writer = check(dds_create_writer(publisher, cmd_topic, q, nullptr), "writer " + cmd);
      if (!opt.gripper_topic.empty()) {
        const std::string g = dds_topic_name(opt.gripper_topic);
        grip_topic = check(dds_create_topic(participant, &std_msgs_msg_dds__Bool__desc, g.c_str(), q, nullptr), "topic " + g);
        grip_writer = check(dds_create_writer(publisher, grip_topic, q, nullptr), "writer " + g);
      }
      dds_listener_t* l = dds_create_listener(this);
      dds_lset_data_available(l, &Impl::on_data);
      // The joint-state reader asks only best effort: a reliable reader never matches a
      // best-effort writer (DDS's requested/offered rule), and drivers publish joint states
      // both ways; keep-last-1 of the newest state is all the tick uses.
      dds_qos_t* qr = dds_create_qos();
      dds_copy_qos(qr, q);
      dds_qset_reliability(qr, DDS_RELIABILITY_BEST_EFFORT, 0);
      js_reader = check(dds_create_reader(subscriber, js_topic, qr, l), "reader " + js);
      dds_delete_qos(qr);
      dds_delete_listener(l);
      dds_delete_qos(q);
    } catch (...) {
      teardown();
      throw;
    }
    cached_index.fill(-1);
    writer = std::thread([this] { write_loop(); });
  }
  ~Impl() { teardown(); }

  void teardown() {
    if (writer.joinable()) {
      stop.store(true, std::memory_order_release);
      ticket.fetch_add(1, std::memory_order_release);
      ticket.notify_all();
      writer.join();
    }
    if (participant > 0) dds_delete(participant);  // its children, and stops the listener
    participant = 0;
    domain.reset();
  }

  // --- listener thread ---------------------------------------------------------------
  static void on_data(dds_entity_t reader, void* arg) {
    auto* self = static_cast<Impl*>(arg);
    ddsi_serdata* samples[4] = {nullptr, nullptr, nullptr, nullptr};
    dds_sample_info_t infos[4];
    for (;;) {
      const dds_return_t k = dds_takecdr(reader, samples, 4, infos, 0);
      if (k <= 0) break;
      for (int i = 0; i < k; ++i) {
        if (infos[i].valid_data) self->on_sample(samples[i]);
        ddsi_serdata_unref(samples[i]);
      }
    }
  }

  void on_sample(const ddsi_serdata* sd) {
    received.fetch_add(1, std::memory_order_relaxed);
    sensor_msgs_msg_dds__JointState_ m;
    if (net::wire::to_sample(sd, &sensor_msgs_msg_dds__JointState__desc, &m, sizeof m) != nullptr) {
      malformed.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    classify(m);
    dds_sample_free(&m, &sensor_msgs_msg_dds__JointState__desc, DDS_FREE_CONTENTS);
  }

  void classify(const sensor_msgs_msg_dds__JointState_& m) {
    const std::uint32_t len = m.name._length;
    if (m.position._length != len || (m.velocity._length != len && m.velocity._length != 0)) {
      malformed.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    JointSample s;
    for (std::size_t j = 0; j < n; ++j) {
      // The index of our joint j in the message: the last message's, if the name is still
      // there (the usual case: drivers keep their order), else a search.
      int k = cached_index[j];
      if (k < 0 || static_cast<std::uint32_t>(k) >= len || m.name._buffer[k] == nullptr ||
          names[j] != m.name._buffer[k]) {
        k = -1;
        for (std::uint32_t i = 0; i < len; ++i)
          if (m.name._buffer[i] != nullptr && names[j] == m.name._buffer[i]) {
            k = static_cast<int>(i);
            break;
          }
        if (k < 0) {
          missing_joint.fetch_add(1, std::memory_order_relaxed);
          return;
        }
        cached_index[j] = k;
      }
      const double p = m.position._buffer[k];
      const double v = m.velocity._length == len ? m.velocity._buffer[k] : 0.0;
      if (!std::isfinite(p) || !std::isfinite(v)) {
        non_finite.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      s.q[static_cast<int>(j)] = p;
      s.qd[static_cast<int>(j)] = v;
    }
    s.stamp_s = static_cast<double>(m.header.stamp.sec) + 1e-9 * static_cast<double>(m.header.stamp.nanosec);
    if (have_stamp && s.stamp_s < last_stamp_s) {
      out_of_order.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    have_stamp = true;
    last_stamp_s = s.stamp_s;
    joints.write(s);
    accepted.fetch_add(1, std::memory_order_relaxed);
  }

  // --- writer thread -----------------------------------------------------------------
  void write_loop() {
    std::uint32_t seen = ticket.load(std::memory_order_acquire);
    double data[kMaxDof] = {};
    bool have_grip = false, last_grip = false;
    for (;;) {
      ticket.wait(seen, std::memory_order_acquire);
      seen = ticket.load(std::memory_order_acquire);
      if (stop.load(std::memory_order_acquire)) return;
      CommandSample c;
      if (!commands.read(c)) continue;
      std_msgs_msg_dds__Float64MultiArray_ w{};
      for (std::size_t j = 0; j < n; ++j) data[j] = c.qd[j];
      w.layout.dim = {0, 0, nullptr, false};
      w.layout.data_offset = 0;
      w.data = {static_cast<std::uint32_t>(n), static_cast<std::uint32_t>(n), data, false};
      if (dds_write(cmd_writer, &w) < 0)
        write_errors.fetch_add(1, std::memory_order_relaxed);
      else
        published.fetch_add(1, std::memory_order_relaxed);
      if (grip_writer > 0 && (!have_grip || c.close_gripper != last_grip)) {
        std_msgs_msg_dds__Bool_ b{c.close_gripper};
        if (dds_write(grip_writer, &b) < 0) write_errors.fetch_add(1, std::memory_order_relaxed);
        have_grip = true;
        last_grip = c.close_gripper;
      }
    }
  }

  // --- tick side ---------------------------------------------------------------------
  void send(const JointVec& qd, bool close_gripper) noexcept {
    CommandSample c;
    for (std::size_t j = 0; j < n; ++j) c.qd[j] = qd[static_cast<int>(j)];
    c.close_gripper = close_gripper;
    commands.write(c);
    ticket.fetch_add(1, std::memory_order_release);
    ticket.notify_one();
  }

  Ros2SlaveOptions opt;
  std::vector<std::string> names;
  std::size_t n;
  std::optional<net::DomainShare> domain;
  dds_entity_t participant = 0, publisher = 0, subscriber = 0;
  dds_entity_t js_topic = 0, cmd_topic = 0, grip_topic = 0, js_reader = 0, cmd_writer = 0, grip_writer = 0;

  // Listener thread only.
  std::array<int, kMaxDof> cached_index{};
  bool have_stamp = false;
  double last_stamp_s = 0.0;

  net::Mailbox<JointSample> joints;      // listener -> tick
  net::Mailbox<CommandSample> commands;  // tick -> writer thread
  std::atomic<std::uint32_t> ticket{0};
  std::atomic<bool> stop{false};
  std::thread writer;

  std::atomic<std::uint64_t> received{0}, accepted{0}, missing_joint{0}, non_finite{0}, out_of_order{0}, malformed{0};
  std::atomic<std::uint64_t> published{0}, write_errors{0}, stale_faults{0};
};

Ros2Slave::Ros2Slave(const Ros2SlaveOptions& options, const std::vector<std::string>& model_joint_names) {
  options.validate();
  names_ = options.joint_names.empty() ? model_joint_names : options.joint_names;
  if (names_.empty() || names_.size() > static_cast<std::size_t>(kMaxDof))
    throw std::invalid_argument("ros2: the slave needs 1 to " + std::to_string(kMaxDof) + " joint names, got " +
                                std::to_string(names_.size()));
  if (!model_joint_names.empty() && names_.size() != model_joint_names.size())
    throw std::invalid_argument("ros2: " + std::to_string(names_.size()) + " joint names for a model of " +
                                std::to_string(model_joint_names.size()) + " joints");
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i].empty()) throw std::invalid_argument("ros2: the model has an unnamed joint: give ros2 joint names");
    for (std::size_t j = 0; j < i; ++j)
      if (names_[i] == names_[j]) throw std::invalid_argument("ros2: joint name '" + names_[i] + "' given twice");
  }
  impl_ = std::make_unique<Impl>(options, names_);
}

Ros2Slave::~Ros2Slave() = default;

void Ros2Slave::reset(const JointVec& q0, const Pose& base_T_object) {
  if (!have_state_) {
    state_.q = q0;
    state_.qd.setZero();
  }
  if (!wait_for_arm(impl_->opt.connect_timeout_s)) {
    const auto c = counters();
    if (c.accepted == 0)
      throw std::runtime_error("ros2: no usable sensor_msgs/JointState with joints " + names_.front() + ".. on " +
                               impl_->opt.joint_states_topic + " within " + std::to_string(impl_->opt.connect_timeout_s) +
                               " s (" + std::to_string(c.matched_joint_state_writers) + " writers matched, " +
                               std::to_string(c.received) + " samples received, " + std::to_string(c.missing_joint) +
                               " without all our joints)");
    throw std::runtime_error("ros2: no subscriber on " + impl_->opt.commands_topic() + " within " +
                             std::to_string(impl_->opt.connect_timeout_s) + " s: is the controller '" +
                             impl_->opt.controller + "' loaded and active?");
  }
  // The newest state (one arrives every 10-20 ms; the one wait_for_arm saw may have been read
  // by step() already, then the older state_ stays until the next).
  JointSample s;
  bool got = false;
  for (int i = 0; i < 1000 && !(got = impl_->joints.read(s)); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (got) {
    have_state_ = true;
    state_.q = s.q;
    state_.qd = s.qd;
    state_.t_s = s.stamp_s;
    last_stamp_s_ = s.stamp_s;
  }
  state_.base_T_object = base_T_object;
  state_.object_grasped = false;
  since_fresh_s_ = 0.0;
}

hw::SlaveStatus Ros2Slave::step(const hw::SlaveCommand& cmd, double dt_s) noexcept {
  JointSample s;
  if (impl_->joints.read(s)) {
    have_state_ = true;
    since_fresh_s_ = 0.0;
    state_.q = s.q;
    state_.qd = s.qd;
    state_.t_s = s.stamp_s;
    last_stamp_s_ = s.stamp_s;
  } else if (std::isfinite(dt_s) && dt_s > 0.0) {
    since_fresh_s_ += dt_s;
  }
  const bool stale = since_fresh_s_ > impl_->opt.stale_after_s;
  const bool bad_dt = !(dt_s > 0.0) || !std::isfinite(dt_s);
  if (stale || bad_dt) {
    impl_->send(JointVec::Zero(), cmd.close_gripper);
    if (stale) impl_->stale_faults.fetch_add(1, std::memory_order_relaxed);
    return hw::SlaveStatus::kFault;
  }
  // The time of the state: the newest joint state's stamp, held (and advanced by dt) until
  // the next one, so that the loop's slave heartbeat (which expects a 1 kHz slave) sees this
  // process alive; a silent arm is caught by stale_after_s above.
  state_.t_s = last_stamp_s_ + since_fresh_s_;
  state_.gripper_closed = cmd.close_gripper;  // no gripper feedback over this interface
  impl_->send(cmd.qd, cmd.close_gripper);
  return hw::SlaveStatus::kOk;
}

Ros2SlaveCounters Ros2Slave::counters() const {
  Ros2SlaveCounters c;
  const Impl& i = *impl_;
  c.received = i.received.load();
  c.accepted = i.accepted.load();
  c.missing_joint = i.missing_joint.load();
  c.non_finite = i.non_finite.load();
  c.out_of_order = i.out_of_order.load();
  c.malformed = i.malformed.load();
  c.commands_published = i.published.load();
  c.write_errors = i.write_errors.load();
  c.stale_faults = i.stale_faults.load();
  dds_publication_matched_status_t pm{};
  if (dds_get_publication_matched_status(i.cmd_writer, &pm) == DDS_RETCODE_OK)
    c.matched_command_readers = static_cast<int>(pm.current_count);
  dds_subscription_matched_status_t sm{};
  if (dds_get_subscription_matched_status(i.js_reader, &sm) == DDS_RETCODE_OK)
    c.matched_joint_state_writers = static_cast<int>(sm.current_count);
  return c;
}

bool Ros2Slave::wait_for_arm(double timeout_s) const {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    const auto c = counters();
    if (c.accepted > 0 && c.matched_command_readers > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

}  // namespace nudge::ros2
