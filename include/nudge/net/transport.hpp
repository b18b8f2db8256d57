#pragma once
// DDS (Cyclone DDS) endpoints of the two processes. Each owns one domain participant, the
// writer of its outgoing 1 kHz stream and the reader of the incoming one, both best effort,
// keep last 1, volatile. The domain id and the partition select the master-slave pair.
//
// Real-time side (the 1 kHz tick): publish() and latest() never block, never allocate and
// do no I/O: publish() hands the sample to a writer thread through a triple buffer and a
// futex wake; the incoming stream is taken in Cyclone's listener thread, filtered by a
// StreamReceiver (duplicates, reordering, foreign sessions) and left in a triple buffer
// that latest() reads. Construction and destruction are not real-time and throw
// std::runtime_error with Cyclone's message on failure.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "nudge/net/link.hpp"
#include "nudge/net/messages.hpp"

namespace nudge::net {

struct DdsOptions {
  std::uint32_t domain_id = 0;
  std::string partition = "nudge";    // DDS partition of the nudge topics
  std::string network_interface;      // "lo", "eth0" or an address; empty: Cyclone's choice
  std::vector<std::string> peers;     // unicast discovery peers; empty: multicast discovery
  std::string ros_namespace;          // joint states go to rt/<ns>/joint_states (default partition)
  int joint_states_decimation = 10;   // rt/joint_states at 1 kHz / N (0: not published)
  bool writer_thread = true;          // false: publish() writes directly (for comparison)
  void validate() const;              // throws std::invalid_argument
  // The Cyclone XML configuration these options stand for ("" = Cyclone's defaults).
  std::string cyclone_config() const;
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
};

class MasterEndpoint {
 public:
  MasterEndpoint(const DdsOptions& options, const LinkParams& link = {});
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
                const LinkParams& link = {});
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
