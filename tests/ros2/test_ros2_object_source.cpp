// The ros2 object pose source against a tracker stand-in: a DDS participant of its own (on the
// rosidl-generated geometry_msgs/PoseStamped) publishing the object's pose, reliable (rclcpp's
// default) or best effort (sensor data QoS). Over Cyclone DDS on loopback, with a domain and a
// partition of this test process's own. The expected poses are closed forms worked out by
// hand (rotation matrices of quarter turns, base_T_tracker * tracker_T_object multiplied out),
// not the source's own code. No fixed sleeps: every wait is for a condition, with a bound.
#include <dds/dds.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <thread>

#include "geometry_msgs/msg/PoseStamped.h"
#include "nudge/ros2/ros2_object_source.hpp"
#include "support/alloc_counter.hpp"

namespace {

using nudge::Mat3;
using nudge::Pose;
using nudge::Vec3;
using nudge::hw::SlaveState;
using nudge::hw::TimeNs;
using nudge::ros2::Ros2ObjectSource;
using nudge::ros2::Ros2ObjectSourceOptions;

// Domains 220..232 (the device tests use 1..99, the slave tests 100..219) and a partition of
// this process: parallel ctest runs (one process per test) do not see each other's samples.
std::uint32_t test_domain(int offset) { return 220 + static_cast<std::uint32_t>((getpid() * 7 + offset) % 13); }
std::string test_partition(int offset) {
  return "nudge_obj_test_" + std::to_string(getpid()) + "_" + std::to_string(offset);
}

TimeNs steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Polls `done` (1 ms apart) until it holds or `timeout_s` passed.
bool eventually(const std::function<bool()>& done, double timeout_s = 10.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return done();
}

nudge::net::DdsOptions loopback_dds(std::uint32_t domain) {
  nudge::net::DdsOptions d;
  d.domain_id = domain;
  d.network_interface = "lo";
  d.peers = {"127.0.0.1"};
  return d;
}

Ros2ObjectSourceOptions loopback_options(int offset) {
  Ros2ObjectSourceOptions o;
  o.dds = loopback_dds(test_domain(offset));
  o.partition = test_partition(offset);
  o.connect_timeout_s = 0.0;
  return o;
}

dds_entity_t ok(dds_entity_t e) {
  if (e < 0) throw std::runtime_error(std::string("tracker stand-in: ") + dds_strretcode(e));
  return e;
}

// The tracker's side: its own participant in the source's domain, in the test's partition,
// one PoseStamped writer (reliable, as rclcpp's default publisher, or best effort).
class TrackerStandIn {
 public:
  TrackerStandIn(std::uint32_t domain, const std::string& partition, bool reliable = true,
                 const char* topic = "rt/object_pose")
      : share_(domain, loopback_dds(domain).cyclone_config()) {
    pp_ = ok(dds_create_participant(domain, nullptr, nullptr));
    dds_qos_t* pq = dds_create_qos();
    const char* part = partition.c_str();
    dds_qset_partition(pq, 1, &part);
    const dds_entity_t pub = ok(dds_create_publisher(pp_, pq, nullptr));
    dds_delete_qos(pq);
    dds_qos_t* q = dds_create_qos();
    if (reliable)
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(1));
    else
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    writer_ = ok(dds_create_writer(pub, ok(dds_create_topic(pp_, &geometry_msgs_msg_dds__PoseStamped__desc, topic, q,
                                                            nullptr)),
                                   q, nullptr));
    dds_delete_qos(q);
  }
  ~TrackerStandIn() { dds_delete(pp_); }
  bool matched() const {
    dds_publication_matched_status_t s{};
    return dds_get_publication_matched_status(writer_, &s) == DDS_RETCODE_OK && s.current_count > 0;
  }
  // q = (w, x, y, z)
  void pose(double px, double py, double pz, double qw, double qx, double qy, double qz, std::int64_t stamp_ns,
            const std::string& frame = "world") {
    geometry_msgs_msg_dds__PoseStamped_ m{};
    m.header.stamp.sec = static_cast<std::int32_t>(stamp_ns / 1000000000);
    m.header.stamp.nanosec = static_cast<std::uint32_t>(stamp_ns % 1000000000);
    m.header.frame_id = const_cast<char*>(frame.c_str());
    m.pose.position = {px, py, pz};
    m.pose.orientation = {qx, qy, qz, qw};
    ASSERT_GE(dds_write(writer_, &m), 0);
  }

 private:
  nudge::net::DomainShare share_;  // the source's domain stays while the stand-in lives
  dds_entity_t pp_ = 0, writer_ = 0;
};

// An object source and its tracker, matched.
struct Rig {
  Rig(int offset, const Ros2ObjectSourceOptions& o, bool reliable = true)
      : source(o), tracker(test_domain(offset), test_partition(offset), reliable) {
    matched = eventually([&] { return tracker.matched() && source.counters().matched_writers > 0; });
  }
  Ros2ObjectSource source;
  TrackerStandIn tracker;
  bool matched = false;
};

void expect_rotation(const Mat3& got, const Mat3& want, double tol, const char* what) {
  EXPECT_LT((got - want).cwiseAbs().maxCoeff(), tol) << what << ":\n" << got << "\nwant\n" << want;
}

const double kS = std::sqrt(0.5);  // sin π/4 = cos π/4

// ------------------------------------------------------------------------------- options

TEST(Ros2ObjectSourceOptions, Defaults) {
  const auto o = Ros2ObjectSourceOptions::from_options({{"interface", "lo"}});
  EXPECT_EQ(o.topic, "/object_pose");
  EXPECT_TRUE(o.frame_id.empty());
  EXPECT_TRUE(o.partition.empty());
  EXPECT_EQ(o.stale_after_s, 0.2);
  EXPECT_TRUE(o.base_T_tracker.isApprox(Pose::Identity()));
  EXPECT_EQ(o.dds.network_interface, "lo");
}

TEST(Ros2ObjectSourceOptions, TransformsAreTheClosedForms) {
  // roll π/2: x kept, y -> z, z -> -y.
  Pose t = Ros2ObjectSourceOptions::parse_transform("0,0,0,1.5707963267948966,0,0");
  Mat3 rx;
  rx << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  expect_rotation(t.linear(), rx, 1e-12, "roll");
  // roll π/2 then yaw π/2 (fixed axes): Rz Rx = [[0,0,1],[1,0,0],[0,1,0]].
  t = Ros2ObjectSourceOptions::parse_transform("1,-2,3.5,1.5707963267948966,0,1.5707963267948966");
  Mat3 rzx;
  rzx << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  expect_rotation(t.linear(), rzx, 1e-12, "roll then yaw");
  EXPECT_EQ(t.translation(), Vec3(1, -2, 3.5));
  // pitch π/2: z -> x... R_y = [[0,0,1],[0,1,0],[-1,0,0]].
  t = Ros2ObjectSourceOptions::parse_transform("0, 0, 0, 0, 1.5707963267948966, 0");
  Mat3 ry;
  ry << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  expect_rotation(t.linear(), ry, 1e-12, "pitch (spaces allowed)");
  // Quaternion, geometry_msgs order x,y,z,w: yaw π/2.
  t = Ros2ObjectSourceOptions::parse_transform("0.1,0.2,0.3,0,0,0.70710678118654752,0.70710678118654752");
  Mat3 rz;
  rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  expect_rotation(t.linear(), rz, 1e-12, "quaternion yaw");
  EXPECT_EQ(t.translation(), Vec3(0.1, 0.2, 0.3));
  // Within 1 % of unit norm: normalised.
  t = Ros2ObjectSourceOptions::parse_transform("0,0,0,0,0,0.7106,0.7106");
  expect_rotation(t.linear(), rz, 1e-12, "quaternion normalised");
}

TEST(Ros2ObjectSourceOptions, BadOptionsThrowNamingTheProblem) {
  auto expect_throw = [](std::map<std::string, std::string> o, const std::string& says) {
    o.emplace("interface", "lo");
    try {
      Ros2ObjectSourceOptions::from_options(o);
      ADD_FAILURE() << "accepted; expected an error saying '" << says << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  expect_throw({{"topc", "/x"}}, "unknown option 'topc' for object source 'ros2' (known: ");
  expect_throw({{"topc", "/x"}}, "frame_id");  // the known keys are listed
  expect_throw({{"topic", "/a//b"}}, "topic '/a//b' is not a valid ROS 2 topic name");
  expect_throw({{"topic", ""}}, "topic '' is not a valid ROS 2 topic name");
  expect_throw({{"stale_after_s", "0"}}, "stale_after_s must be in (0, 10]");
  expect_throw({{"stale_after_s", "nan"}}, "'stale_after_s' = 'nan': not a finite number");
  expect_throw({{"connect_timeout_s", "-1"}}, "connect_timeout_s must be in [0, 600]");
  expect_throw({{"domain", "233"}}, "'domain' = '233'");
  expect_throw({{"insecure", "perhaps"}}, "expected true or false");
  expect_throw({{"base_T_tracker", "1,2,3"}}, "base_T_tracker '1,2,3': expected x,y,z,roll,pitch,yaw");
  expect_throw({{"base_T_tracker", "1,2,3,0,0,x"}}, "'x' is not a number");
  expect_throw({{"base_T_tracker", "1,2,3,0,0,inf"}}, "not a finite number");
  expect_throw({{"base_T_tracker", "0,0,0,0,0,0,2"}}, "the quaternion's norm is 2");
  // A network other than loopback without DDS Security nor insecure=true.
  EXPECT_THROW(Ros2ObjectSourceOptions::from_options({{"interface", "eth0"}}), std::invalid_argument);
  EXPECT_NO_THROW(Ros2ObjectSourceOptions::from_options({{"interface", "eth0"}, {"insecure", "true"}}));
  // The constructor validates too: a transform that is not rigid.
  Ros2ObjectSourceOptions o = loopback_options(0);
  o.base_T_tracker.linear() *= 2.0;
  try {
    Ros2ObjectSource s(o);
    ADD_FAILURE() << "a scaled base_T_tracker was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("base_T_tracker is not a rigid transform"), std::string::npos) << e.what();
  }
}

TEST(Ros2ObjectSource, WithoutATrackerConstructionSaysWhichTopicIsSilent) {
  Ros2ObjectSourceOptions o = loopback_options(1);
  o.topic = "/tracker/cube";
  o.connect_timeout_s = 0.3;
  try {
    Ros2ObjectSource s(o);
    FAIL() << "constructed without a tracker";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/tracker/cube"), std::string::npos) << e.what();
  }
}

// The classic integration bug: the tracker publishes in its camera frame. Construction waits
// for a pose and says which frame came instead.
TEST(Ros2ObjectSource, ATrackerInTheWrongFrameIsNamedAtConstruction) {
  TrackerStandIn tracker(test_domain(2), test_partition(2));
  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    while (!stop.load()) {
      tracker.pose(0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, wall_ns(), "camera_color_optical_frame");
      std::this_thread::sleep_for(std::chrono::milliseconds(5));  // a tracker's period, not a wait
    }
  });
  Ros2ObjectSourceOptions o = loopback_options(2);
  o.frame_id = "world";
  o.connect_timeout_s = 5.0;  // waited in full (no pose is accepted): room for discovery under load
  std::string what;
  try {
    Ros2ObjectSource s(o);
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  stop = true;
  publisher.join();
  EXPECT_NE(what.find("in frame 'camera_color_optical_frame', not 'world'"), std::string::npos) << what;
}

// ------------------------------------------------------------------------------- data

TEST(Ros2ObjectSource, SensesTheComposedPoseHoldsItDropsBadSamplesAndGoesStale) {
  Ros2ObjectSourceOptions o = loopback_options(3);
  o.frame_id = "world";
  // The tracker 0.5 m ahead, 0.2 m right, 0.1 m up of the base, turned a quarter about z.
  o.base_T_tracker = Ros2ObjectSourceOptions::parse_transform("0.5,-0.2,0.1,0,0,1.5707963267948966");
  Rig rig(3, o);
  ASSERT_TRUE(rig.matched) << "source and tracker did not discover each other";
  Ros2ObjectSource& src = rig.source;
  TrackerStandIn& trk = rig.tracker;
  const SlaveState st;

  Pose got = Pose::Identity();
  Pose untouched = Pose::Identity();
  untouched.translation() << 9, 9, 9;
  got = untouched;
  TimeNs now = steady_ns();
  EXPECT_FALSE(src.sense(st, now, got)) << "no pose yet";
  EXPECT_TRUE(got.isApprox(untouched)) << "false leaves the pose as it was";
  EXPECT_GE(src.counters().empty_senses, 1u);

  // tracker_T_object: at (0.1, 0.2, 0.3), a quarter turn about x (q = (cos π/4, sin π/4, 0, 0)).
  // By hand: p = (0.5, -0.2, 0.1) + Rz(π/2) (0.1, 0.2, 0.3) = (0.5 - 0.2, -0.2 + 0.1, 0.1 + 0.3);
  // R = Rz(π/2) Rx(π/2) = [[0,0,1],[1,0,0],[0,1,0]].
  std::int64_t t = wall_ns();
  trk.pose(0.1, 0.2, 0.3, kS, kS, 0.0, 0.0, t);
  ASSERT_TRUE(eventually([&] {
    now = steady_ns();
    return src.sense(st, now, got) && !got.isApprox(untouched);
  })) << "no pose came through";
  const TimeNs fresh = now;
  Mat3 want_r;
  want_r << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  EXPECT_LT((got.translation() - Vec3(0.3, -0.1, 0.4)).cwiseAbs().maxCoeff(), 1e-14) << got.translation().transpose();
  expect_rotation(got.linear(), want_r, 1e-12, "base_R_object");
  const Pose first = got;

  // Held between poses (zero-order hold, as the camera): the same pose later on.
  Pose held;
  EXPECT_TRUE(src.sense(st, fresh + 100'000'000, held));
  EXPECT_TRUE(held.isApprox(first, 0.0));

  // Bad samples: counted, dropped; the held pose stays.
  trk.pose(std::nan(""), 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, t + 1'000'000);
  ASSERT_TRUE(eventually([&] { return src.counters().non_finite >= 1; }));
  trk.pose(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, std::numeric_limits<double>::infinity(), t + 1'000'000);
  ASSERT_TRUE(eventually([&] { return src.counters().non_finite >= 2; }));
  trk.pose(0.0, 0.0, 0.0, 1.05, 0.0, 0.0, 0.0, t + 1'000'000);  // 5 % off unit norm
  ASSERT_TRUE(eventually([&] { return src.counters().not_unit >= 1; }));
  trk.pose(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, t + 1'000'000);  // zeroed: not a rotation
  ASSERT_TRUE(eventually([&] { return src.counters().not_unit >= 2; }));
  trk.pose(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, t - 5'000'000);  // older than the last accepted
  ASSERT_TRUE(eventually([&] { return src.counters().out_of_order >= 1; }));
  trk.pose(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, t + 1'000'000, "camera_link");
  ASSERT_TRUE(eventually([&] { return src.counters().wrong_frame >= 1; }));
  EXPECT_EQ(src.counters().last_frame_id, "camera_link");
  EXPECT_TRUE(src.sense(st, fresh + 150'000'000, held));
  EXPECT_TRUE(held.isApprox(first, 0.0)) << "a bad pose got through";

  // Stale: stale_after_s (default 0.2 s) of sense()'s clock since the pose was first seen.
  EXPECT_TRUE(src.sense(st, fresh + 190'000'000, held)) << "still fresh at 0.19 s";
  got = untouched;
  EXPECT_FALSE(src.sense(st, fresh + 210'000'000, got)) << "stale at 0.21 s";
  EXPECT_TRUE(got.isApprox(untouched)) << "false leaves the pose as it was";
  EXPECT_GE(src.counters().stale_senses, 1u);
  EXPECT_FALSE(src.sense(st, fresh - 1, got)) << "a clock step back counts as stale";

  // Within 1 % of unit norm (0.5 % here): normalised, accepted; equal stamps are in order.
  // tracker_T_object: the origin, a quarter turn about z, q scaled by 1.005. By hand:
  // p = (0.5, -0.2, 0.1); R = Rz(π/2) Rz(π/2) = Rz(π) = diag(-1, -1, 1).
  trk.pose(0.0, 0.0, 0.0, 1.005 * kS, 0.0, 0.0, 1.005 * kS, t);
  const TimeNs later = fresh + 300'000'000;
  ASSERT_TRUE(eventually([&] { return src.sense(st, later, got) && !got.isApprox(first); }));
  EXPECT_LT((got.translation() - Vec3(0.5, -0.2, 0.1)).cwiseAbs().maxCoeff(), 1e-14);
  expect_rotation(got.linear(), Vec3(-1, -1, 1).asDiagonal().toDenseMatrix(), 1e-12, "Rz(π), normalised");
  EXPECT_LT((got.linear().transpose() * got.linear() - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_TRUE(src.sense(st, later + 190'000'000, held)) << "fresh again: its own 0.2 s from when first seen";

  const auto c = src.counters();
  EXPECT_EQ(c.accepted, 2u);
  EXPECT_EQ(c.received, c.accepted + c.non_finite + c.not_unit + c.out_of_order + c.wrong_frame + c.malformed);
  EXPECT_EQ(c.malformed, 0u);

  // reset(): forgets the held pose (false, as before the first) and the last stamp (a tracker
  // restarted with an earlier clock is accepted).
  src.reset();
  EXPECT_FALSE(src.sense(st, later + 1, got));
  trk.pose(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, t - 60'000'000'000LL);
  ASSERT_TRUE(eventually([&] { return src.sense(st, later + 2, got); })) << "an earlier stamp after reset()";
  EXPECT_LT((got.translation() - Vec3(0.5, -0.2, 0.1)).cwiseAbs().maxCoeff(), 1e-14);
  expect_rotation(got.linear(), Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix(), 1e-12, "base_R_tracker");
}

// A best-effort tracker (sensor data QoS) matches too; without frame_id any frame is taken;
// without base_T_tracker the pose is the message's.
TEST(Ros2ObjectSource, BestEffortTrackerAnyFrameNoTransform) {
  Ros2ObjectSourceOptions o = loopback_options(4);
  o.topic = "tracker/cube_pose";  // relative name: rt/tracker/cube_pose
  o.stale_after_s = 1.0;
  Ros2ObjectSource src(o);
  TrackerStandIn trk(test_domain(4), test_partition(4), false, "rt/tracker/cube_pose");
  ASSERT_TRUE(eventually([&] { return trk.matched() && src.counters().matched_writers > 0; }));
  trk.pose(-0.4, 0.25, 0.02, kS, 0.0, kS, 0.0, wall_ns(), "some_camera");  // a quarter turn about y
  Pose got = Pose::Identity();
  const SlaveState st;
  ASSERT_TRUE(eventually([&] { return src.sense(st, steady_ns(), got); }));
  EXPECT_EQ(got.translation(), Vec3(-0.4, 0.25, 0.02));
  Mat3 ry;
  ry << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  expect_rotation(got.linear(), ry, 1e-12, "Ry(π/2)");
  EXPECT_EQ(src.counters().wrong_frame, 0u);
}

// sense() in a 1 kHz-like loop while the tracker streams poses from another thread: not one
// allocation on the loop's thread.
TEST(Ros2ObjectSource, SenseAllocatesNothing) {
  Ros2ObjectSourceOptions o = loopback_options(5);
  o.frame_id = "world";
  o.base_T_tracker = Ros2ObjectSourceOptions::parse_transform("0.1,0,0,0,0,0.3");
  Rig rig(5, o);
  ASSERT_TRUE(rig.matched);
  std::atomic<bool> stop{false};
  std::atomic<long> sent{0};
  std::thread tracker([&] {
    while (!stop.load()) {
      const double px = 0.001 * static_cast<double>(sent.load() % 50);
      rig.tracker.pose(px, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, wall_ns(), sent.load() % 7 == 0 ? "camera" : "world");
      sent.fetch_add(1);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));  // a tracker's period, not a wait
    }
  });
  ASSERT_TRUE(eventually([&] { return rig.source.counters().accepted > 5; }));
  long allocations = 0, fresh = 0;
  const SlaveState st;
  Pose got = Pose::Identity(), last = Pose::Identity();
  for (int i = 0; i < 2000 || (fresh < 20 && i < 20000); ++i) {
    const TimeNs now = steady_ns();
    bool valid = false;
    {
      nudge_test::TickAllocations armed;
      valid = rig.source.sense(st, now, got);
      allocations += armed.count();
    }
    if (valid && !got.isApprox(last, 0.0)) ++fresh;
    last = got;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  stop = true;
  tracker.join();
  EXPECT_EQ(allocations, 0) << "sense() allocated";
  EXPECT_GE(fresh, 20) << "the window saw too few new poses to exercise the read path";
  EXPECT_GT(rig.source.counters().wrong_frame, 0u);
}

}  // namespace
