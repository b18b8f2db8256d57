#pragma once
// DDS (Cyclone DDS) endpoints of the two processes. Each owns one domain participant, the
// writer of its outgoing 1 kHz stream and the reader of the incoming one, both best effort,
// keep last 1, volatile, on the ROS 2 topics rt/nudge/operator_command and rt/nudge/slave_state
// (types ros2/nudge_msgs). The domain id (and, for isolation, a DDS partition) select the
// master-slave pair.
//
// Real-time side (the 1 kHz tick): publish() and latest() never block, never allocate and
// do no I/O: publish() hands the sample to a writer thread through a triple buffer and a
// futex wake; the incoming stream is taken in Cyclone's listener thread, filtered by a
// StreamReceiver (duplicates, reordering, foreign sessions) and left in a triple buffer
// that latest() reads. Construction and destruction are not real-time and throw
// std::runtime_error with Cyclone's message on failure.
//
// One sender per stream: the receiver binds to the first sender (its session and its DDS
// writer) and refuses every other one (link.hpp). The master uses only the states of a
// slave that acknowledges it (StateMsg::commander_session == its own session).
//
// DDS Security (docs/security.md): DdsOptions::security_dir names a node folder made by
// `nudge keys` (identity, permissions, governance, CA); the endpoints then authenticate,
// check permissions and encrypt. Without it the endpoints refuse any network but loopback
// unless DdsOptions::insecure is set.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nudge/model/model.hpp"
#include "nudge/net/link.hpp"
#include "nudge/net/messages.hpp"

namespace nudge::net {

struct DdsOptions {
  std::uint32_t domain_id = 0;
  // DDS partition of the link's two streams. Empty: the default partition, the one ROS 2 uses,
  // so ROS 2 tools see /nudge/operator_command and /nudge/slave_state. A name: only nodes in
  // that partition see them (isolation of several pairs on one domain; ROS 2 tools do not).
  std::string partition;
  std::string network_interface;      // "lo", "eth0" or an address; empty: Cyclone's choice
  std::vector<std::string> peers;     // unicast discovery peers; empty: multicast discovery
  std::string ros_namespace;          // joint states go to rt/<ns>/joint_states (default partition)
  int joint_states_decimation = 10;   // rt/joint_states at 1 kHz / N (0: not published)
  // The slave's other ROS 2 topics (default partition; docs/ros2.md): rt/tf (tf2_msgs/TFMessage,
  // runtime::tf_dynamic's list) and rt/nudge/guidance (std_msgs/Float64MultiArray,
  // runtime::kGuidanceFields) at 1 kHz / N (0: neither).
  int tf_decimation = 10;
  // rt/tf_static flange -> tool, and base -> flange on rt/tf; none: base -> tool on rt/tf.
  std::optional<Pose> flange_T_tool;
  // The slave's arm (not owned; must outlive the endpoint): rt/tf is then the forward
  // kinematics of the state's q, the joints rt/joint_states carries with the same stamp
  // (the state's base_T_tool is the controller's, from the q before the slave's step).
  // Its flange_T_tool replaces flange_T_tool. Null: rt/tf from StateMsg::base_T_tool.
  const model::Model* tf_model = nullptr;
  // The arm's URDF text, published once on rt/robot_description (or rt/<ns>/robot_description;
  // std_msgs/String, reliable, transient local, keep last 1); empty: not published.
  std::string robot_description;
  bool writer_thread = true;          // false: publish() writes directly (for comparison)
  // A node folder of `nudge keys` (ca_cert.pem, identity_cert.pem, identity_key.pem,
  // governance.p7s, permissions.p7s): DDS Security on. Empty: off.
  std::string security_dir;
  // Run without DDS Security on a network other than loopback (anyone on it can then
  // command the robot or fake its state).
  bool insecure = false;
  // Throws std::invalid_argument: bad values, a security folder that is incomplete, a
  // CYCLONEDDS_URI that sets what these options also set (the network interface, DDS
  // Security), or a non-loopback network without DDS Security and without `insecure`.
  void validate() const;
  // The Cyclone configuration these options stand for, for dds_create_domain: the
  // CYCLONEDDS_URI of the environment (if set) followed by nudge's own XML (interface,
  // peers, security), so both apply. "" = nothing of nudge's own: Cyclone reads
  // CYCLONEDDS_URI itself (or uses its defaults).
  std::string cyclone_config() const;
  // Whether DDS Security is configured (security_dir, or a <Security> element in CYCLONEDDS_URI).
  bool secured() const;
  // One line for the log: what the configuration combines.
  std::string describe() const;
};

// CYCLONEDDS_URI's text (its inline XML and the files it names), for the checks above;
// "" when unset. Throws std::invalid_argument for a file it names that cannot be read.
std::string environment_cyclone_config_text();

// A share of this process's Cyclone domain `domain_id` with configuration `config`
// (DdsOptions::cyclone_config()): the first share makes the domain, the last one deletes it
// (with the participants left in it). The nudge endpoints and the ros2 master device share
// domains this way, so `nudge master --device ros2` may use one domain id for both. Throws
// std::runtime_error when the domain exists in this process with another configuration.
class DomainShare {
 public:
  DomainShare(std::uint32_t domain_id, const std::string& config);
  ~DomainShare();
  DomainShare(const DomainShare&) = delete;
  DomainShare& operator=(const DomainShare&) = delete;
  std::uint32_t domain_id() const noexcept { return id_; }

 private:
  std::uint32_t id_;
};

// The arm an endpoint's node drives (sim::arm_identity): sent with every sample, and a
// peer's sample naming another arm is refused (counted, never delivered). fingerprint 0: this
// endpoint announces none and checks none (tests); a peer announcing none is not checked.
struct LinkArm {
  std::uint64_t fingerprint = 0;
  std::string name;  // sent truncated to 127 bytes
};

template <class Msg>
struct Received {
  Msg msg;
  Arrival arrival;
};

struct EndpointStatus {
  int matched_readers = 0;  // of our outgoing topic
  int matched_writers = 0;  // of the incoming topic
  StreamStats incoming;
  std::uint64_t invalid = 0;  // incoming samples dropped by invalid_reason() (messages.hpp)
  std::uint64_t published = 0, write_errors = 0;
  // Master: states of a slave that follows another master (commander_session names another
  // session: alarm) or no master yet (0: waiting, no alarm). Never used.
  std::uint64_t not_commander = 0, unacknowledged = 0;
  std::uint64_t other_commander = 0;  // the session such a slave follows
  std::uint32_t alarms = 0;           // LinkAlarm bits of this side now
  std::uint32_t peer_alarms = 0;      // LinkAlarm bits in the bound peer's latest sample
  bool secured = false;               // DDS Security configured
  // Samples of a peer driving another arm (LinkArm), refused; its arm as it names it.
  std::uint64_t arm_mismatch = 0;
  std::uint64_t peer_arm_fingerprint = 0;
  std::string peer_arm_name;
  // Samples of another protocol version (kProtocolVersion), refused; the last such version.
  std::uint64_t version_mismatch = 0;
  std::uint32_t peer_version = 0;
};

class MasterEndpoint {
 public:
  // session: this master's session (its commands carry it): only states of a slave that
  // names it as commander are used. 0: states are used whatever their commander (tests).
  MasterEndpoint(const DdsOptions& options, const LinkParams& link = {}, std::uint64_t session = 0,
                 const LinkArm& arm = {});
  ~MasterEndpoint();
  MasterEndpoint(const MasterEndpoint&) = delete;
  MasterEndpoint& operator=(const MasterEndpoint&) = delete;

  void publish(const CommandMsg& msg) noexcept;
  // True and `out` updated if a state newer than the last call has been accepted.
  bool latest(Received<StateMsg>& out) noexcept;
  EndpointStatus status() const;  // non-real-time
  // Blocks until a slave's endpoints are matched both ways, or the timeout.
  bool wait_for_peer(double timeout_s) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

class SlaveEndpoint {
 public:
  SlaveEndpoint(const DdsOptions& options, const std::vector<std::string>& joint_names,
                const LinkParams& link = {}, const LinkArm& arm = {});
  ~SlaveEndpoint();
  SlaveEndpoint(const SlaveEndpoint&) = delete;
  SlaveEndpoint& operator=(const SlaveEndpoint&) = delete;

  void publish(const StateMsg& msg) noexcept;  // also rt/joint_states every N-th call
  bool latest(Received<CommandMsg>& out) noexcept;
  EndpointStatus status() const;
  bool wait_for_peer(double timeout_s) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// Steady clock in nanoseconds (the clock of all *_ns stamps and arrival times).
std::int64_t steady_now_ns() noexcept;

}  // namespace nudge::net
