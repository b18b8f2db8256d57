// The DDS endpoints over loopback: field round trip, ROS 2 wire names (as any DDS tool sees
// them through the built-in discovery topics), partition isolation.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_serdata_default.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "nudge/net/transport.hpp"
#include "wire.hpp"  // src/net internal

using namespace nudge;
using namespace nudge::net;

namespace {

DdsOptions loopback(const std::string& partition) {
  DdsOptions o;
  // A domain of our own per test process, so parallel ctest runs cannot cross-talk.
  o.domain_id = 100 + static_cast<std::uint32_t>(getpid() % 100);
  o.partition = partition + "_" + std::to_string(getpid());
  o.network_interface = "lo";
  o.peers = {"127.0.0.1"};
  o.joint_states_decimation = 1;
  return o;
}

const std::vector<std::string> kNames{"joint1", "joint2", "joint3", "joint4", "joint5", "joint6"};

template <class Pred>
bool eventually(Pred p, double timeout_s = 5.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (p()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

}  // namespace

TEST(DdsOptions, ConfigurationAndValidation) {
  DdsOptions o;
  EXPECT_EQ(o.cyclone_config(), "");
  o.network_interface = "10.200.0.1";
  o.peers = {"10.200.0.2"};
  const std::string x = o.cyclone_config();
  EXPECT_NE(x.find("<NetworkInterface address=\"10.200.0.1\"/>"), std::string::npos) << x;
  EXPECT_NE(x.find("<Peer address=\"10.200.0.2\"/>"), std::string::npos) << x;
  EXPECT_NE(x.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos) << x;
  o.network_interface = "veth0";
  EXPECT_NE(o.cyclone_config().find("name=\"veth0\""), std::string::npos);
  DdsOptions bad;
  bad.domain_id = 300;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = {};
  bad.partition = "a*";
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = {};
  bad.ros_namespace = "bad ns";
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  // The default: the link in the default partition (ROS 2's), said so in the log line.
  DdsOptions def;
  EXPECT_EQ(def.partition, "");
  def.network_interface = "lo";
  EXPECT_NO_THROW(def.validate());
  EXPECT_NE(def.describe().find("default partition"), std::string::npos) << def.describe();
  def.partition = "cell3";
  EXPECT_NE(def.describe().find("partition 'cell3'"), std::string::npos) << def.describe();
}

TEST(DdsEndpoints, CommandsAndStatesRoundTripOverLoopback) {
  const DdsOptions o = loopback("roundtrip");
  MasterEndpoint master(o);
  SlaveEndpoint slave(o, kNames);
  ASSERT_TRUE(master.wait_for_peer(10.0));
  ASSERT_TRUE(slave.wait_for_peer(10.0));

  CommandMsg c;
  c.session = 0xABCDEF;
  c.master.x << 0.01, -0.02, 0.03, 0.1, -0.2, 0.3;
  c.master.xd << 1, 2, 3, 4, 5, 6;
  c.master.clutch = true;
  c.close_gripper = true;
  c.lambda_dof = 4;
  c.lambda << 0.5, 0.6, 0.7, 0.8, 0, 0;
  c.energy_in_J << 1e-3, 2e-3, 0, 0, 0, 4e-3;
  Received<CommandMsg> rc;
  std::uint64_t seq = 0;
  ASSERT_TRUE(eventually([&] {
    c.sequence = ++seq;
    c.stamp_ns = steady_now_ns();
    master.publish(c);
    return slave.latest(rc);
  }));
  EXPECT_EQ(rc.msg.session, c.session);
  EXPECT_LE(rc.msg.sequence, seq);
  EXPECT_TRUE(rc.msg.master.x.isApprox(c.master.x));
  EXPECT_TRUE(rc.msg.master.xd.isApprox(c.master.xd));
  EXPECT_TRUE(rc.msg.master.clutch);
  EXPECT_TRUE(rc.msg.close_gripper);
  EXPECT_EQ(rc.msg.lambda_dof, 4);
  EXPECT_TRUE(rc.msg.energy_in_J.isApprox(c.energy_in_J));
  EXPECT_EQ(rc.arrival.session, c.session);

  StateMsg s;
  s.session = 77;
  s.q << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.0;
  s.base_T_tool = Pose(Eigen::AngleAxisd(0.3, Vec3::UnitY()));
  s.base_T_tool.translation() = Vec3(0.4, 0.1, 0.5);
  s.cue_dof = 4;
  s.cues << 1, -2, 3, -4, 0, 0;
  s.operator_basis.setRandom();
  s.link_state = LinkState::kFollowing;
  s.command_stamp_echo_ns = rc.msg.stamp_ns;
  Received<StateMsg> rs;
  std::uint64_t sseq = 0;
  ASSERT_TRUE(eventually([&] {
    s.sequence = ++sseq;
    slave.publish(s);
    return master.latest(rs);
  }));
  EXPECT_TRUE(rs.msg.q.isApprox(s.q));
  EXPECT_TRUE(rs.msg.base_T_tool.isApprox(s.base_T_tool, 1e-12));
  EXPECT_TRUE(rs.msg.cues.isApprox(s.cues));
  EXPECT_TRUE(rs.msg.operator_basis.isApprox(s.operator_basis));
  EXPECT_EQ(rs.msg.link_state, LinkState::kFollowing);
  EXPECT_EQ(master.status().incoming.duplicates, 0u);
}

TEST(DdsEndpoints, WireNamesFollowRos2Conventions) {
  const DdsOptions o = loopback("names");
  MasterEndpoint master(o);
  SlaveEndpoint slave(o, kNames);
  ASSERT_TRUE(master.wait_for_peer(10.0));
  // What a ROS 2 tool or ddsls sees: the discovered writers' topic and type names.
  const dds_entity_t pp = dds_create_participant(o.domain_id, nullptr, nullptr);
  ASSERT_GT(pp, 0);
  const dds_entity_t rd = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  ASSERT_GT(rd, 0);
  std::set<std::string> seen;
  eventually([&] {
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const int n = dds_take(rd, samples, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      seen.insert(std::string(ep->topic_name) + " " + ep->type_name);
    }
    if (n > 0) dds_return_loan(rd, samples, n);
    return seen.size() >= 3;
  });
  dds_delete(pp);
  EXPECT_TRUE(seen.count("rt/nudge/operator_command nudge_msgs::msg::dds_::OperatorCommand_"));
  EXPECT_TRUE(seen.count("rt/nudge/slave_state nudge_msgs::msg::dds_::SlaveState_"));
  EXPECT_TRUE(seen.count("rt/joint_states sensor_msgs::msg::dds_::JointState_"));
}

// Without --partition the link is in the default partition, where ROS 2 nodes are: a plain
// participant that sets no partition (as rmw_cyclonedds does) reads the slave's states; one
// in a named partition does not.
TEST(DdsEndpoints, ByDefaultTheLinkIsInTheDefaultPartitionWhereRos2Reads) {
  DdsOptions o = loopback("unused");
  o.partition.clear();
  o.domain_id = 200 + static_cast<std::uint32_t>(getpid() % 30);  // no other test's default-partition pair
  MasterEndpoint master(o);
  SlaveEndpoint slave(o, kNames);
  ASSERT_TRUE(master.wait_for_peer(10.0));
  const dds_entity_t pp = dds_create_participant(o.domain_id, nullptr, nullptr);
  ASSERT_GT(pp, 0);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  const dds_entity_t topic = dds_create_topic(pp, &nudge_msgs_msg_dds__SlaveState__desc, kStateTopic, q, nullptr);
  ASSERT_GT(topic, 0);
  const dds_entity_t ros_like = dds_create_reader(pp, topic, q, nullptr);
  dds_qos_t* pq = dds_create_qos();
  const char* part = "elsewhere";
  dds_qset_partition(pq, 1, &part);
  const dds_entity_t sub = dds_create_subscriber(pp, pq, nullptr);
  const dds_entity_t isolated = dds_create_reader(sub, topic, q, nullptr);
  dds_delete_qos(pq);
  dds_delete_qos(q);
  ASSERT_GT(ros_like, 0);
  ASSERT_GT(isolated, 0);
  int got = 0, got_isolated = 0;
  StateMsg st;
  st.session = 77;
  const bool seen = eventually([&] {
    ++st.sequence;
    slave.publish(st);
    void* samples[8] = {};
    dds_sample_info_t infos[8];
    int n = dds_take(ros_like, samples, infos, 8, 8);
    for (int i = 0; i < n; ++i)
      if (infos[i].valid_data && static_cast<const nudge_msgs_msg_dds__SlaveState_*>(samples[i])->session == 77) ++got;
    if (n > 0) dds_return_loan(ros_like, samples, n);
    n = dds_take(isolated, samples, infos, 8, 8);
    for (int i = 0; i < n; ++i) got_isolated += infos[i].valid_data ? 1 : 0;
    if (n > 0) dds_return_loan(isolated, samples, n);
    return got >= 20;
  }, 10.0);
  dds_delete(pp);
  EXPECT_TRUE(seen) << got << " states read in the default partition";
  EXPECT_EQ(got_isolated, 0) << "a reader in a named partition must not see the default partition's link";
}

TEST(DdsEndpoints, PartitionsSeparatePairs) {
  DdsOptions a = loopback("pair_a"), b = loopback("pair_b");
  MasterEndpoint master(a);
  SlaveEndpoint other(b, kNames);
  SlaveEndpoint mine(a, kNames);
  ASSERT_TRUE(mine.wait_for_peer(10.0));
  CommandMsg c;
  c.session = 5;
  Received<CommandMsg> r;
  bool got_mine = false;
  for (int i = 1; i <= 300; ++i) {
    c.sequence = i;
    master.publish(c);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    got_mine = mine.latest(r) || got_mine;
  }
  EXPECT_TRUE(got_mine);
  EXPECT_FALSE(other.latest(r)) << "a slave in another partition must not see these commands";
  EXPECT_EQ(other.status().matched_writers, 0);
}

// A sample that claims XCDR2 (CDR2_LE) is valid XCDR2 but shorter than the XCDR1 layout the
// type is read with: Cyclone 0.10.2 would read past its end in dds_take. The endpoint takes
// serialized samples and refuses that encapsulation (wire::to_sample), counts it as invalid,
// and keeps working for the next, ordinary sample.
namespace {
// A bare DDS writer (and a reader) of the command topic in the partition of `o`, for samples
// the endpoints would never write.
struct RawCommandTopic {
  explicit RawCommandTopic(const DdsOptions& o) {
    pp = dds_create_participant(o.domain_id, nullptr, nullptr);
    dds_qos_t* pq = dds_create_qos();
    const char* part = o.partition.c_str();
    dds_qset_partition(pq, 1, &part);
    const dds_entity_t pub = dds_create_publisher(pp, pq, nullptr);
    const dds_entity_t sub = dds_create_subscriber(pp, pq, nullptr);
    dds_delete_qos(pq);
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    const dds_entity_t topic = dds_create_topic(pp, &nudge_msgs_msg_dds__OperatorCommand__desc, kCommandTopic, q, nullptr);
    writer = dds_create_writer(pub, topic, q, nullptr);
    probe = dds_create_reader(sub, topic, q, nullptr);  // to get the topic's sertype
    dds_delete_qos(q);
  }
  ~RawCommandTopic() {
    if (pp > 0) dds_delete(pp);
  }
  RawCommandTopic(const RawCommandTopic&) = delete;
  RawCommandTopic& operator=(const RawCommandTopic&) = delete;
  dds_entity_t pp = 0, writer = 0, probe = 0;
};
}  // namespace

TEST(DdsEndpoints, RefusesSamplesWithAnXcdr2EncapsulationAndCountsThem) {
  const DdsOptions o = loopback("xcdr2");
  SlaveEndpoint slave(o, kNames);
  const RawCommandTopic raw(o);
  ASSERT_GT(raw.pp, 0);
  const dds_entity_t writer = raw.writer, probe = raw.probe;
  ASSERT_GT(writer, 0);
  ASSERT_GT(probe, 0);
  ASSERT_TRUE(eventually([&] { return slave.status().matched_writers > 0; }));

  CommandMsg c;
  c.session = 3;
  c.sequence = 1;
  c.master.x[0] = 0.02;
  nudge_msgs_msg_dds__OperatorCommand_ w{};
  wire::to_wire(c, w);
  const ddsi_sertype* type = nullptr;
  ASSERT_TRUE(eventually([&] {
    if (dds_write(writer, &w) < 0) return false;
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t info;
    if (dds_takecdr(probe, &sd, 1, &info, 0) != 1) return false;
    type = sd->type;
    ddsi_serdata_unref(sd);
    return true;
  }));
  Received<CommandMsg> r;
  ASSERT_TRUE(eventually([&] { return slave.latest(r); })) << "the ordinary sample arrives";
  const std::uint64_t invalid_before = slave.status().invalid;

  // The same command serialized as XCDR2, behind a CDR2_LE header.
  c.sequence = 2;
  wire::to_wire(c, w);
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 2);
  ASSERT_TRUE(dds_stream_write_sample(&os, &w, reinterpret_cast<const ddsi_sertype_default*>(type)));
  std::vector<unsigned char> bytes = {0x00, 0x07, 0x00, 0x00};
  bytes.insert(bytes.end(), os.m_buffer, os.m_buffer + os.m_index);
  dds_ostream_fini(&os);
  ddsrt_iovec_t iov;
  iov.iov_base = bytes.data();
  iov.iov_len = static_cast<ddsrt_iov_len_t>(bytes.size());
  ddsi_serdata* xcdr2 = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, bytes.size());
  ASSERT_NE(xcdr2, nullptr) << "Cyclone accepts it as valid XCDR2";
  ASSERT_EQ(dds_writecdr(writer, xcdr2), DDS_RETCODE_OK);  // consumes the reference
  EXPECT_TRUE(eventually([&] { return slave.status().invalid > invalid_before; })) << "refused and counted";
  EXPECT_FALSE(slave.latest(r)) << "never delivered";

  c.sequence = 3;
  wire::to_wire(c, w);
  ASSERT_EQ(dds_write(writer, &w), DDS_RETCODE_OK);
  ASSERT_TRUE(eventually([&] { return slave.latest(r); }));
  EXPECT_EQ(r.msg.sequence, 3u);
}

// ---------------------------------------------------------------------------- one commander

namespace {
// Publishes commands of `session` until the slave has taken one (or the timeout).
bool feed(MasterEndpoint& m, CommandMsg& c, SlaveEndpoint& s, Received<CommandMsg>& r, int max_ms = 5000) {
  for (int i = 0; i < max_ms; ++i) {
    ++c.sequence;
    c.stamp_ns = steady_now_ns();
    m.publish(c);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (s.latest(r)) return true;
  }
  return false;
}
}  // namespace

// Issue 17: two masters on one domain and partition; the slave switched between them at every
// stall. Now it follows the first, refuses the second (counted, an alarm in its states) and
// keeps refusing it after the first goes quiet; the second master sees a slave that names
// another commander.
TEST(DdsEndpoints, ASlaveFollowsOneMasterAndRefusesASecond) {
  const DdsOptions o = loopback("two_masters");
  SlaveEndpoint slave(o, kNames);
  MasterEndpoint a(o, LinkParams{}, 0xA), b(o, LinkParams{}, 0xB);
  ASSERT_TRUE(slave.wait_for_peer(10.0));
  // Every reader matched before the counting starts (discovery is slow on a loaded machine).
  ASSERT_TRUE(eventually(
      [&] {
        return slave.status().matched_writers == 2 && a.status().matched_writers == 1 &&
               b.status().matched_writers == 1;
      },
      10.0));
  CommandMsg ca, cb;
  ca.session = 0xA;
  cb.session = 0xB;
  Received<CommandMsg> r;
  ASSERT_TRUE(feed(a, ca, slave, r));
  EXPECT_EQ(r.msg.session, 0xAu);
  StateMsg st;
  st.session = 0x51;
  Received<StateMsg> rs;
  std::uint64_t got_b = 0;
  for (int i = 0; i < 400; ++i) {
    ++cb.sequence;
    b.publish(cb);
    if (i % 2 == 0) {  // A keeps commanding, at half rate
      ++ca.sequence;
      a.publish(ca);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    while (slave.latest(r)) got_b += r.msg.session == 0xB;
    st.sequence = static_cast<std::uint64_t>(i + 1);
    st.commander_session = 0xA;  // what SlaveNode puts in: the bound master
    slave.publish(st);
  }
  EXPECT_EQ(got_b, 0u) << "a command of the second master reached the slave";
  const EndpointStatus s = slave.status();
  EXPECT_GT(s.incoming.foreign, 100u);
  EXPECT_EQ(s.incoming.foreign_session, 0xBu);
  EXPECT_EQ(s.incoming.sessions, 1u);
  EXPECT_TRUE(s.alarms & kAlarmForeignSender);
  // The second master: every state names A as commander, so B uses none of them and alarms.
  EXPECT_FALSE(b.latest(rs));
  EXPECT_GT(b.status().not_commander, 100u);
  EXPECT_EQ(b.status().other_commander, 0xAu);
  EXPECT_TRUE(b.status().alarms & kAlarmNotCommander);
  // A uses them, and sees the slave's alarm (states carry the slave's alarm bits).
  ASSERT_TRUE(eventually([&] { return a.latest(rs); }));
  EXPECT_TRUE(eventually([&] { return (a.status().peer_alarms & kAlarmForeignSender) != 0; }));
  // A goes quiet (a crash): B still cannot take the slave without asking.
  for (int i = 0; i < 100; ++i) {
    ++cb.sequence;
    b.publish(cb);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_FALSE(slave.latest(r) && r.msg.session == 0xB);
}

// The hijack of issue 17 over DDS: a peer copies the master's session and sends with the
// sequence number jumped by 10^9. Through its own writer: foreign. Through the master's
// writer (a sender that skipped numbers by mistake): a jump. The real master continues.
TEST(DdsEndpoints, ACopiedSessionOrASequenceJumpIsRefusedAndTheMasterContinues) {
  const DdsOptions o = loopback("hijack");
  SlaveEndpoint slave(o, kNames);
  MasterEndpoint master(o), rogue(o);
  ASSERT_TRUE(slave.wait_for_peer(10.0));
  ASSERT_TRUE(eventually([&] { return slave.status().matched_writers == 2; }));
  CommandMsg c;
  c.session = 0xC0FFEE;
  Received<CommandMsg> r;
  ASSERT_TRUE(feed(master, c, slave, r));
  CommandMsg evil = c;
  evil.master.x[0] = 0.1;
  // At least 200 rounds, and on until more than 100 copies were refused (bounded): on a loaded
  // machine the slave's reader keeps only the newest samples between two reads.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  for (int i = 0; i < 200 || (slave.status().incoming.foreign <= 100u && std::chrono::steady_clock::now() < give_up);
       ++i) {
    evil.sequence = c.sequence + 1000000000ull + static_cast<std::uint64_t>(i);
    rogue.publish(evil);
    if (i >= 100 && i < 105) {  // several, as best effort may lose one
      CommandMsg jumped = c;
      jumped.sequence = c.sequence + 1000000000ull + static_cast<std::uint64_t>(i);
      master.publish(jumped);
    } else {
      ++c.sequence;
      master.publish(c);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    while (slave.latest(r)) ASSERT_EQ(r.msg.master.x[0], 0.0) << "a hijacked command was accepted";
  }
  const EndpointStatus s = slave.status();
  EXPECT_GT(s.incoming.foreign, 100u) << "the copied session through another writer";
  EXPECT_GE(s.incoming.jumps, 1u) << "the jumps through the master's own writer";
  ++c.sequence;
  EXPECT_TRUE(feed(master, c, slave, r)) << "the real master is not locked out";
  EXPECT_EQ(r.msg.session, 0xC0FFEEu);
}

// The master side: states of a slave that has no commander yet are not used (and are no
// alarm); states that name this master are.
TEST(DdsEndpoints, AMasterUsesOnlyStatesOfASlaveThatNamesIt) {
  const DdsOptions o = loopback("ack");
  SlaveEndpoint slave(o, kNames);
  MasterEndpoint master(o, LinkParams{}, 0x77);
  ASSERT_TRUE(master.wait_for_peer(10.0));
  StateMsg st;
  st.session = 3;
  Received<StateMsg> rs;
  // Until the master has seen (and refused to use) more than 50 of them: on a loaded machine
  // the first ones may go out before the slave's writer has matched the master's reader.
  bool used = false;
  ASSERT_TRUE(eventually([&] {
    ++st.sequence;
    slave.publish(st);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    used = master.latest(rs) || used;
    return master.status().unacknowledged > 50u;
  }));
  EXPECT_FALSE(used) << "states of a slave without a commander were used";
  EXPECT_EQ(master.status().alarms, 0u);
  st.commander_session = 0x77;
  ASSERT_TRUE(eventually([&] {
    ++st.sequence;
    slave.publish(st);
    return master.latest(rs);
  }));
  EXPECT_EQ(rs.msg.commander_session, 0x77u);
}

// ------------------------------------------------------------------------- the same arm

// Issue 13: master and slave must drive the same arm. Each endpoint sends its arm's
// fingerprint and name with every sample; a peer naming another arm is refused as a whole
// (never delivered, so the slave never follows and the master never renders its state) and
// counted on both sides, with the peer's arm as it names it. The same arm links as before.
TEST(DdsEndpoints, EndpointsOfDifferentArmsRefuseEachOtherAndNameTheOtherArm) {
  const DdsOptions o = loopback("arms");
  const LinkArm ur5{0x1111222233334444ull, "ur5_robot.urdf (base_link -> tool0), 6 joints"};
  const LinkArm viper{0x5555666677778888ull, "viper850, 6 joints"};
  SlaveEndpoint slave(o, kNames, LinkParams{}, ur5);
  Received<CommandMsg> rc;
  Received<StateMsg> rs;
  CommandMsg c;
  StateMsg s;
  s.session = 6;
  {
    MasterEndpoint master(o, LinkParams{}, 0, viper);
    ASSERT_TRUE(master.wait_for_peer(10.0));
    ASSERT_TRUE(slave.wait_for_peer(10.0));
    c.session = 5;
    bool delivered = false;
    ASSERT_TRUE(eventually(
        [&] {
          ++c.sequence;
          ++s.sequence;
          master.publish(c);
          slave.publish(s);
          delivered = slave.latest(rc) || master.latest(rs) || delivered;
          return master.status().arm_mismatch > 0 && slave.status().arm_mismatch > 0;
        },
        10.0));
    EXPECT_FALSE(delivered) << "a sample of another arm reached a tick";
    const EndpointStatus ms = master.status(), ss = slave.status();
    EXPECT_EQ(ms.peer_arm_fingerprint, ur5.fingerprint);
    EXPECT_EQ(ms.peer_arm_name, ur5.name);
    EXPECT_EQ(ss.peer_arm_fingerprint, viper.fingerprint);
    EXPECT_EQ(ss.peer_arm_name, viper.name);
    EXPECT_EQ(ms.incoming.accepted, 0u);
    EXPECT_EQ(ss.incoming.accepted, 0u);
  }
  // A master of the same arm (another session): both ways delivered.
  MasterEndpoint same(o, LinkParams{}, 0, ur5);
  ASSERT_TRUE(same.wait_for_peer(10.0));
  c.session = 7;
  ASSERT_TRUE(eventually(
      [&] {
        ++c.sequence;
        ++s.sequence;
        same.publish(c);
        slave.publish(s);
        return slave.latest(rc) && rc.msg.session == 7u;
      },
      10.0));
  ASSERT_TRUE(eventually([&] {
    ++s.sequence;
    slave.publish(s);
    return same.latest(rs);
  }));
  EXPECT_EQ(rs.msg.session, 6u);
  EXPECT_EQ(same.status().arm_mismatch, 0u);
}

// A sample of another protocol version (here 1, as a peer that fills the new fields wrongly
// would send) is refused and counted with its version; the current version is delivered.
TEST(DdsEndpoints, ASampleOfAnotherProtocolVersionIsRefusedAndCounted) {
  const DdsOptions o = loopback("version");
  SlaveEndpoint slave(o, kNames);
  const RawCommandTopic raw(o);
  const dds_entity_t writer = raw.writer;
  ASSERT_GT(writer, 0);
  ASSERT_TRUE(eventually([&] { return slave.status().matched_writers > 0; }));

  CommandMsg c;
  c.session = 9;
  nudge_msgs_msg_dds__OperatorCommand_ w{};
  Received<CommandMsg> r;
  bool delivered = false;
  ASSERT_TRUE(eventually([&] {
    ++c.sequence;
    wire::to_wire(c, w);
    EXPECT_EQ(w.protocol_version, kProtocolVersion);
    w.protocol_version = 1;
    dds_write(writer, &w);
    delivered = slave.latest(r) || delivered;
    return slave.status().version_mismatch > 0;
  }));
  EXPECT_FALSE(delivered);
  EXPECT_EQ(slave.status().peer_version, 1u);
  ASSERT_TRUE(eventually([&] {
    ++c.sequence;
    wire::to_wire(c, w);
    dds_write(writer, &w);
    return slave.latest(r);
  }));
  EXPECT_EQ(r.msg.session, 9u);
}

// A nudge of protocol 1 sends the same samples without the trailing protocol_version,
// arm_fingerprint and arm_name (4 + 8 + 128 bytes at least): such a sample does not
// deserialize into the protocol-2 type, so it is refused as invalid, never misread.
TEST(DdsEndpoints, ASampleWithoutTheProtocol2FieldsDoesNotDeserialize) {
  const DdsOptions o = loopback("protocol1");
  const RawCommandTopic raw(o);
  ASSERT_GT(raw.writer, 0);
  CommandMsg c;
  c.session = 4;
  c.sequence = 1;
  nudge_msgs_msg_dds__OperatorCommand_ w{};
  wire::to_wire(c, w);
  ddsi_serdata* sd = nullptr;
  ASSERT_TRUE(eventually([&] {
    if (dds_write(raw.writer, &w) < 0) return false;
    dds_sample_info_t info;
    return dds_takecdr(raw.probe, &sd, 1, &info, 0) == 1;
  }));
  std::vector<unsigned char> bytes(ddsi_serdata_size(sd));
  ddsi_serdata_to_ser(sd, 0, bytes.size(), bytes.data());
  auto deserializes = [&](std::size_t size) {
    ddsrt_iovec_t iov;
    iov.iov_base = bytes.data();
    iov.iov_len = static_cast<ddsrt_iov_len_t>(size);
    ddsi_serdata* cut = ddsi_serdata_from_ser_iov(sd->type, SDK_DATA, 1, &iov, size);
    nudge_msgs_msg_dds__OperatorCommand_ out;
    const char* why = wire::to_sample(cut, &nudge_msgs_msg_dds__OperatorCommand__desc, &out, sizeof out);
    if (why == nullptr) dds_sample_free(&out, &nudge_msgs_msg_dds__OperatorCommand__desc, DDS_FREE_CONTENTS);
    if (cut != nullptr) ddsi_serdata_unref(cut);
    return why == nullptr;
  };
  EXPECT_TRUE(deserializes(bytes.size())) << "the whole protocol-2 sample";
  ASSERT_GT(bytes.size(), 140u);
  EXPECT_FALSE(deserializes(bytes.size() - 140)) << "a protocol-1 sample (no arm, no version)";
  ddsi_serdata_unref(sd);
}
