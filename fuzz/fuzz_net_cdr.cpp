// Raw bytes as a DDS sample's payload arrives on the wire (4-byte encapsulation header +
// CDR body) through Cyclone DDS's own deserializer for the idlc-generated types — the
// sertype Cyclone made for the topic, its serdata_from_ser_iov (which validates the CDR
// against the type's ops: sequence and string lengths, bounds, booleans) and
// serdata_to_sample — then through the endpoint's conversion (wire::from_wire), the
// content check (invalid_reason) and the link gate (StreamReceiver, CommandGate / CueFader),
// in the order the DDS listener runs them (src/net/dds_endpoints.cpp).
//
// Input: byte 0 picks the type (0 OperatorCommand_, 1 SlaveState_, 2 sensor_msgs JointState_,
// which has sequences of strings and doubles); the rest is the serialized sample.
// Invariants: a malformed buffer is rejected by Cyclone (no crash, no leak); whatever passes
// invalid_reason is finite and in range; the gate only follows accepted samples.
//
// NUDGE_FUZZ_NET_CDR_SEEDS=<dir>: write valid serialized samples there (the seed corpus).
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "fuzz_common.hpp"
#include "nudge/net/link.hpp"
#include "nudge/net/messages.hpp"
#include "sensor_msgs/msg/JointState.h"
#include "wire.hpp"

namespace {

using namespace nudge;

struct Stream {
  const dds_topic_descriptor_t* desc = nullptr;
  const ddsi_sertype* type = nullptr;
};

// Cyclone keeps the sertype of a topic internal; a sample written and taken as serdata
// (dds_takecdr) in the same participant carries a pointer to it. The participant lives for
// the whole process, so the sertype stays valid.
const ddsi_sertype* sertype_of(dds_entity_t pp, const dds_topic_descriptor_t* desc, const char* name,
                               const void* sample) {
  const dds_entity_t topic = dds_create_topic(pp, desc, name, nullptr, nullptr);
  if (topic < 0) throw std::runtime_error(std::string("fuzz_net_cdr: topic: ") + dds_strretcode(topic));
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t reader = dds_create_reader(pp, topic, q, nullptr);
  const dds_entity_t writer = dds_create_writer(pp, topic, q, nullptr);
  dds_delete_qos(q);
  if (reader < 0 || writer < 0) throw std::runtime_error("fuzz_net_cdr: reader/writer");
  for (int attempt = 0; attempt < 200; ++attempt) {
    if (dds_write(writer, sample) < 0) throw std::runtime_error("fuzz_net_cdr: write");
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t info;
    if (dds_takecdr(reader, &sd, 1, &info, 0) == 1 && sd != nullptr) {
      const ddsi_sertype* t = sd->type;
      ddsi_serdata_unref(sd);
      return t;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  throw std::runtime_error("fuzz_net_cdr: no local delivery");
}

std::vector<std::uint8_t> serialize(const ddsi_sertype* t, const void* sample) {
  ddsi_serdata* sd = ddsi_serdata_from_sample(t, SDK_DATA, sample);
  std::vector<std::uint8_t> buf(ddsi_serdata_size(sd));
  ddsi_serdata_to_ser(sd, 0, buf.size(), buf.data());
  ddsi_serdata_unref(sd);
  return buf;
}

struct Types {
  dds_entity_t participant = 0;
  Stream s[3];
  nudge_msgs_msg_dds__OperatorCommand_ cmd{};
  nudge_msgs_msg_dds__SlaveState_ state{};
  sensor_msgs_msg_dds__JointState_ js{};
  char names[6][4] = {"j1", "j2", "j3", "j4", "j5", "j6"};
  char* name_ptrs[6];
  double pos[6] = {0.1, -1.5, 3.4, 0.0, 1.0, 0.2}, vel[6] = {0, 0, 0, 0, 0, 0};

  Types() {
    // Loopback only, no multicast, no peers, no discovery traffic: nothing leaves the
    // process, and Cyclone's receive thread has nothing to do while the fuzzer runs, so an
    // input's outcome does not depend on what another thread does at the time (libFuzzer
    // needs a deterministic target; CI once saw a heap-state failure it could not replay).
    const char* cfg =
        "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
        "<AllowMulticast>false</AllowMulticast></General>"
        "<Discovery><ParticipantIndex>none</ParticipantIndex><Peers/><SPDPInterval>1hr</SPDPInterval></Discovery>"
        "</Domain></CycloneDDS>";
    const dds_entity_t dom = dds_create_domain(201, cfg);
    if (dom < 0) throw std::runtime_error(std::string("fuzz_net_cdr: domain: ") + dds_strretcode(dom));
    participant = dds_create_participant(201, nullptr, nullptr);
    if (participant < 0) throw std::runtime_error("fuzz_net_cdr: participant");

    net::CommandMsg c;
    c.session = 7;
    c.sequence = 42;
    c.stamp_ns = 123456789;
    c.master.x << 0.01, -0.02, 0.03, 0.1, -0.1, 0.2;
    c.master.xd << 0.1, 0, 0, 0, 0, 0.5;
    c.lambda_dof = 2;
    c.energy_in_J.setConstant(0.25);
    net::wire::to_wire(c, cmd);
    net::StateMsg st;
    st.session = 9;
    st.sequence = 1000;
    st.q << 0.1, -1.5, 3.4, 0.0, 1.0, 0.2, 0.0;
    st.cue_dof = 2;
    st.cues << 1.5, -0.5, 0, 0, 0, 0;
    st.cue_wrench << 1.5, 0, -0.5, 0, 0, 0;
    st.cost = 0.3;
    st.base_T_object.translation() << 0.5, 0.1, 0.2;
    net::wire::to_wire(st, state);
    js.header.frame_id = net::wire::kEmptyFrame;
    for (int i = 0; i < 6; ++i) name_ptrs[i] = names[i];
    js.name = {6, 6, name_ptrs, false};
    js.position = {6, 6, pos, false};
    js.velocity = {6, 6, vel, false};
    js.effort = {0, 0, nullptr, false};

    s[0] = {&nudge_msgs_msg_dds__OperatorCommand__desc,
            sertype_of(participant, &nudge_msgs_msg_dds__OperatorCommand__desc, "rt/fuzz/operator_command", &cmd)};
    s[1] = {&nudge_msgs_msg_dds__SlaveState__desc,
            sertype_of(participant, &nudge_msgs_msg_dds__SlaveState__desc, "rt/fuzz/slave_state", &state)};
    s[2] = {&sensor_msgs_msg_dds__JointState__desc,
            sertype_of(participant, &sensor_msgs_msg_dds__JointState__desc, "rt/fuzz/joint_states", &js)};
    if (const char* dir = std::getenv("NUDGE_FUZZ_NET_CDR_SEEDS")) write_seeds(dir);
  }

  void write_seeds(const std::string& dir) const {
    const void* samples[3] = {&cmd, &state, &js};
    const char* names_[3] = {"command", "state", "joint_states"};
    for (int i = 0; i < 3; ++i) {
      std::vector<std::uint8_t> b = serialize(s[i].type, samples[i]);
      b.insert(b.begin(), static_cast<std::uint8_t>(i));
      std::ofstream(dir + "/" + names_[i] + ".bin", std::ios::binary)
          .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    }
  }
};

Types& types() {
  static Types t;
  return t;
}

// XCDR2 encapsulations (identifiers 0x0006-0x000b: CDR2, D_CDR2, PL_CDR2, BE and LE) meet a
// bug of Cyclone 0.10.2's CDR normalizer that nudge cannot fix: for a 64-bit field under XCDR2
// (4-byte alignment) it checks that 4 bytes remain but reads, byte-swaps and writes 8, so a
// sample that ends inside such a field can be read and written past the end of its heap
// block (valgrind: "Invalid write of size 8" in dds_stream_normalize). Fixed upstream in commit
// fca8f6f (Feb 2023, "Fix in cdrstream check_align for XCDR2", Cyclone 0.11/11.0), never in
// 0.10.x; Debian 12 ships 0.10.2. The normalizer runs in Cyclone's receive thread before any
// code of nudge sees the sample, so the exposure and its mitigation (DDS Security: only
// permitted peers match) are in docs/security.md, "Known issue: Cyclone 0.10.2 and
// XCDR2". This target fuzzes what nudge accepts (XCDR1) and what it decides.
bool is_xcdr2(const std::uint8_t* data, std::size_t size) {
  return size >= 2 && data[0] == 0x00 && data[1] >= 0x06 && data[1] <= 0x0b;
}

// The sample after Cyclone's deserialization, as the endpoint's listener gets it.
template <class Wire>
bool deserialize(const Stream& s, const std::uint8_t* data, std::size_t size, Wire& out) {
  if (is_xcdr2(data, size)) return false;
  ddsrt_iovec_t iov;
  iov.iov_base = const_cast<std::uint8_t*>(data);
  iov.iov_len = static_cast<ddsrt_iov_len_t>(size);
  // NULL when Cyclone's CDR validation rejects the bytes; to_sample then says so.
  ddsi_serdata* sd = size >= 4 ? ddsi_serdata_from_ser_iov(s.type, SDK_DATA, 1, &iov, size) : nullptr;
  const char* why = net::wire::to_sample(sd, s.desc, &out, sizeof out);
  if (sd != nullptr) ddsi_serdata_unref(sd);
  NUDGE_FUZZ_CHECK(why == nullptr || *why != '\0', "a rejection needs a reason");
  return why == nullptr;
}

void check_command(const net::CommandMsg& m) {
  NUDGE_FUZZ_CHECK(m.master.x.allFinite() && m.master.xd.allFinite() && m.lambda.allFinite(),
                   "a non-finite command passed the check");
  NUDGE_FUZZ_CHECK(m.lambda_dof >= 0 && m.lambda_dof <= 6, "lambda_dof out of range");
  NUDGE_FUZZ_CHECK((m.energy_in_J.array() >= 0.0).all(), "negative energy passed the check");
}

void check_state(const net::StateMsg& m) {
  NUDGE_FUZZ_CHECK(m.q.allFinite() && m.qd.allFinite() && m.cues.allFinite() && m.cue_wrench.allFinite(),
                   "a non-finite state passed the check");
  NUDGE_FUZZ_CHECK(m.base_T_tool.matrix().allFinite() && m.base_T_object.matrix().allFinite(), "pose not finite");
  // Poses are rebuilt from a normalised quaternion: a rotation, whatever the wire held.
  const Mat3 r = m.base_T_object.linear();
  NUDGE_FUZZ_CHECK((r * r.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-9, "pose is not a rotation");
  NUDGE_FUZZ_CHECK(m.cue_dof >= 0 && m.cue_dof <= 6, "cue_dof out of range");
}

}  // namespace

int nudge_fuzz_net_cdr(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  Types& t = types();
  const int which = data[0] % 3;
  const std::uint8_t* body = data + 1;
  const std::size_t n = size - 1;
  const std::int64_t now = 1'000'000'000;
  if (which == 0) {
    nudge_msgs_msg_dds__OperatorCommand_ w;
    if (!deserialize(t.s[0], body, n, w)) return 0;
    net::CommandMsg m;
    net::wire::from_wire(w, m);
    dds_sample_free(&w, t.s[0].desc, DDS_FREE_CONTENTS);
    if (net::invalid_reason(m) != nullptr) return 0;
    check_command(m);
    net::StreamReceiver rx;
    net::CommandGate gate;
    net::Arrival a;
    const net::SampleVerdict v = rx.on_sample(m.session, m.sequence, now, a);
    NUDGE_FUZZ_CHECK(net::accepted(v), "the first sample of a session must be accepted");
    NUDGE_FUZZ_CHECK(!gate.update(true, a, now), "followed after a single sample");
    // The same sample again is a duplicate; the stream goes stale after the limit.
    NUDGE_FUZZ_CHECK(rx.on_sample(m.session, m.sequence, now + 1000, a) == net::SampleVerdict::kDuplicate,
                     "duplicate accepted");
  } else if (which == 1) {
    nudge_msgs_msg_dds__SlaveState_ w;
    if (!deserialize(t.s[1], body, n, w)) return 0;
    net::StateMsg m;
    net::wire::from_wire(w, m);
    dds_sample_free(&w, t.s[1].desc, DDS_FREE_CONTENTS);
    if (net::invalid_reason(m) != nullptr) return 0;
    check_state(m);
    net::StreamReceiver rx;
    net::CueFader fader;
    net::Arrival a;
    NUDGE_FUZZ_CHECK(net::accepted(rx.on_sample(m.session, m.sequence, now, a)), "first state not accepted");
    const double g = fader.update(true, a, now);
    NUDGE_FUZZ_CHECK(g >= 0.0 && g <= 1.0, "cue gain out of [0, 1]");
  } else {
    sensor_msgs_msg_dds__JointState_ w;
    if (!deserialize(t.s[2], body, n, w)) return 0;
    // What a ROS 2 tool would read: sequence lengths within their buffers, strings terminated.
    NUDGE_FUZZ_CHECK(w.name._length <= w.name._maximum || w.name._buffer == nullptr, "name sequence length");
    for (std::uint32_t i = 0; i < w.name._length; ++i)
      NUDGE_FUZZ_CHECK(w.name._buffer[i] != nullptr && std::strlen(w.name._buffer[i]) < n, "name string");
    double sum = 0.0;
    for (std::uint32_t i = 0; i < w.position._length; ++i) sum += w.position._buffer[i];
    (void)sum;
    dds_sample_free(&w, t.s[2].desc, DDS_FREE_CONTENTS);
  }
  return 0;
}

NUDGE_FUZZ_ENTRY(net_cdr)
