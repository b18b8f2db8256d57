// A ROS 2 haptic device driver stand-in for the tests of the ros2 master device (tests/ros2):
// a separate process on the rosidl-generated ROS 2 types (nudge::ros2_msgs), publishing what
// forcedimension_ros2's broadcasters publish and taking the force command:
//   - at --rate-hz: geometry_msgs/PoseStamped on rt/fd/ee_pose (--pose px,py,pz,qw,qx,qy,qz),
//     geometry_msgs/TwistStamped on rt/fd/ee_twist (--twist vx,vy,vz,wx,wy,wz) and
//     sensor_msgs/Joy on rt/fd/buttons (--buttons b0,b1,...), stamped with the system clock;
//   - takes geometry_msgs/WrenchStamped (--wrench-type wrench) or std_msgs/Float64MultiArray
//     (array) on --wrench-topic, keeps the newest;
//   - --pose-topic (DDS name, default rt/fd/ee_pose) and --frame-id (default fd_base): the
//     pose's topic and header.frame_id (a tracker for the ros2 object source's loop test);
//   - SIGUSR1: stops publishing (the driver went silent); SIGTERM/SIGINT: writes --summary
//     (counts, the newest wrench, the largest force taken) and exits. Exits by itself after --max-run-s.
// QoS as rclcpp's default publishers and subscriptions: reliable, volatile (depth 1 here).
#include <dds/dds.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "geometry_msgs/msg/PoseStamped.h"
#include "geometry_msgs/msg/TwistStamped.h"
#include "geometry_msgs/msg/WrenchStamped.h"
#include "nudge/net/transport.hpp"
#include "sensor_msgs/msg/Joy.h"
#include "std_msgs/msg/Float64MultiArray.h"

namespace {

volatile std::sig_atomic_t g_silent = 0, g_stop = 0;
void on_usr1(int) { g_silent = 1; }
void on_term(int) { g_stop = 1; }

std::vector<double> numbers(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');)
    if (!t.empty()) out.push_back(std::stod(t));
  return out;
}

dds_entity_t check(dds_entity_t e, const char* what) {
  if (e < 0) {
    std::fprintf(stderr, "haptic standin: %s: %s\n", what, dds_strretcode(e));
    std::exit(2);
  }
  return e;
}

std::string g_frame_id = "fd_base";

void stamp(std_msgs_msg_dds__Header_& h) {
  const auto ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  h.stamp.sec = static_cast<std::int32_t>(ns / 1000000000);
  h.stamp.nanosec = static_cast<std::uint32_t>(ns % 1000000000);
  h.frame_id = g_frame_id.data();
}

}  // namespace

int main(int argc, char** argv) {
  std::uint32_t domain = 0;
  std::string iface, partition, summary, wrench_type = "wrench", wrench_topic = "rt/fd/wrench_command",
              pose_topic = "rt/fd/ee_pose";
  std::vector<double> pose = {0, 0, 0, 1, 0, 0, 0}, twist(6, 0.0), buttons_d;
  double rate_hz = 200.0, max_run_s = 30.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--domain")
      domain = static_cast<std::uint32_t>(std::stoul(v));
    else if (k == "--iface")
      iface = v;
    else if (k == "--partition")
      partition = v;
    else if (k == "--pose")
      pose = numbers(v);
    else if (k == "--twist")
      twist = numbers(v);
    else if (k == "--buttons")
      buttons_d = numbers(v);
    else if (k == "--wrench-type")
      wrench_type = v;
    else if (k == "--wrench-topic")
      wrench_topic = v;
    else if (k == "--rate-hz")
      rate_hz = std::stod(v);
    else if (k == "--max-run-s")
      max_run_s = std::stod(v);
    else if (k == "--pose-topic")
      pose_topic = v;
    else if (k == "--frame-id")
      g_frame_id = v;
    else if (k == "--summary")
      summary = v;
    else {
      std::fprintf(stderr, "haptic standin: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  if (pose.size() != 7 || twist.size() != 6 || (wrench_type != "wrench" && wrench_type != "array")) {
    std::fprintf(stderr, "haptic standin: --pose needs 7 numbers, --twist 6, --wrench-type wrench|array\n");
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
  dds_qos_t* pq = dds_create_qos();
  const char* part = partition.c_str();
  if (!partition.empty()) dds_qset_partition(pq, 1, &part);
  const dds_entity_t pub = check(dds_create_publisher(pp, pq, nullptr), "publisher");
  const dds_entity_t sub = check(dds_create_subscriber(pp, pq, nullptr), "subscriber");
  dds_delete_qos(pq);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(1));  // 1 ms: see ros2_control_standin.cpp
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  auto writer = [&](const dds_topic_descriptor_t* d, const char* name) {
    return check(dds_create_writer(pub, check(dds_create_topic(pp, d, name, q, nullptr), "topic"), q, nullptr),
                 "writer");
  };
  const dds_entity_t pose_w = writer(&geometry_msgs_msg_dds__PoseStamped__desc, pose_topic.c_str());
  const dds_entity_t twist_w = writer(&geometry_msgs_msg_dds__TwistStamped__desc, "rt/fd/ee_twist");
  const dds_entity_t joy_w = writer(&sensor_msgs_msg_dds__Joy__desc, "rt/fd/buttons");
  const bool array = wrench_type == "array";
  const dds_topic_descriptor_t* wd =
      array ? &std_msgs_msg_dds__Float64MultiArray__desc : &geometry_msgs_msg_dds__WrenchStamped__desc;
  const dds_entity_t wrench_r = check(
      dds_create_reader(sub, check(dds_create_topic(pp, wd, wrench_topic.c_str(), q, nullptr), "topic"), q, nullptr),
      "reader");
  dds_delete_qos(q);

  std::vector<std::int32_t> buttons;
  for (double b : buttons_d) buttons.push_back(static_cast<std::int32_t>(b));
  long sent = 0, wrenches = 0, bad_wrenches = 0;
  double last[6] = {0, 0, 0, 0, 0, 0};
  double max_force_N = 0.0, max_torque_Nm = 0.0;  // largest |f|, |τ| taken
  std::string last_frame;
  const auto t0 = std::chrono::steady_clock::now();
  auto next = t0;
  const auto period =
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  while (!g_stop && std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(max_run_s)) {
    next += period;
    std::this_thread::sleep_until(next);
    for (;;) {  // the newest wrench command
      dds_sample_info_t info;
      if (array) {
        std_msgs_msg_dds__Float64MultiArray_ m{};
        void* p = &m;
        if (dds_take(wrench_r, &p, &info, 1, 1) <= 0) break;
        if (info.valid_data && m.data._length == 6) {
          for (int i = 0; i < 6; ++i) last[i] = m.data._buffer[i];
          ++wrenches;
        } else if (info.valid_data) {
          ++bad_wrenches;
        }
        dds_sample_free(&m, wd, DDS_FREE_CONTENTS);
      } else {
        geometry_msgs_msg_dds__WrenchStamped_ m{};
        void* p = &m;
        if (dds_take(wrench_r, &p, &info, 1, 1) <= 0) break;
        if (info.valid_data) {
          const auto& w = m.wrench;
          const double v[6] = {w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z};
          for (int i = 0; i < 6; ++i) last[i] = v[i];
          last_frame = m.header.frame_id != nullptr ? m.header.frame_id : "";
          ++wrenches;
        }
        dds_sample_free(&m, wd, DDS_FREE_CONTENTS);
      }
    }
    max_force_N = std::max(max_force_N, std::sqrt(last[0] * last[0] + last[1] * last[1] + last[2] * last[2]));
    max_torque_Nm = std::max(max_torque_Nm, std::sqrt(last[3] * last[3] + last[4] * last[4] + last[5] * last[5]));
    if (g_silent) continue;
    geometry_msgs_msg_dds__PoseStamped_ ps{};
    stamp(ps.header);
    ps.pose.position = {pose[0], pose[1], pose[2]};
    ps.pose.orientation = {pose[4], pose[5], pose[6], pose[3]};  // geometry_msgs: x y z w
    geometry_msgs_msg_dds__TwistStamped_ ts{};
    ts.header = ps.header;
    ts.twist.linear = {twist[0], twist[1], twist[2]};
    ts.twist.angular = {twist[3], twist[4], twist[5]};
    sensor_msgs_msg_dds__Joy_ joy{};
    joy.header = ps.header;
    joy.axes = {0, 0, nullptr, false};
    const auto nb = static_cast<std::uint32_t>(buttons.size());
    joy.buttons = {nb, nb, buttons.data(), false};
    if (dds_write(pose_w, &ps) >= 0 && dds_write(twist_w, &ts) >= 0 && dds_write(joy_w, &joy) >= 0) ++sent;
  }
  if (!summary.empty()) {
    std::ofstream f(summary);
    f.precision(17);
    f << "sent " << sent << "\nwrenches " << wrenches << "\nbad_wrenches " << bad_wrenches << "\nlast_wrench";
    for (double v : last) f << ' ' << v;
    f << "\nframe_is_fd_base " << (last_frame == "fd_base" ? 1 : 0) << "\nmax_force_N " << max_force_N
      << "\nmax_torque_Nm " << max_torque_Nm << '\n';
  }
  dds_delete(pp);
  return 0;
}
