// A ros2_control stand-in for the tests of the ros2 slave (tests/ros2): a separate process on
// the rosidl-generated ROS 2 types (nudge::ros2_msgs), what a joint_state_broadcaster and a
// JointGroupVelocityController (forward_command_controller) do for a real arm:
//   - integrates its joints q += qd·dt with the newest velocity command it took from
//     rt/<controller>/commands (std_msgs/Float64MultiArray, one entry per controller joint);
//   - publishes sensor_msgs/JointState on rt/joint_states at --rate-hz, its joints plus
//     --extra ones, in a different order in every message;
//   - every --bad-every-th message is a bad one, in turn: a NaN position, one of its joints
//     missing (the others at +50 rad), a stamp 1 s in the past (all joints at +50 rad), one
//     position fewer than names (wrong lengths; all joints at +50 rad);
//   - SIGUSR1: stops publishing joint states (the arm went silent); SIGTERM/SIGINT: writes
//     --summary and exits. Exits by itself after --max-run-s.
// QoS as ros2_control: reliable, volatile, keep last 1 (rclcpp's default depth 10 would do too).
#include <dds/dds.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "nudge/net/transport.hpp"
#include "sensor_msgs/msg/JointState.h"
#include "std_msgs/msg/Bool.h"
#include "std_msgs/msg/Float64MultiArray.h"

namespace {

volatile std::sig_atomic_t g_silent = 0, g_stop = 0;
void on_usr1(int) { g_silent = 1; }
void on_term(int) { g_stop = 1; }

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string t;
  while (std::getline(ss, t, ','))
    if (!t.empty()) out.push_back(t);
  return out;
}

dds_entity_t check(dds_entity_t e, const char* what) {
  if (e < 0) {
    std::fprintf(stderr, "standin: %s: %s\n", what, dds_strretcode(e));
    std::exit(2);
  }
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  std::uint32_t domain = 0;
  std::vector<std::string> joints, extra;
  std::vector<double> q;
  std::string controller = "forward_velocity_controller", joint_states = "rt/joint_states", summary, iface, gripper;
  double rate_hz = 250.0, max_run_s = 20.0;
  int bad_every = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--domain") domain = static_cast<std::uint32_t>(std::stoul(v));
    else if (k == "--joints") joints = split(v);
    else if (k == "--extra") extra = split(v);
    else if (k == "--q0") for (const auto& x : split(v)) q.push_back(std::stod(x));
    else if (k == "--controller") controller = v;
    else if (k == "--gripper") gripper = v;
    else if (k == "--rate-hz") rate_hz = std::stod(v);
    else if (k == "--bad-every") bad_every = std::stoi(v);
    else if (k == "--max-run-s") max_run_s = std::stod(v);
    else if (k == "--summary") summary = v;
    else if (k == "--iface") iface = v;
    else {
      std::fprintf(stderr, "standin: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  const std::size_t n = joints.size();
  if (n == 0 || q.size() != n) {
    std::fprintf(stderr, "standin: --joints and --q0 (as many) are required\n");
    return 2;
  }
  std::signal(SIGUSR1, on_usr1);
  std::signal(SIGTERM, on_term);
  std::signal(SIGINT, on_term);

  nudge::net::DdsOptions o;
  o.domain_id = domain;
  if (!iface.empty()) {
    o.network_interface = iface;
    o.peers = {"127.0.0.1"};
  }
  const std::string cfg = o.cyclone_config();
  if (!cfg.empty()) check(dds_create_domain(domain, cfg.c_str()), "create domain");
  const dds_entity_t pp = check(dds_create_participant(domain, nullptr, nullptr), "participant");
  dds_qos_t* qos = dds_create_qos();
  // max_blocking_time 1 ms, not Cyclone's writer default 100 ms: with the default Cyclone
  // leaves the reliability out of the writer's discovery data (the spec's default for
  // writers), and @foxglove/rtps 1.6 then refuses the publication ("failed to parse
  // publication attributes"). nudge's own writers use 1 ms too.
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  const std::string cmd_name = "rt/" + controller + "/commands";
  const dds_entity_t js_t = check(dds_create_topic(pp, &sensor_msgs_msg_dds__JointState__desc, joint_states.c_str(), qos, nullptr), "topic");
  const dds_entity_t cmd_t = check(dds_create_topic(pp, &std_msgs_msg_dds__Float64MultiArray__desc, cmd_name.c_str(), qos, nullptr), "topic");
  const dds_entity_t js_w = check(dds_create_writer(pp, js_t, qos, nullptr), "writer");
  const dds_entity_t cmd_r = check(dds_create_reader(pp, cmd_t, qos, nullptr), "reader");
  dds_entity_t grip_r = 0;
  if (!gripper.empty()) {
    const std::string g = "rt/" + gripper;
    const dds_entity_t gt = check(dds_create_topic(pp, &std_msgs_msg_dds__Bool__desc, g.c_str(), qos, nullptr), "topic");
    grip_r = check(dds_create_reader(pp, gt, qos, nullptr), "reader");
  }
  dds_delete_qos(qos);

  std::vector<std::string> all = joints;
  all.insert(all.end(), extra.begin(), extra.end());
  std::vector<double> cmd(n, 0.0);
  long commands = 0, bad_commands = 0, gripper_msgs = 0, sent = 0, sent_nan = 0, sent_missing = 0, sent_old = 0,
       sent_short = 0;
  bool last_gripper = false;
  const auto t0 = std::chrono::steady_clock::now();
  auto next = t0;
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  auto last = t0;
  while (!g_stop && std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(max_run_s)) {
    next += period;
    std::this_thread::sleep_until(next);
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    // Commands: the newest (as the controller's realtime buffer does), then integrate.
    for (;;) {
      std_msgs_msg_dds__Float64MultiArray_ m{};
      void* p = &m;
      dds_sample_info_t info;
      if (dds_take(cmd_r, &p, &info, 1, 1) <= 0) break;
      if (info.valid_data) {
        if (m.data._length == n) {
          for (std::size_t j = 0; j < n; ++j) cmd[j] = m.data._buffer[j];
          ++commands;
        } else {
          ++bad_commands;
        }
      }
      dds_sample_free(&m, &std_msgs_msg_dds__Float64MultiArray__desc, DDS_FREE_CONTENTS);
    }
    if (grip_r > 0) {
      std_msgs_msg_dds__Bool_ b{};
      void* p = &b;
      dds_sample_info_t info;
      while (dds_take(grip_r, &p, &info, 1, 1) > 0)
        if (info.valid_data) {
          ++gripper_msgs;
          last_gripper = b.data;
        }
    }
    for (std::size_t j = 0; j < n; ++j) q[j] += cmd[j] * dt;
    if (g_silent) continue;

    // One JointState: all joints, rotated by the message count (a new order each time).
    const std::size_t m_all = all.size();
    std::vector<const char*> names;
    std::vector<double> pos, vel;
    int kind = 0;  // 0 good, 1 NaN, 2 missing, 3 old stamp, 4 wrong lengths
    if (bad_every > 0 && sent % bad_every == bad_every - 1) kind = 1 + static_cast<int>((sent / bad_every) % 4);
    for (std::size_t i = 0; i < m_all; ++i) {
      const std::size_t k = (i + static_cast<std::size_t>(sent)) % m_all;
      if (kind == 2 && k == 0) continue;  // its first joint left out
      names.push_back(all[k].c_str());
      const double base = k < n ? q[k] : 0.5;
      pos.push_back(kind == 1 && k == n - 1 ? std::nan("") : (kind >= 2 ? base + 50.0 : base));
      vel.push_back(k < n ? cmd[k] : 0.0);
    }
    const auto wall = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count() -
                      (kind == 3 ? 1000000000LL : 0LL);
    sensor_msgs_msg_dds__JointState_ js{};
    js.header.stamp.sec = static_cast<std::int32_t>(wall / 1000000000);
    js.header.stamp.nanosec = static_cast<std::uint32_t>(wall % 1000000000);
    char frame[1] = {0};
    js.header.frame_id = frame;
    const auto len = static_cast<std::uint32_t>(names.size());
    js.name = {len, len, const_cast<char**>(names.data()), false};
    const std::uint32_t n_pos = kind == 4 ? len - 1 : len;  // a position left off the end
    js.position = {n_pos, n_pos, pos.data(), false};
    js.velocity = {len, len, vel.data(), false};
    js.effort = {0, 0, nullptr, false};
    if (dds_write(js_w, &js) >= 0) {
      ++sent;
      sent_nan += kind == 1;
      sent_missing += kind == 2;
      sent_old += kind == 3;
      sent_short += kind == 4;
    }
  }
  if (!summary.empty()) {
    std::ofstream f(summary);
    f.precision(17);  // exact doubles: compared with what the ROS 2 peer decoded
    f << "commands " << commands << "\nbad_commands " << bad_commands << "\nsent " << sent << "\nsent_nan " << sent_nan
      << "\nsent_missing " << sent_missing << "\nsent_old " << sent_old << "\nsent_short " << sent_short
      << "\ngripper_msgs " << gripper_msgs
      << "\nlast_gripper " << (last_gripper ? 1 : 0) << "\nlast_command";
    for (double c : cmd) f << ' ' << c;
    f << "\nq";
    for (double x : q) f << ' ' << x;
    f << '\n';
  }
  dds_delete(pp);
  return 0;
}
