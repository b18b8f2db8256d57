// The ros2 slave backend against a ros2_control stand-in run as a separate process
// (ros2_control_standin.cpp: its own integrator, joint order shuffled in every message, extra
// joints, bad samples), over Cyclone DDS on loopback with unicast discovery and a domain of
// this test's own.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "nudge/ros2/ros2_slave.hpp"
#include "nudge/slaves/slaves.hpp"
#include "support/alloc_counter.hpp"

extern char** environ;

namespace {

using nudge::JointVec;
using nudge::ros2::Ros2Slave;
using nudge::ros2::Ros2SlaveOptions;

const std::vector<std::string> kJoints = {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                          "wrist_1_joint",      "wrist_2_joint",       "wrist_3_joint"};

std::uint32_t test_domain(int offset) { return 100 + static_cast<std::uint32_t>((getpid() * 3 + offset) % 120); }

Ros2SlaveOptions loopback_options(std::uint32_t domain) {
  Ros2SlaveOptions o;
  o.dds.domain_id = domain;
  o.dds.network_interface = "lo";
  o.dds.peers = {"127.0.0.1"};
  o.gripper_topic = "/gripper/command";
  return o;
}

// The stand-in as a child process; stopped by PID.
class StandIn {
 public:
  StandIn(std::uint32_t domain, const std::string& summary, int bad_every) : summary_(summary) {
    std::vector<std::string> args = {NUDGE_ROS2_STANDIN, "--domain", std::to_string(domain), "--iface", "lo",
                                     "--joints", join(kJoints), "--extra", "finger_joint,rail_joint", "--q0",
                                     "0.1,-1.2,1.0,-0.5,0.3,0.0", "--gripper", "gripper/command", "--rate-hz", "250",
                                     "--bad-every", std::to_string(bad_every), "--max-run-s", "30", "--summary", summary};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~StandIn() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  bool running() const { return pid_ > 0; }
  void silence() { kill(pid_, SIGUSR1); }
  // SIGTERM, then a bounded wait for its exit; reads the summary.
  std::map<std::string, std::vector<double>> stop() {
    std::map<std::string, std::vector<double>> out;
    kill(pid_, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (pid_ > 0) return out;
    std::ifstream f(summary_);
    std::string line;
    while (std::getline(f, line)) {
      std::istringstream ls(line);
      std::string key;
      ls >> key;
      double v;
      while (ls >> v) out[key].push_back(v);
    }
    return out;
  }

 private:
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
    return s;
  }
  pid_t pid_ = -1;
  std::string summary_;
};

TEST(Ros2Names, TopicNamesGetTheRmwPrefix) {
  EXPECT_EQ(nudge::ros2::dds_topic_name("/joint_states"), "rt/joint_states");
  EXPECT_EQ(nudge::ros2::dds_topic_name("joint_states"), "rt/joint_states");
  EXPECT_EQ(nudge::ros2::dds_topic_name("/forward_velocity_controller/commands"), "rt/forward_velocity_controller/commands");
  for (const char* bad : {"", "/", "a//b", "/a/", "1abc", "/a/2b", "a b", "a-b"})
    EXPECT_THROW(nudge::ros2::dds_topic_name(bad), std::invalid_argument) << bad;
}

TEST(Ros2Options, DefaultsAreAStockRos2ControlSetup) {
  Ros2SlaveOptions o;
  EXPECT_EQ(o.joint_states_topic, "/joint_states");
  EXPECT_EQ(o.commands_topic(), "/forward_velocity_controller/commands");
  EXPECT_TRUE(o.partition.empty());  // ROS 2's default partition
}

TEST(Ros2Options, BadSettingsAreRefused) {
  auto o = loopback_options(test_domain(0));
  o.controller = "a/b";
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = loopback_options(test_domain(0));
  o.stale_after_s = 0.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = loopback_options(test_domain(0));
  o.joint_names = {"a", "a"};
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = loopback_options(test_domain(0));
  o.dds.network_interface = "";  // Cyclone's default network without DDS Security
  o.dds.peers.clear();
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = loopback_options(test_domain(0));
  EXPECT_THROW(Ros2Slave(o, {"a", ""}), std::invalid_argument);
  o.joint_names = {"a", "b", "c"};
  EXPECT_THROW(Ros2Slave(o, {"a", "b"}), std::invalid_argument);
}

TEST(Ros2Slave, ResetWithoutAnArmSaysWhichTopicIsSilent) {
  auto o = loopback_options(test_domain(2));
  o.connect_timeout_s = 0.3;
  Ros2Slave slave(o, kJoints);
  try {
    slave.reset(JointVec::Zero(), nudge::Pose::Identity());
    FAIL() << "reset() returned without an arm";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/joint_states"), std::string::npos) << e.what();
  }
}

TEST(Ros2Backend, IsListedWithTheOtherSlaves) {
  bool found = false;
  for (const auto& n : nudge::slaves::available_backends()) found = found || n == "ros2";
  EXPECT_TRUE(found);
  EXPECT_NO_THROW(nudge::slaves::check_backend("ros2"));
}

// Shuffled order, extra joints and bad samples from a separate process: the slave follows the
// stand-in's own integration of the commands joint by joint, drops every bad sample (counted),
// allocates nothing in step(), and stops safely (kFault, zero command) when the states stop.
TEST(Ros2Slave, FollowsARos2ControlStandInAndStopsWhenItGoesSilent) {
  ASSERT_NE(std::string(NUDGE_ROS2_STANDIN), "");
  const std::uint32_t domain = test_domain(1);
  const std::string summary = testing::TempDir() + "ros2_standin_" + std::to_string(getpid()) + ".txt";
  StandIn standin(domain, summary, 7);
  ASSERT_TRUE(standin.running());

  auto o = loopback_options(domain);
  o.stale_after_s = 0.5;  // what a loaded 2-core machine's scheduling cannot reach while states flow
  o.connect_timeout_s = 15.0;
  Ros2Slave slave(o, kJoints);
  slave.reset(JointVec::Zero(), nudge::Pose::Identity());  // waits for the arm and its controller
  EXPECT_NEAR(slave.state().q[1], -1.2, 0.05) << "reset() takes the measured joints";

  // Settle on the first states (step() with zero command), then command distinct speeds.
  nudge::hw::SlaveCommand cmd;
  const double dt = 0.001;
  auto tick = [&](auto&& body) {
    auto next = std::chrono::steady_clock::now();
    for (;;) {
      next += std::chrono::microseconds(1000);
      std::this_thread::sleep_until(next);
      if (!body()) return;
    }
  };
  int n_ticks = 0;
  tick([&] { return slave.step(cmd, dt) == nudge::hw::SlaveStatus::kOk && ++n_ticks < 100; });
  ASSERT_EQ(n_ticks, 100) << "fault while states flow";
  const JointVec q_start = slave.state().q;
  EXPECT_NEAR(q_start[1], -1.2, 0.05) << "joint mapped by name (shoulder_lift_joint starts at -1.2)";

  const double c[6] = {0.3, -0.2, 0.1, -0.25, 0.15, 0.05};
  for (int j = 0; j < 6; ++j) cmd.qd[j] = c[j];
  cmd.close_gripper = true;
  double max_jump = 0.0;
  bool finite = true;
  long allocations = 0;
  const auto t_start = std::chrono::steady_clock::now();
  n_ticks = 0;
  bool ok = true;
  tick([&] {
    JointVec before = slave.state().q;
    nudge_test::TickAllocations armed;
    ok = slave.step(cmd, dt) == nudge::hw::SlaveStatus::kOk;
    allocations += armed.count();
    const JointVec& q = slave.state().q;
    finite = finite && q.allFinite();
    max_jump = std::max(max_jump, (q - before).cwiseAbs().maxCoeff());
    return ok && ++n_ticks < 800;
  });
  ASSERT_TRUE(ok) << "fault while states flow, tick " << n_ticks;
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const JointVec dq = slave.state().q - q_start;
  EXPECT_TRUE(finite);
  EXPECT_LT(max_jump, 1.0) << "a bad sample (+50 rad) got through";
  EXPECT_EQ(allocations, 0) << "step() allocated";
  for (int j = 0; j < 6; ++j)  // joint by joint: a swapped joint is off by far more than this
    EXPECT_NEAR(dq[j], c[j] * elapsed_s, 0.25 * std::abs(c[j]) * elapsed_s + 0.01) << "joint " << j;

  // The arm goes silent: a fault within stale_after_s (+ scheduling), and a zero command.
  standin.silence();
  const auto t_silent = std::chrono::steady_clock::now();
  bool faulted = false;
  tick([&] {
    faulted = slave.step(cmd, dt) == nudge::hw::SlaveStatus::kFault;
    return !faulted && std::chrono::steady_clock::now() - t_silent < std::chrono::seconds(5);
  });
  ASSERT_TRUE(faulted) << "no safe stop 5 s after the joint states stopped";
  for (int i = 0; i < 50; ++i) slave.step(cmd, dt);  // stays faulted
  EXPECT_EQ(slave.step(cmd, dt), nudge::hw::SlaveStatus::kFault);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the zero command reaches the stand-in (reliable)

  const auto c_slave = slave.counters();
  auto s = standin.stop();
  ASSERT_FALSE(s.empty()) << "stand-in did not exit or wrote no summary";
  // Commands flow: the writer thread sends the newest (keep last 1), so a loaded machine
  // coalesces some of the 800 ticks' commands (83 taken seen with two CPU hogs).
  EXPECT_GT(s["commands"][0], 20);
  EXPECT_EQ(s["bad_commands"][0], 0);
  ASSERT_EQ(s["last_command"].size(), 6u);
  for (double v : s["last_command"]) EXPECT_EQ(v, 0.0) << "the last command after the stop is not zero";
  EXPECT_GE(s["gripper_msgs"][0], 1);
  EXPECT_EQ(s["last_gripper"][0], 1);
  // Bad samples: each kind was sent, each counted (at most as often as sent: keep-last-1 may
  // skip some), none accepted; the wrong lengths as malformed.
  EXPECT_GT(s["sent_nan"][0], 0);
  EXPECT_GT(s["sent_missing"][0], 0);
  EXPECT_GT(s["sent_old"][0], 0);
  EXPECT_GT(s["sent_short"][0], 0);
  EXPECT_GT(c_slave.non_finite, 0u);
  EXPECT_GT(c_slave.missing_joint, 0u);
  EXPECT_GT(c_slave.out_of_order, 0u);
  EXPECT_LE(static_cast<double>(c_slave.non_finite), s["sent_nan"][0]);
  EXPECT_LE(static_cast<double>(c_slave.missing_joint), s["sent_missing"][0]);
  EXPECT_LE(static_cast<double>(c_slave.out_of_order), s["sent_old"][0]);
  EXPECT_GT(c_slave.malformed, 0u);
  EXPECT_LE(static_cast<double>(c_slave.malformed), s["sent_short"][0]);
  EXPECT_GT(c_slave.stale_faults, 0u);
  EXPECT_EQ(c_slave.received,
            c_slave.accepted + c_slave.non_finite + c_slave.missing_joint + c_slave.out_of_order + c_slave.malformed);
  std::remove(summary.c_str());
}

}  // namespace
