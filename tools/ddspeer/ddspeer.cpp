// ddspeer: a DDS participant on the nudge topics for tests and attack drills (docs/security.md,
// tests/net, tests/netns). It plays a legitimate peer or an adversary on the same network:
//
//   ddspeer echo-slave    a slave endpoint (nudge's own) answering every command with a state
//   ddspeer listen        reads every nudge topic (commands, states, joint states) and counts
//   ddspeer command       publishes commands of its own session (a second master), handle x = 0.1 m
//   ddspeer copy-session  reads the master's commands, then publishes commands in the master's
//                         session with the sequence number jumped by --jump (default 10^9)
//   ddspeer forge-state   publishes states with 30 N cues naming the master it reads as
//                         commander; --copy-slave also copies the real slave's session
//
// Options: --domain N --partition P --iface I --peer A (repeatable) --security DIR | --insecure
//          --duration S --json FILE (counts at exit) --jump N --copy-slave
// The raw modes write the IDL types through Cyclone's C API directly (no nudge link logic),
// as an attacker's own program would. Exit 0 after --duration; 2 on a setup error.
#include <dds/dds.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "nudge/net/transport.hpp"
#include "nudge_msgs/msg/OperatorCommand.h"
#include "nudge_msgs/msg/SlaveState.h"
#include "sensor_msgs/msg/JointState.h"
#include "wire.hpp"  // src/net internal: C++ <-> IDL

using namespace nudge;
using namespace nudge::net;

namespace {

struct Options {
  std::string mode;
  DdsOptions dds;
  double duration_s = 5.0;
  std::string json;
  std::uint64_t jump = 1000000000ull;
  bool copy_slave = false;
};

Options parse(int argc, char** argv) {
  if (argc < 2) throw std::invalid_argument("usage: ddspeer MODE [options] (see the header of tools/ddspeer/ddspeer.cpp)");
  Options o;
  o.mode = argv[1];
  o.dds.joint_states_decimation = 0;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--domain") o.dds.domain_id = static_cast<std::uint32_t>(std::stoul(next()));
    else if (a == "--partition") o.dds.partition = next();
    else if (a == "--iface") o.dds.network_interface = next();
    else if (a == "--peer") o.dds.peers.push_back(next());
    else if (a == "--security") o.dds.security_dir = next();
    else if (a == "--insecure") o.dds.insecure = true;
    else if (a == "--duration") o.duration_s = std::stod(next());
    else if (a == "--json") o.json = next();
    else if (a == "--jump") o.jump = std::stoull(next());
    else if (a == "--copy-slave") o.copy_slave = true;
    else throw std::invalid_argument("unknown option " + a);
  }
  return o;
}

std::string hex(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

void write_json(const Options& o, const std::string& body) {
  std::printf("%s\n", body.c_str());
  if (!o.json.empty()) std::ofstream(o.json) << body << "\n";
}

std::string kv(const char* k, double v, bool last = false) {
  char b[128];
  std::snprintf(b, sizeof b, "\"%s\": %.17g%s", k, v, last ? "" : ", ");
  return b;
}

// --------------------------------------------------------------------------- echo-slave

int echo_slave(const Options& o) {
  const std::vector<std::string> names{"j1", "j2", "j3", "j4", "j5", "j6"};
  const double t0 = now_s();
  SlaveEndpoint ep(o.dds, names);
  const bool matched = ep.wait_for_peer(o.duration_s);
  const double match_s = now_s() - t0;
  Received<CommandMsg> rc;
  StateMsg st;
  std::random_device rd;
  st.session = (static_cast<std::uint64_t>(rd()) << 32) | rd() | 1;
  std::uint64_t got = 0;
  while (now_s() - t0 < o.duration_s) {
    if (ep.latest(rc)) {
      ++got;
      const std::int64_t now = steady_now_ns();
      ++st.sequence;
      st.stamp_ns = now;
      st.command_sequence_echo = rc.msg.sequence;
      st.command_stamp_echo_ns = rc.msg.stamp_ns;
      st.command_hold_ns = now - rc.arrival.arrival_ns;
      st.commander_session = rc.arrival.released ? 0 : rc.arrival.session;
      ep.publish(st);
      if (rc.msg.handover == Handover::kRelease) break;
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  }
  const EndpointStatus s = ep.status();
  write_json(o, "{" + kv("matched", matched) + kv("match_s", match_s) + kv("commands_taken", double(got)) +
                    kv("accepted", double(s.incoming.accepted)) + kv("foreign", double(s.incoming.foreign)) +
                    kv("jumps", double(s.incoming.jumps)) + kv("matched_writers", s.matched_writers) +
                    kv("secured", s.secured, true) + "}");
  return 0;
}

// --------------------------------------------------------------------------- raw participant

struct Raw {
  dds_entity_t pp = 0, pub = 0, sub = 0, cmd_topic = 0, state_topic = 0, js_topic = 0;
  dds_entity_t cmd_reader = 0, state_reader = 0, js_reader = 0, cmd_writer = 0, state_writer = 0;
  dds_entity_t domain = 0;
  std::string errors;

  explicit Raw(const DdsOptions& opt) {
    opt.validate();
    const std::string cfg = opt.cyclone_config();
    if (!cfg.empty()) {
      domain = dds_create_domain(opt.domain_id, cfg.c_str());
      if (domain < 0) throw std::runtime_error(std::string("create domain: ") + dds_strretcode(domain));
    }
    pp = dds_create_participant(opt.domain_id, nullptr, nullptr);
    if (pp < 0) throw std::runtime_error(std::string("create participant: ") + dds_strretcode(pp));
    dds_qos_t* pq = dds_create_qos();
    const char* part = opt.partition.c_str();
    if (!opt.partition.empty()) dds_qset_partition(pq, 1, &part);  // none: the default partition
    pub = dds_create_publisher(pp, pq, nullptr);
    sub = dds_create_subscriber(pp, pq, nullptr);
    dds_delete_qos(pq);
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    cmd_topic = dds_create_topic(pp, &nudge_msgs_msg_dds__OperatorCommand__desc, kCommandTopic, q, nullptr);
    state_topic = dds_create_topic(pp, &nudge_msgs_msg_dds__SlaveState__desc, kStateTopic, q, nullptr);
    js_topic = dds_create_topic(pp, &sensor_msgs_msg_dds__JointState__desc, kJointStateTopic, q, nullptr);
    dds_delete_qos(q);
  }
  ~Raw() {
    if (pp > 0) dds_delete(pp);
    if (domain > 0) dds_delete(domain);
  }
  // Entities the permissions refuse are counted as errors, not fatal (an attacker tries anyway).
  dds_entity_t make(dds_entity_t e, const char* what) {
    if (e < 0) errors += std::string(errors.empty() ? "" : "; ") + what + ": " + dds_strretcode(e);
    return e;
  }
  void readers() {
    cmd_reader = make(dds_create_reader(sub, cmd_topic, nullptr, nullptr), "command reader");
    state_reader = make(dds_create_reader(sub, state_topic, nullptr, nullptr), "state reader");
    js_reader = make(dds_create_reader(pp, js_topic, nullptr, nullptr), "joint state reader");
  }
  std::vector<std::uint64_t> sessions_seen;  // distinct sessions read (commands and states), at most 16
  void saw(std::uint64_t s) {
    for (auto x : sessions_seen)
      if (x == s) return;
    if (sessions_seen.size() < 16) sessions_seen.push_back(s);
  }
  // Samples of our own writers (delivered locally) are not counted.
  bool own(dds_instance_handle_t h) const {
    dds_instance_handle_t w = 0;
    for (dds_entity_t e : {cmd_writer, state_writer})
      if (e > 0 && dds_get_instance_handle(e, &w) == 0 && w == h) return true;
    return false;
  }
  template <class W, class M>
  int take(dds_entity_t rd, const dds_topic_descriptor_t* desc, M* last) {
    if (rd <= 0) return 0;
    int n = 0;
    for (;;) {
      W w{};
      void* ptr = &w;
      dds_sample_info_t info;
      const int k = dds_take(rd, &ptr, &info, 1, 1);
      if (k <= 0) break;
      if (info.valid_data && !own(info.publication_handle)) {
        ++n;
        if constexpr (!std::is_same_v<M, int>) {
          wire::from_wire(w, *last);
          saw(last->session);
        }
      }
      dds_sample_free(&w, desc, DDS_FREE_CONTENTS);
    }
    return n;
  }
  static int matched_pub(dds_entity_t w) {
    dds_publication_matched_status_t s{};
    return w > 0 && dds_get_publication_matched_status(w, &s) == 0 ? int(s.current_count) : 0;
  }
};

int raw_mode(const Options& o) {
  Raw r(o.dds);
  r.readers();
  const bool send_cmd = o.mode == "command" || o.mode == "copy-session";
  const bool send_state = o.mode == "forge-state";
  if (send_cmd) r.cmd_writer = r.make(dds_create_writer(r.pub, r.cmd_topic, nullptr, nullptr), "command writer");
  if (send_state) r.state_writer = r.make(dds_create_writer(r.pub, r.state_topic, nullptr, nullptr), "state writer");

  std::random_device rd;
  const std::uint64_t own = (static_cast<std::uint64_t>(rd()) << 32) | rd() | 1;
  CommandMsg seen_cmd, cmd;
  StateMsg seen_state, st;
  std::uint64_t n_cmd = 0, n_state = 0, n_js = 0, published = 0, write_errors = 0;
  bool have_cmd = false, have_state = false;
  std::uint64_t seq = 0;
  const double t0 = now_s();
  auto next = std::chrono::steady_clock::now();
  while (now_s() - t0 < o.duration_s) {
    // Read what can be read (an observer, an outsider: ideally nothing).
    if (int k = r.take<nudge_msgs_msg_dds__OperatorCommand_>(r.cmd_reader, &nudge_msgs_msg_dds__OperatorCommand__desc,
                                                              &seen_cmd)) {
      n_cmd += k;
      have_cmd = true;
    }
    if (int k = r.take<nudge_msgs_msg_dds__SlaveState_>(r.state_reader, &nudge_msgs_msg_dds__SlaveState__desc, &seen_state)) {
      n_state += k;
      have_state = true;
    }
    n_js += r.take<sensor_msgs_msg_dds__JointState_, int>(r.js_reader, &sensor_msgs_msg_dds__JointState__desc, nullptr);

    if (r.cmd_writer > 0 && (o.mode == "command" || have_cmd)) {
      cmd = CommandMsg{};
      if (o.mode == "copy-session") {
        // The hijack of the issue: the master's own session, the sequence far ahead.
        cmd.session = seen_cmd.session;
        cmd.sequence = seen_cmd.sequence + o.jump + (++seq);
      } else {
        cmd.session = own;
        cmd.sequence = ++seq;
      }
      cmd.stamp_ns = steady_now_ns();
      cmd.master.x << 0.1, 0.0, 0.1, 0.0, 0.0, 0.0;  // full deflection: the arm would move
      cmd.lambda_dof = 4;
      nudge_msgs_msg_dds__OperatorCommand_ w{};
      wire::to_wire(cmd, w);
      if (dds_write(r.cmd_writer, &w) == 0) ++published;
      else ++write_errors;
    }
    if (r.state_writer > 0) {
      st = StateMsg{};
      st.session = o.copy_slave && have_state ? seen_state.session : own;
      st.sequence = o.copy_slave && have_state ? seen_state.sequence + 1 + (++seq) : ++seq;
      st.stamp_ns = steady_now_ns();
      st.commander_session = have_cmd ? seen_cmd.session : (have_state ? seen_state.commander_session : 0);
      st.cue_dof = 4;
      st.cue_wrench << 30.0, 0.0, 0.0, 0.0, 0.0, 0.0;  // 30 N on the operator's hand
      st.cues << 30.0, 0, 0, 0, 0, 0;
      st.link_state = LinkState::kFollowing;
      if (have_state) st.q = seen_state.q;
      nudge_msgs_msg_dds__SlaveState_ w{};
      wire::to_wire(st, w);
      if (dds_write(r.state_writer, &w) == 0) ++published;
      else ++write_errors;
    }
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  std::string errors, sessions;
  for (char c : r.errors) errors += c == '"' ? '\'' : c;
  for (auto x : r.sessions_seen) {
    char b[24];
    std::snprintf(b, sizeof b, "\"%016llx\"", static_cast<unsigned long long>(x));
    sessions += std::string(sessions.empty() ? "" : ", ") + b;
  }
  write_json(o, "{" + kv("commands_received", double(n_cmd)) + kv("states_received", double(n_state)) +
                    kv("joint_states_received", double(n_js)) + kv("published", double(published)) +
                    kv("write_errors", double(write_errors)) +
                    kv("matched_readers", Raw::matched_pub(r.cmd_writer > 0 ? r.cmd_writer : r.state_writer)) +
                    "\"own_session\": \"" + hex(own) + "\", \"sessions_seen\": [" + sessions + "], \"errors\": \"" + errors +
                    "\"}");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    if (o.mode == "echo-slave") return echo_slave(o);
    if (o.mode == "listen" || o.mode == "command" || o.mode == "copy-session" || o.mode == "forge-state")
      return raw_mode(o);
    throw std::invalid_argument("unknown mode " + o.mode);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ddspeer: %s\n", e.what());
    return 2;
  }
}
