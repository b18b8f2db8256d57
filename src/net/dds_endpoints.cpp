// Cyclone DDS (C API) endpoints. Everything DDS-specific is in this file.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "nudge/net/mailbox.hpp"
#include "nudge/net/transport.hpp"
#include "nudge/runtime/loop_mode.hpp"
#include "nudge/runtime/ros2_view.hpp"
#include "nudge_msgs/msg/OperatorCommand.h"
#include "nudge_msgs/msg/SlaveState.h"
#include "sensor_msgs/msg/JointState.h"
#include "std_msgs/msg/Float64MultiArray.h"
#include "std_msgs/msg/String.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "ros2_view_writer.hpp"
#include "wire.hpp"

namespace nudge::net {

using wire::from_wire;
using wire::to_ros_time;
using wire::to_wire;

std::int64_t steady_now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

namespace {

[[noreturn]] void fail(const std::string& what, dds_return_t rc) {
  throw std::runtime_error("DDS: " + what + ": " + dds_strretcode(rc));
}
dds_entity_t check(dds_entity_t e, const std::string& what) {
  if (e < 0) fail(what, e);
  return e;
}

// One Cyclone domain per domain id and process, shared by the endpoints living in it (a
// test may run a master and a slave in one process).
struct DomainRegistry {
  struct Entry {
    dds_entity_t domain = 0;
    int refs = 0;
    std::string config;
  };
  std::mutex mutex;
  std::map<std::uint32_t, Entry> domains;

  static DomainRegistry& get() {
    static DomainRegistry r;
    return r;
  }
  void acquire(std::uint32_t id, const std::string& config) {
    std::lock_guard lock(mutex);
    auto& e = domains[id];
    if (e.refs > 0) {
      if (e.config != config)
        throw std::runtime_error("DDS: domain " + std::to_string(id) +
                                 " already exists in this process with another network configuration");
      ++e.refs;
      return;
    }
    if (!config.empty()) {
      e.domain = dds_create_domain(id, config.c_str());
      if (e.domain < 0) {
        domains.erase(id);
        fail("cannot create domain " + std::to_string(id) + " with configuration " + config, e.domain);
      }
    }
    e.config = config;
    e.refs = 1;
  }
  void release(std::uint32_t id) {
    std::lock_guard lock(mutex);
    auto it = domains.find(id);
    if (it == domains.end()) return;
    if (--it->second.refs == 0) {
      if (it->second.domain > 0) dds_delete(it->second.domain);
      domains.erase(it);
    }
  }
};

dds_qos_t* stream_qos() {
  dds_qos_t* q = dds_create_qos();
  // 1 kHz control streams: a late sample is worthless, a retransmission only delays the
  // next one (reliable QoS stalls over a lossy link).
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  return q;
}

// The machinery shared by both endpoints: participant, publisher/subscriber (in the partition),
// one outgoing and one incoming stream.
template <class OutMsg, class OutWire, class InMsg, class InWire>
class Endpoint {
 public:
  Endpoint(const DdsOptions& opt, const LinkParams& link, const dds_topic_descriptor_t* out_desc,
           const char* out_topic, const dds_topic_descriptor_t* in_desc, const char* in_topic,
           std::uint64_t own_session = 0, const LinkArm& arm = {})
      : opt_(opt), link_(link), desc_(in_desc), own_session_(own_session), arm_(arm.fingerprint), receiver_(link) {
    opt.validate();
    std::strncpy(arm_name_, arm.name.c_str(), sizeof arm_name_ - 1);
    secured_ = opt.secured();
    config_ = opt.cyclone_config();
    DomainRegistry::get().acquire(opt.domain_id, config_);
    try {
      participant_ = check(dds_create_participant(opt.domain_id, nullptr, nullptr), "create participant");
      dds_qos_t* pq = dds_create_qos();
      // No partition QoS: the default partition (ROS 2's). A name isolates the pair.
      const char* part = opt.partition.c_str();
      if (!opt.partition.empty()) dds_qset_partition(pq, 1, &part);
      publisher_ = check(dds_create_publisher(participant_, pq, nullptr), "create publisher");
      subscriber_ = check(dds_create_subscriber(participant_, pq, nullptr), "create subscriber");
      dds_delete_qos(pq);
      dds_qos_t* q = stream_qos();
      out_topic_ = check_permitted(dds_create_topic(participant_, out_desc, out_topic, q, nullptr), std::string("topic ") + out_topic);
      in_topic_ = check_permitted(dds_create_topic(participant_, in_desc, in_topic, q, nullptr), std::string("topic ") + in_topic);
      writer_ = check_permitted(dds_create_writer(publisher_, out_topic_, q, nullptr), std::string("writer ") + out_topic);
      dds_listener_t* l = dds_create_listener(this);
      dds_lset_data_available(l, &Endpoint::on_data);
      reader_ = check_permitted(dds_create_reader(subscriber_, in_topic_, q, l), std::string("reader ") + in_topic);
      dds_delete_listener(l);
      dds_delete_qos(q);
    } catch (...) {
      teardown();
      throw;
    }
  }

  virtual ~Endpoint() { teardown(); }
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;

  void start_writer_thread() {
    if (opt_.writer_thread) thread_ = std::thread([this] { writer_loop(); });
  }

  void publish(const OutMsg& m) noexcept {
    if (!opt_.writer_thread) {
      write_now(m);
      return;
    }
    out_box_.write(m);
    ticket_.fetch_add(1, std::memory_order_release);
    ticket_.notify_one();
  }

  bool latest(Received<InMsg>& out) noexcept { return in_box_.read(out); }

  EndpointStatus status() const {
    EndpointStatus s;
    dds_publication_matched_status_t pm{};
    dds_subscription_matched_status_t sm{};
    if (dds_get_publication_matched_status(writer_, &pm) == DDS_RETCODE_OK) s.matched_readers = int(pm.current_count);
    if (dds_get_subscription_matched_status(reader_, &sm) == DDS_RETCODE_OK) s.matched_writers = int(sm.current_count);
    {
      std::lock_guard lock(stats_mutex_);
      s.incoming = stats_;
    }
    s.published = published_.load();
    s.write_errors = write_errors_.load();
    s.invalid = invalid_.load();
    s.not_commander = not_commander_.load();
    s.unacknowledged = unacknowledged_.load();
    s.other_commander = other_commander_.load();
    s.alarms = alarms_now(steady_now_ns());
    s.peer_alarms = peer_alarms_.load();
    s.secured = secured_;
    s.arm_mismatch = arm_mismatch_.load();
    s.version_mismatch = version_mismatch_.load();
    s.peer_version = peer_version_.load();
    {
      std::lock_guard lock(stats_mutex_);
      s.peer_arm_fingerprint = peer_arm_;
      s.peer_arm_name = peer_arm_name_;
    }
    return s;
  }

  // LinkAlarm bits of this side at now_ns (any thread, lock-free).
  std::uint32_t alarms_now(std::int64_t now_ns) const noexcept {
    const std::int64_t hold = static_cast<std::int64_t>(link_.alarm_hold_s * 1e9);
    auto recent = [&](const std::atomic<std::int64_t>& t) {
      const std::int64_t v = t.load(std::memory_order_relaxed);
      return v != 0 && now_ns - v <= hold;
    };
    std::uint32_t a = 0;
    if (recent(last_foreign_ns_)) a |= kAlarmForeignSender;
    if (recent(last_jump_ns_)) a |= kAlarmSequenceJump;
    if (recent(last_not_commander_ns_)) a |= kAlarmNotCommander;
    if (recent(last_takeover_ns_)) a |= kAlarmTakenOver;
    return a;
  }

  bool wait_for_peer(double timeout_s) const {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      const auto s = status();
      if (s.matched_readers > 0 && s.matched_writers > 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

 protected:
  // Writes one sample (writer thread, or the caller in direct mode).
  virtual void write_now(const OutMsg& m) noexcept {
    OutWire w{};
    to_wire(m, w);
    w.link_alarms |= alarms_now(steady_now_ns());  // the other side sees this side's alarms
    w.arm_fingerprint = arm_;
    std::memcpy(w.arm_name, arm_name_, sizeof arm_name_);
    if (dds_write(writer_, &w) < 0)
      write_errors_.fetch_add(1, std::memory_order_relaxed);
    else
      published_.fetch_add(1, std::memory_order_relaxed);
  }

  // Derived classes call this first in their destructor: the writer thread calls the
  // virtual write_now().
  void teardown() {
    if (thread_.joinable()) {
      stop_.store(true, std::memory_order_release);
      ticket_.fetch_add(1, std::memory_order_release);
      ticket_.notify_all();
      thread_.join();
    }
    if (participant_ > 0) {
      dds_delete(participant_);  // deletes every child entity, and stops the listener
      participant_ = 0;
    }
    if (!released_) {
      released_ = true;
      DomainRegistry::get().release(opt_.domain_id);
    }
  }

  dds_entity_t participant_ = 0, publisher_ = 0;

  // A writer or reader the permissions of --security do not allow gets a message that says so.
  dds_entity_t check_permitted(dds_entity_t e, const std::string& what) const {
    if (e == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
      throw std::runtime_error("DDS: " + what + ": not allowed by the permissions in " + opt_.security_dir +
                               " (a node folder of another role? see `nudge keys`)");
    return check(e, what);
  }

 private:
  static void on_data(dds_entity_t reader, void* arg) {
    auto* self = static_cast<Endpoint*>(arg);
    // Serialized samples, converted here (not by dds_take) so that the encapsulation can be
    // checked first (wire::to_sample).
    ddsi_serdata* samples[4] = {nullptr, nullptr, nullptr, nullptr};
    dds_sample_info_t infos[4];
    for (;;) {
      const dds_return_t n = dds_takecdr(reader, samples, 4, infos, 0);
      if (n <= 0) break;
      const std::int64_t now = steady_now_ns();
      for (int i = 0; i < n; ++i) {
        if (infos[i].valid_data) self->on_sample(samples[i], self->source_of(infos[i].publication_handle), now);
        ddsi_serdata_unref(samples[i]);
      }
    }
  }

  // The sending writer, as a hash of its GUID (stable across rediscovery, unlike the
  // instance handle). Listener thread only; the lookup runs once per new writer.
  std::uint64_t source_of(dds_instance_handle_t h) {
    if (h == last_handle_ && h != 0) return last_source_;
    std::uint64_t id = 0;
    if (dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader_, h)) {
      id = 1469598103934665603ull;  // FNV-1a over the 16 GUID bytes
      for (unsigned char b : ep->key.v) id = (id ^ b) * 1099511628211ull;
      dds_builtintopic_free_endpoint(ep);
    } else {
      id = 0x8000000000000000ull | h;  // unknown writer (not matched any more): its handle
    }
    last_handle_ = h;
    last_source_ = id;
    return id;
  }

  void on_sample(const ddsi_serdata* sd, std::uint64_t source, std::int64_t now) {
    InWire w;
    if (wire::to_sample(sd, desc_, &w, sizeof w) != nullptr) {
      invalid_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    // Before any other check: a peer of another protocol, or one driving another arm, is
    // refused as a whole (the tick never sees it; the program reports it from status()).
    if (w.protocol_version != kProtocolVersion) {
      peer_version_.store(w.protocol_version, std::memory_order_relaxed);
      version_mismatch_.fetch_add(1, std::memory_order_relaxed);
      dds_sample_free(&w, desc_, DDS_FREE_CONTENTS);
      return;
    }
    if (arm_ != 0 && w.arm_fingerprint != 0 && w.arm_fingerprint != arm_) {
      {
        std::lock_guard lock(stats_mutex_);
        peer_arm_ = w.arm_fingerprint;
        std::memcpy(peer_arm_name_, w.arm_name, sizeof peer_arm_name_);
        peer_arm_name_[sizeof peer_arm_name_ - 1] = '\0';  // whatever the peer sent
      }
      arm_mismatch_.fetch_add(1, std::memory_order_relaxed);
      dds_sample_free(&w, desc_, DDS_FREE_CONTENTS);
      return;
    }
    Received<InMsg> r;
    from_wire(w, r.msg);
    dds_sample_free(&w, desc_, DDS_FREE_CONTENTS);
    if (invalid_reason(r.msg) != nullptr) {  // corrupt content: dropped before the link gate
      invalid_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    SampleMeta meta{r.msg.session, r.msg.sequence, source, Handover::kNone};
    if constexpr (std::is_same_v<InMsg, CommandMsg>) {
      meta.handover = r.msg.handover;
    } else if (own_session_ != 0) {
      // A master uses only the states of a slave that follows it. A slave that names
      // another master is an alarm (two masters on one link); one that names none has not
      // bound to a master yet (or was released).
      if (r.msg.commander_session != own_session_) {
        if (r.msg.commander_session == 0) {
          unacknowledged_.fetch_add(1, std::memory_order_relaxed);
        } else {
          not_commander_.fetch_add(1, std::memory_order_relaxed);
          other_commander_.store(r.msg.commander_session, std::memory_order_relaxed);
          last_not_commander_ns_.store(now, std::memory_order_relaxed);
        }
        return;
      }
      // The slave acknowledges this master: a restarted slave (new session) may replace a
      // bound one that has been silent for handover_quiet_s.
      meta.handover = Handover::kTakeOver;
    }
    SampleVerdict v;
    {
      std::lock_guard lock(stats_mutex_);  // listener thread vs status(); never the tick
      v = receiver_.on_sample(meta, now, r.arrival);
      stats_ = receiver_.stats();
    }
    if (v == SampleVerdict::kForeign) last_foreign_ns_.store(now, std::memory_order_relaxed);
    if (v == SampleVerdict::kJump) last_jump_ns_.store(now, std::memory_order_relaxed);
    if (v == SampleVerdict::kTakenOver) last_takeover_ns_.store(now, std::memory_order_relaxed);
    if (accepted(v)) {
      peer_alarms_.store(r.msg.link_alarms, std::memory_order_relaxed);
      in_box_.write(r);
    }
  }

  void writer_loop() {
    std::uint32_t seen = 0;
    OutMsg m;
    while (!stop_.load(std::memory_order_acquire)) {
      ticket_.wait(seen, std::memory_order_acquire);
      seen = ticket_.load(std::memory_order_acquire);
      if (stop_.load(std::memory_order_acquire)) break;
      if (out_box_.read(m)) write_now(m);
    }
  }

  DdsOptions opt_;
  LinkParams link_;
  const dds_topic_descriptor_t* desc_;
  std::uint64_t own_session_;
  std::uint64_t arm_;                 // this side's arm fingerprint (0: none announced, none checked)
  char arm_name_[128] = {};
  std::uint64_t peer_arm_ = 0;        // the last refused peer's arm (under stats_mutex_)
  char peer_arm_name_[128] = {};
  std::atomic<std::uint64_t> arm_mismatch_{0}, version_mismatch_{0};
  std::atomic<std::uint32_t> peer_version_{0};
  bool secured_ = false;
  std::string config_;
  dds_instance_handle_t last_handle_ = 0;
  std::uint64_t last_source_ = 0;
  std::atomic<std::int64_t> last_foreign_ns_{0}, last_jump_ns_{0}, last_not_commander_ns_{0}, last_takeover_ns_{0};
  std::atomic<std::uint64_t> not_commander_{0}, unacknowledged_{0}, other_commander_{0};
  std::atomic<std::uint32_t> peer_alarms_{0};
  dds_entity_t subscriber_ = 0, out_topic_ = 0, in_topic_ = 0, writer_ = 0, reader_ = 0;
  StreamReceiver receiver_;
  mutable std::mutex stats_mutex_;
  StreamStats stats_;
  Mailbox<OutMsg> out_box_;
  Mailbox<Received<InMsg>> in_box_;
  std::atomic<std::uint32_t> ticket_{0};
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> published_{0}, write_errors_{0}, invalid_{0};
  std::thread thread_;
  bool released_ = false;
};

}  // namespace


// ---------------------------------------------------------------------------------------

using MasterBase = Endpoint<CommandMsg, nudge_msgs_msg_dds__OperatorCommand_, StateMsg, nudge_msgs_msg_dds__SlaveState_>;
using SlaveBase = Endpoint<StateMsg, nudge_msgs_msg_dds__SlaveState_, CommandMsg, nudge_msgs_msg_dds__OperatorCommand_>;

struct MasterEndpoint::Impl : MasterBase {
  Impl(const DdsOptions& o, const LinkParams& l, std::uint64_t session, const LinkArm& arm)
      : MasterBase(o, l, &nudge_msgs_msg_dds__OperatorCommand__desc, kCommandTopic,
                   &nudge_msgs_msg_dds__SlaveState__desc, kStateTopic, session, arm) {
    start_writer_thread();
  }
  ~Impl() override { teardown(); }
};

MasterEndpoint::MasterEndpoint(const DdsOptions& options, const LinkParams& link, std::uint64_t session,
                               const LinkArm& arm)
    : impl_(std::make_unique<Impl>(options, link, session, arm)) {}
MasterEndpoint::~MasterEndpoint() = default;
void MasterEndpoint::publish(const CommandMsg& msg) noexcept { impl_->publish(msg); }
bool MasterEndpoint::latest(Received<StateMsg>& out) noexcept { return impl_->latest(out); }
EndpointStatus MasterEndpoint::status() const { return impl_->status(); }
bool MasterEndpoint::wait_for_peer(double timeout_s) const { return impl_->wait_for_peer(timeout_s); }

// The slave also publishes for ROS 2 tools, in the default partition (docs/ros2.md): its joints
// (sensor_msgs/JointState), /tf and /tf_static (tf2_msgs/TFMessage, runtime/ros2_view.hpp's
// list), /nudge/guidance (std_msgs/Float64MultiArray) and, once, /robot_description
// (std_msgs/String). All from the writer thread (write_now), never from the tick; the
// messages' buffers (frame ids, names, arrays) are prepared here, at setup.
struct SlaveEndpoint::Impl : SlaveBase {
  Impl(const DdsOptions& o, const std::vector<std::string>& names, const LinkParams& l, const LinkArm& arm)
      : SlaveBase(o, l, &nudge_msgs_msg_dds__SlaveState__desc, kStateTopic, &nudge_msgs_msg_dds__OperatorCommand__desc,
                  kCommandTopic, 0, arm),
        decimation_(o.joint_states_decimation),
        tf_decimation_(o.tf_decimation),
        tf_model_(o.tf_model),
        view_(participant_, view_options(o, names),
              [this](dds_entity_t e, const std::string& what) { return check_permitted(e, what); }) {
    start_writer_thread();
  }
  ~Impl() override { teardown(); }

 protected:
  void write_now(const StateMsg& m) noexcept override {
    SlaveBase::write_now(m);
    ++count_;
    const bool js = decimation_ > 0 && count_ % static_cast<unsigned>(decimation_) == 0;
    const bool tf = tf_decimation_ > 0 && count_ % static_cast<unsigned>(tf_decimation_) == 0;
    if (!js && !tf) return;
    builtin_interfaces_msg_dds__Time_ stamp{};  // one stamp for every topic of this state
    to_ros_time(stamp);
    if (js) view_.write_joint_states(m.q.data(), m.qd.data(), stamp);
    if (tf) {
      view_.write_tf(tf_input(m), stamp);
      view_.write_guidance(guidance(m));
    }
  }

 private:
  static detail::Ros2ViewWriterOptions view_options(const DdsOptions& o, const std::vector<std::string>& names) {
    detail::Ros2ViewWriterOptions v;
    v.joint_names = names;
    v.ros_namespace = o.ros_namespace;
    v.joint_states = o.joint_states_decimation > 0;
    v.tf_and_guidance = o.tf_decimation > 0;
    v.flange_T_tool = o.tf_model != nullptr ? std::optional<Pose>(o.tf_model->flange_T_tool) : o.flange_T_tool;
    v.robot_description = o.robot_description;
    return v;
  }

  // /tf: the model's forward kinematics of the state's q when the arm is known (the q that
  // /joint_states carries with the same stamp), else the state's tool pose.
  runtime::TfInput tf_input(const StateMsg& m) noexcept {
    runtime::TfInput in;
    if (tf_model_ != nullptr) {
      model::forward_kinematics(*tf_model_, m.q, fk_);  // fixed size: no allocation
      runtime::pose_to_arrays(fk_.base_T_tool, in.base_p_tool, in.base_q_tool_wxyz);
    } else {
      runtime::pose_to_arrays(m.base_T_tool, in.base_p_tool, in.base_q_tool_wxyz);
    }
    runtime::pose_to_arrays(m.base_T_object, in.base_p_object, in.base_q_object_wxyz);
    return in;
  }

  // The fields a slave does not have (its loop's tick timing) are NaN, as in recordings.
  runtime::GuidanceValues guidance(const StateMsg& m) const noexcept {
    runtime::GuidanceValues g;
    for (int i = 0; i < 6; ++i) {
      g.lambda[static_cast<std::size_t>(i)] = i < m.cue_dof ? m.lambda[i] : 0.0;
      g.cues[static_cast<std::size_t>(i)] = i < m.cue_dof ? m.cues[i] : 0.0;
      g.energy_in_J[static_cast<std::size_t>(i)] = m.energy_in_J[i];
      g.energy_out_J[static_cast<std::size_t>(i)] = m.energy_out_J[i];
    }
    g.cost_H = m.cost;
    g.operator_dof = m.cue_dof;
    // runtime::LoopMode of the slave's link: following = kRunning, else kWatchdogStop.
    g.mode = static_cast<double>(m.link_state == LinkState::kFollowing ? runtime::LoopMode::kRunning
                                                                      : runtime::LoopMode::kWatchdogStop);
    g.step_result = m.step_result;
    g.slave_status = m.slave_status;
    g.task_status = m.task_status;
    g.guard_flags = m.guard_flags;
    g.distance_m = m.distance_m;
    g.gripper_opening_m = m.gripper_opening_m;
    g.close_gripper = m.close_gripper;
    g.gripper_closed = m.gripper_closed;
    g.object_grasped = m.object_grasped;
    g.table_contact = m.table_contact;
    g.tick = static_cast<double>(m.sequence);
    g.period_s = std::numeric_limits<double>::quiet_NaN();
    g.compute_s = std::numeric_limits<double>::quiet_NaN();
    g.n_joints = static_cast<double>(view_.options().joint_names.size());
    return g;
  }

  int decimation_, tf_decimation_;
  const model::Model* tf_model_;
  model::Data fk_;  // writer thread only
  detail::Ros2ViewWriter view_;
  unsigned count_ = 0;
};

SlaveEndpoint::SlaveEndpoint(const DdsOptions& options, const std::vector<std::string>& joint_names,
                             const LinkParams& link, const LinkArm& arm)
    : impl_(std::make_unique<Impl>(options, joint_names, link, arm)) {}
SlaveEndpoint::~SlaveEndpoint() = default;
void SlaveEndpoint::publish(const StateMsg& msg) noexcept { impl_->publish(msg); }
bool SlaveEndpoint::latest(Received<CommandMsg>& out) noexcept { return impl_->latest(out); }
EndpointStatus SlaveEndpoint::status() const { return impl_->status(); }
bool SlaveEndpoint::wait_for_peer(double timeout_s) const { return impl_->wait_for_peer(timeout_s); }

DomainShare::DomainShare(std::uint32_t domain_id, const std::string& config) : id_(domain_id) {
  DomainRegistry::get().acquire(domain_id, config);
}
DomainShare::~DomainShare() { DomainRegistry::get().release(id_); }

}  // namespace nudge::net
