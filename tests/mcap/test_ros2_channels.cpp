// The ROS 2 channels (nudge/mcap/ros2_channels.hpp): their ros2msg schemas are the .msg files
// of third_party/ros2_interfaces with the nested types appended as ros2 bag writes them, and
// every encoder's CDR bytes, recorded through the Recorder, are decoded by Foxglove's ROS 2
// stack (tests/mcap/reader: @foxglove/rosmsg + @foxglove/rosmsg2-serialization, which nudge
// did not write) back to every field of the records, and re-encoded by it to the same bytes.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "mcap_test_util.hpp"
#include "nudge/mcap/ros2_channels.hpp"

using namespace nudge::mcap;

namespace {

std::string msg_file(const std::string& pkg, const std::string& name) {
  std::ifstream f(std::string(NUDGE_SOURCE_DIR) + "/third_party/ros2_interfaces/" + pkg + "/msg/" + name + ".msg");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

std::vector<std::string> joint_names() { return {"shoulder", "upper_arm", "elbow", "wrist_1", "wrist_2", "wrist_3"}; }

constexpr std::int64_t kOffsetNs = 1'700'000'000'000'000'000;  // epoch 2023-11-14

// Every field distinct and tick-dependent.
TickRecord record(std::uint64_t k) {
  TickRecord r;
  const double s = static_cast<double>(k);
  r.tick = 100 + k;
  r.t_ns = 5'000'000'000 + static_cast<std::int64_t>(k) * 1'000'000 + 123;
  r.period_ns = 1'000'000 + static_cast<std::int64_t>(k);
  r.compute_ns = 20'000 + static_cast<std::int64_t>(k);
  r.mode = static_cast<std::uint8_t>(2 + k);
  r.step_result = static_cast<std::uint8_t>(1 + k);
  r.slave_status = static_cast<std::uint8_t>(k % 3);
  r.task_status = static_cast<std::uint8_t>(k % 2);
  r.guard_flags = 0x10u + static_cast<std::uint32_t>(k);
  r.n_joints = 6;
  r.operator_dof = 4;
  for (int i = 0; i < nudge::kMaxDof; ++i) {
    r.q_rad[i] = 0.1 * i + s;
    r.qd_rad_s[i] = -0.01 * i - s;
    r.qd_command_rad_s[i] = 0.02 * i + 0.5 * s;
  }
  r.master_p_m = {0.01 + s, 0.02, 0.03};
  const double a = 0.1 + 0.1 * s;  // about z
  r.master_q_wxyz = {std::cos(a / 2), 0.0, 0.0, std::sin(a / 2)};
  r.master_twist = {1 + s, 2, 3, 4, 5, 6 + s};
  r.master_wrench = {-1 - s, -2, -3, -0.4, -0.5, -0.6 - s};
  r.base_p_tool_m = {0.4, -0.1 - s, 0.3};
  r.base_q_tool_wxyz = {0.5, 0.5, -0.5, 0.5};
  r.base_p_object_m = {0.6 + s, 0.05, 0.02};
  r.base_q_object_wxyz = {std::cos(0.3), std::sin(0.3), 0.0, 0.0};
  r.lambda = {0.1, 0.2 + s, 0.3, 0.4, 0.0, 0.0};
  r.cues = {-0.1, -0.2, -0.3 - s, -0.4, 0.0, 0.0};
  r.cost_H = 0.75 + s;
  r.distance_m = 0.2 - 0.01 * s;
  r.gripper_opening_m = 0.08;
  r.energy_in_J = {1, 2, 3, 4, 5, 6 + s};
  r.energy_out_J = {0.5 + s, 1, 1.5, 2, 2.5, 3};
  r.close_gripper = static_cast<std::uint8_t>(k % 2);
  r.gripper_closed = 1;
  r.object_grasped = static_cast<std::uint8_t>(1 - k % 2);
  r.table_contact = 1;
  return r;
}

void expect_stamp(const nlohmann::json& header, const TickRecord& r, const std::string& frame) {
  const std::int64_t t = r.t_ns + kOffsetNs;
  EXPECT_EQ(header["stamp"]["sec"].get<std::int64_t>(), t / 1'000'000'000);
  EXPECT_EQ(header["stamp"]["nanosec"].get<std::int64_t>(), t % 1'000'000'000);
  EXPECT_EQ(header["frame_id"], frame);
}

void expect_pose(const nlohmann::json& pose, const std::array<double, 3>& p, const std::array<double, 4>& q_wxyz) {
  EXPECT_DOUBLE_EQ(pose["position"]["x"].get<double>(), p[0]);
  EXPECT_DOUBLE_EQ(pose["position"]["y"].get<double>(), p[1]);
  EXPECT_DOUBLE_EQ(pose["position"]["z"].get<double>(), p[2]);
  EXPECT_DOUBLE_EQ(pose["orientation"]["w"].get<double>(), q_wxyz[0]);
  EXPECT_DOUBLE_EQ(pose["orientation"]["x"].get<double>(), q_wxyz[1]);
  EXPECT_DOUBLE_EQ(pose["orientation"]["y"].get<double>(), q_wxyz[2]);
  EXPECT_DOUBLE_EQ(pose["orientation"]["z"].get<double>(), q_wxyz[3]);
}

void expect_vec3(const nlohmann::json& v, const double* e) {
  EXPECT_DOUBLE_EQ(v["x"].get<double>(), e[0]);
  EXPECT_DOUBLE_EQ(v["y"].get<double>(), e[1]);
  EXPECT_DOUBLE_EQ(v["z"].get<double>(), e[2]);
}

// A decoded geometry_msgs/TransformStamped: parent_T_child at the record's stamp.
void expect_transform(const nlohmann::json& t, const TickRecord& r, const std::string& parent, const std::string& child,
                      const std::array<double, 3>& parent_p_child, const std::array<double, 4>& parent_q_child_wxyz) {
  expect_stamp(t["header"], r, parent);
  EXPECT_EQ(t["child_frame_id"], child);
  expect_vec3(t["transform"]["translation"], parent_p_child.data());
  const auto& q = t["transform"]["rotation"];
  EXPECT_DOUBLE_EQ(q["w"].get<double>(), parent_q_child_wxyz[0]);
  EXPECT_DOUBLE_EQ(q["x"].get<double>(), parent_q_child_wxyz[1]);
  EXPECT_DOUBLE_EQ(q["y"].get<double>(), parent_q_child_wxyz[2]);
  EXPECT_DOUBLE_EQ(q["z"].get<double>(), parent_q_child_wxyz[3]);
}

void expect_array(const nlohmann::json& v, const double* e, std::size_t n) {
  ASSERT_EQ(v.size(), n);
  for (std::size_t i = 0; i < n; ++i) EXPECT_DOUBLE_EQ(v[i].get<double>(), e[i]) << "entry " << i;
}

}  // namespace

TEST(McapRos2, SchemasAreTheMsgFilesWithTheirDependencies) {
  const std::string sep = "\n" + std::string(80, '=') + "\n";
  // The type's own .msg file, then each dependency once after the separator.
  const auto expect_schema = [&](const std::string& pkg, const std::string& name,
                                 const std::vector<std::pair<std::string, std::string>>& deps) {
    SCOPED_TRACE(pkg + "/" + name);
    const std::string s = ros2msg_schema(pkg + "/msg/" + name);
    const std::string own = msg_file(pkg, name);
    ASSERT_FALSE(own.empty());
    EXPECT_EQ(s.substr(0, own.size()), own);
    EXPECT_EQ(count(s, sep), deps.size());
    for (const auto& [dep_pkg, dep_name] : deps) {
      const std::string block = sep + "MSG: " + dep_pkg + "/" + dep_name + "\n" + msg_file(dep_pkg, dep_name);
      EXPECT_EQ(count(s, block), 1u) << dep_pkg << "/" << dep_name;
    }
  };
  expect_schema("geometry_msgs", "PoseStamped",
                {{"std_msgs", "Header"},
                 {"builtin_interfaces", "Time"},
                 {"geometry_msgs", "Pose"},
                 {"geometry_msgs", "Point"},
                 {"geometry_msgs", "Quaternion"}});
  // tf2_msgs/TFMessage (from ros2/geometry2): TransformStamped[] and what that uses.
  ASSERT_EQ(msg_file("tf2_msgs", "TFMessage"), "geometry_msgs/TransformStamped[] transforms\n");
  expect_schema("tf2_msgs", "TFMessage",
                {{"geometry_msgs", "TransformStamped"},
                 {"std_msgs", "Header"},
                 {"builtin_interfaces", "Time"},
                 {"geometry_msgs", "Transform"},
                 {"geometry_msgs", "Vector3"},
                 {"geometry_msgs", "Quaternion"}});
  // Each dependency once, also when two fields use it (TwistStamped: Vector3 twice).
  EXPECT_EQ(count(ros2msg_schema("geometry_msgs/msg/TwistStamped"), "MSG: geometry_msgs/Vector3\n"), 1u);
  const std::string f = ros2msg_schema("std_msgs/Float64MultiArray");
  EXPECT_EQ(count(f, "MSG: std_msgs/MultiArrayLayout\n"), 1u);
  EXPECT_EQ(count(f, "MSG: std_msgs/MultiArrayDimension\n"), 1u);
  EXPECT_EQ(ros2msg_schema("std_msgs/msg/Bool"), msg_file("std_msgs", "Bool"));
  EXPECT_THROW(ros2msg_schema("nav_msgs/msg/Odometry"), std::invalid_argument);
  EXPECT_THROW(ros2msg_schema("PoseStamped"), std::invalid_argument);
}

TEST(McapRos2, ChannelsAreCdrWithRos2msgSchemas) {
  const auto channels = ros2_channels(joint_names());
  std::vector<std::string> topics;
  for (const auto& c : channels) {
    topics.push_back(c.topic);
    EXPECT_EQ(c.message_encoding, "cdr");
    EXPECT_EQ(c.schema_encoding, "ros2msg");
    EXPECT_EQ(c.schema_data, ros2msg_schema(c.schema_name));
    EXPECT_TRUE(c.topic == "/joint_states" || c.topic == "/tf" || c.topic.rfind("/nudge/", 0) == 0) << c.topic;
  }
  EXPECT_EQ(topics, (std::vector<std::string>{"/joint_states", "/nudge/joint_command", "/nudge/master/pose",
                                              "/nudge/master/twist", "/nudge/master/wrench", "/nudge/tool/pose",
                                              "/nudge/object/pose", "/nudge/guidance", "/tf"}));
  // The bytes of one message by hand: encapsulation CDR_LE, then header.stamp.sec at 4.
  TickRecord r = record(0);
  std::vector<std::uint8_t> out;
  ASSERT_TRUE(channels[2].encode(r, out));
  ASSERT_GE(out.size(), 12u);
  EXPECT_EQ(std::vector<std::uint8_t>(out.begin(), out.begin() + 4), (std::vector<std::uint8_t>{0, 1, 0, 0}));
  mcap_test::Cursor c{out.data(), out.size(), 4};
  EXPECT_EQ(c.u32(), 5u);    // sec of t_ns = 5.000000123 s
  EXPECT_EQ(c.u32(), 123u);  // nanosec
  EXPECT_EQ(c.str(), std::string("master\0", 7));
  // Pose at the next multiple of 8 after the 4-byte header: 4 + 8 + 4 + 7 = 23 -> 28.
  EXPECT_EQ(out.size(), 28u + 7 * 8);

  EXPECT_THROW(ros2_channels({}), std::invalid_argument);
  EXPECT_THROW(ros2_channels({"a", "b", "a"}), std::invalid_argument);
  EXPECT_THROW(ros2_channels({"a", ""}), std::invalid_argument);
  EXPECT_THROW(ros2_channels(std::vector<std::string>(8, "j")), std::invalid_argument);
  Ros2ChannelOptions bad;
  bad.guidance_unavailable = {"lambda_0", "no_such_field"};
  EXPECT_THROW(ros2_channels(joint_names(), bad), std::invalid_argument);
}

// The options for sources without every field (trial logs): the two trial channels, an
// empty JointState.velocity, the unavailable guidance fields NaN and listed, nothing else
// touched. Decoded end to end by the export test (tests/mcap/test_export.cpp).
TEST(McapRos2, TrialOptionsAddTheTrialChannelsAndMarkWhatIsMissing) {
  Ros2ChannelOptions o;
  o.trial = true;
  o.joint_velocity = false;
  o.guidance_unavailable = {"mode", "compute_s"};
  const auto channels = ros2_channels(joint_names(), o, {{"phases", "a,b"}});
  ASSERT_EQ(channels.size(), 11u);
  EXPECT_EQ(channels[8].topic, "/tf");
  EXPECT_EQ(channels[9].topic, "/nudge/operator/hand_wrench");
  EXPECT_EQ(channels[9].schema_name, "geometry_msgs/msg/WrenchStamped");
  EXPECT_EQ(channels[10].topic, "/nudge/trial");
  EXPECT_EQ(channels[10].metadata.at("fields"), "phase,event,clutch,task_error_rad");
  EXPECT_EQ(channels[10].metadata.at("phases"), "a,b");
  EXPECT_EQ(channels[7].metadata.at("unavailable"), "mode,compute_s");
  TickRecord r = record(0);
  std::vector<std::uint8_t> with, without;
  ASSERT_TRUE(ros2_channels(joint_names())[0].encode(r, with));
  ASSERT_TRUE(channels[0].encode(r, without));
  // The six velocities (48 bytes) less the alignment padding they moved; the export test
  // decodes the empty array with Foxglove's reader.
  EXPECT_GE(with.size(), without.size() + 8 * joint_names().size() - 8);
}

TEST(McapRos2, EveryFieldDecodesWithFoxglovesRos2Reader) {
  if (!mcap_test::have_reader()) GTEST_SKIP() << "needs node and `npm ci` in tests/mcap/reader (scripts/setup.sh)";
  const auto dir = mcap_test::scratch_dir("ros2");
  const auto file = dir / "ros2.mcap";
  constexpr int kRecords = 3;
  RecorderOptions opt;
  opt.time_offset_ns = kOffsetNs;
  Ros2ChannelOptions ro;
  ro.stamp_offset_ns = kOffsetNs;
  {
    Recorder rec(file, ros2_channels(joint_names(), ro), opt);
    for (int k = 0; k < kRecords; ++k) ASSERT_TRUE(rec.push(record(k)));
    const auto rep = rec.close();
    EXPECT_EQ(rep.written, static_cast<std::uint64_t>(kRecords));
  }
  const auto j = mcap_test::read_with_mcap_core(file, "--decode 10");
  ASSERT_EQ(j["decoded"].size(), 9u) << j.dump();
  for (const auto& [topic, c] : j["cdr"].items()) {
    EXPECT_EQ(c["decoded"], kRecords) << topic;
    EXPECT_EQ(c["reencoded_differs"], 0) << topic << ": Foxglove's MessageWriter writes other bytes";
    EXPECT_EQ(c["first_bytes"].get<std::string>().substr(0, 8), "00010000") << topic;
  }
  EXPECT_EQ(j["channels"]["/joint_states"]["schema"], "sensor_msgs/msg/JointState");
  EXPECT_EQ(j["channels"]["/nudge/master/twist"]["schema"], "geometry_msgs/msg/TwistStamped");
  EXPECT_EQ(j["channels"]["/nudge/master/wrench"]["schema"], "geometry_msgs/msg/WrenchStamped");
  EXPECT_EQ(j["channels"]["/nudge/tool/pose"]["schema"], "geometry_msgs/msg/PoseStamped");
  EXPECT_EQ(j["channels"]["/nudge/guidance"]["schema"], "std_msgs/msg/Float64MultiArray");
  EXPECT_EQ(j["channels"]["/tf"]["schema"], "tf2_msgs/msg/TFMessage");
  const std::string fields = j["channels"]["/nudge/guidance"]["metadata"]["fields"];
  EXPECT_EQ(count(fields, ",") + 1, kGuidanceFields.size());
  EXPECT_EQ(fields.substr(0, 9), "lambda_0,");

  for (int k = 0; k < kRecords; ++k) {
    SCOPED_TRACE("record " + std::to_string(k));
    const TickRecord r = record(k);
    const auto msg = [&](const std::string& topic) -> const nlohmann::json& {
      const auto& d = j["decoded"][topic][k];
      EXPECT_EQ(d["log_ns"], std::to_string(r.t_ns + kOffsetNs)) << topic;
      return d["msg"];
    };
    const auto& js = msg("/joint_states");
    expect_stamp(js["header"], r, "");
    EXPECT_EQ(js["name"].get<std::vector<std::string>>(), joint_names());
    expect_array(js["position"], r.q_rad.data(), 6);
    expect_array(js["velocity"], r.qd_rad_s.data(), 6);
    EXPECT_TRUE(js["effort"].empty());

    const auto& cmd = msg("/nudge/joint_command");
    ASSERT_EQ(cmd["layout"]["dim"].size(), 1u);
    EXPECT_EQ(cmd["layout"]["dim"][0]["label"], "joints");
    EXPECT_EQ(cmd["layout"]["dim"][0]["size"], 6);
    EXPECT_EQ(cmd["layout"]["dim"][0]["stride"], 6);
    EXPECT_EQ(cmd["layout"]["data_offset"], 0);
    expect_array(cmd["data"], r.qd_command_rad_s.data(), 6);

    const auto& mp = msg("/nudge/master/pose");
    expect_stamp(mp["header"], r, "master");
    expect_pose(mp["pose"], r.master_p_m, r.master_q_wxyz);
    const auto& mt = msg("/nudge/master/twist");
    expect_stamp(mt["header"], r, "master");
    expect_vec3(mt["twist"]["linear"], r.master_twist.data());
    expect_vec3(mt["twist"]["angular"], r.master_twist.data() + 3);
    const auto& mw = msg("/nudge/master/wrench");
    expect_stamp(mw["header"], r, "master");
    expect_vec3(mw["wrench"]["force"], r.master_wrench.data());
    expect_vec3(mw["wrench"]["torque"], r.master_wrench.data() + 3);
    const auto& tool = msg("/nudge/tool/pose");
    expect_stamp(tool["header"], r, "base");
    expect_pose(tool["pose"], r.base_p_tool_m, r.base_q_tool_wxyz);
    const auto& obj = msg("/nudge/object/pose");
    expect_stamp(obj["header"], r, "base");
    expect_pose(obj["pose"], r.base_p_object_m, r.base_q_object_wxyz);
    const auto& tf = msg("/tf")["transforms"];
    ASSERT_EQ(tf.size(), 2u);
    expect_transform(tf[0], r, "base", "tool", r.base_p_tool_m, r.base_q_tool_wxyz);
    expect_transform(tf[1], r, "base", "object", r.base_p_object_m, r.base_q_object_wxyz);

    const auto& g = msg("/nudge/guidance");
    ASSERT_EQ(g["layout"]["dim"].size(), 1u);
    EXPECT_EQ(g["layout"]["dim"][0]["label"], "guidance");
    EXPECT_EQ(g["layout"]["dim"][0]["size"], kGuidanceFields.size());
    ASSERT_EQ(g["data"].size(), kGuidanceFields.size());
    const auto field = [&](std::string_view name) {
      const auto it = std::find(kGuidanceFields.begin(), kGuidanceFields.end(), name);
      EXPECT_NE(it, kGuidanceFields.end()) << name;
      return g["data"][static_cast<std::size_t>(it - kGuidanceFields.begin())].get<double>();
    };
    for (int i = 0; i < 6; ++i) {
      const auto a = static_cast<std::size_t>(i);
      EXPECT_DOUBLE_EQ(field("lambda_" + std::to_string(i)), r.lambda[a]);
      EXPECT_DOUBLE_EQ(field("cue_" + std::to_string(i)), r.cues[a]);
      EXPECT_DOUBLE_EQ(field("energy_in_J_" + std::to_string(i)), r.energy_in_J[a]);
      EXPECT_DOUBLE_EQ(field("energy_out_J_" + std::to_string(i)), r.energy_out_J[a]);
    }
    EXPECT_DOUBLE_EQ(field("cost_H"), r.cost_H);
    EXPECT_EQ(field("operator_dof"), r.operator_dof);
    EXPECT_EQ(field("mode"), r.mode);
    EXPECT_EQ(field("step_result"), r.step_result);
    EXPECT_EQ(field("slave_status"), r.slave_status);
    EXPECT_EQ(field("task_status"), r.task_status);
    EXPECT_EQ(field("guard_flags"), r.guard_flags);
    EXPECT_DOUBLE_EQ(field("distance_m"), r.distance_m);
    EXPECT_DOUBLE_EQ(field("gripper_opening_m"), r.gripper_opening_m);
    EXPECT_EQ(field("close_gripper"), r.close_gripper);
    EXPECT_EQ(field("gripper_closed"), r.gripper_closed);
    EXPECT_EQ(field("object_grasped"), r.object_grasped);
    EXPECT_EQ(field("table_contact"), r.table_contact);
    EXPECT_EQ(field("tick"), static_cast<double>(r.tick));
    EXPECT_DOUBLE_EQ(field("period_s"), static_cast<double>(r.period_ns) * 1e-9);
    EXPECT_DOUBLE_EQ(field("compute_s"), static_cast<double>(r.compute_ns) * 1e-9);
    EXPECT_EQ(field("n_joints"), r.n_joints);
  }
  std::filesystem::remove_all(dir);
}

// /tf leaves out a transform with a NaN or infinite entry (the trial logs have no object
// orientation), so that a viewer never gets a NaN pose; the frame names are the options'.
TEST(McapRos2, TfLeavesOutTransformsThatAreNotFinite) {
  if (!mcap_test::have_reader()) GTEST_SKIP() << "needs node and `npm ci` in tests/mcap/reader (scripts/setup.sh)";
  const auto dir = mcap_test::scratch_dir("ros2_tf");
  const auto file = dir / "tf.mcap";
  RecorderOptions opt;
  opt.time_offset_ns = kOffsetNs;
  Ros2ChannelOptions ro;
  ro.stamp_offset_ns = kOffsetNs;
  ro.base_frame_id = "world";
  ro.tool_frame_id = "gripper";
  ro.object_frame_id = "block";
  std::vector<RecordChannel> tf_only;
  for (auto& c : ros2_channels(joint_names(), ro))
    if (c.topic == "/tf") tf_only.push_back(std::move(c));
  ASSERT_EQ(tf_only.size(), 1u);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  std::vector<TickRecord> records = {record(0), record(1), record(2), record(3)};
  records[1].base_q_object_wxyz = {nan, nan, nan, nan};  // as nudge export fills it
  records[2].base_p_tool_m[1] = inf;
  records[2].base_p_object_m[2] = nan;
  records[3].base_q_tool_wxyz[0] = nan;  // the tool only: the object stays
  {
    Recorder rec(file, tf_only, opt);
    for (const auto& r : records) ASSERT_TRUE(rec.push(r));
    EXPECT_EQ(rec.close().written, records.size());
  }
  const auto j = mcap_test::read_with_mcap_core(file, "--decode 10");
  EXPECT_EQ(j["cdr"]["/tf"]["decoded"], 4);
  EXPECT_EQ(j["cdr"]["/tf"]["reencoded_differs"], 0);
  const auto& d = j["decoded"]["/tf"];
  ASSERT_EQ(d.size(), 4u) << j.dump();
  ASSERT_EQ(d[0]["msg"]["transforms"].size(), 2u);
  expect_transform(d[0]["msg"]["transforms"][0], records[0], "world", "gripper", records[0].base_p_tool_m,
                   records[0].base_q_tool_wxyz);
  expect_transform(d[0]["msg"]["transforms"][1], records[0], "world", "block", records[0].base_p_object_m,
                   records[0].base_q_object_wxyz);
  ASSERT_EQ(d[1]["msg"]["transforms"].size(), 1u);
  expect_transform(d[1]["msg"]["transforms"][0], records[1], "world", "gripper", records[1].base_p_tool_m,
                   records[1].base_q_tool_wxyz);
  EXPECT_EQ(d[2]["msg"]["transforms"].size(), 0u);
  ASSERT_EQ(d[3]["msg"]["transforms"].size(), 1u);
  expect_transform(d[3]["msg"]["transforms"][0], records[3], "world", "block", records[3].base_p_object_m,
                   records[3].base_q_object_wxyz);
  std::filesystem::remove_all(dir);
}

TEST(McapRos2, ARecordWithAnotherJointCountFailsTheRecording) {
  const auto dir = mcap_test::scratch_dir("ros2_n");
  Recorder rec(dir / "n.mcap", ros2_channels(joint_names()));
  TickRecord r = record(0);
  r.n_joints = 7;
  ASSERT_TRUE(rec.push(r));
  try {
    rec.close();
    ADD_FAILURE() << "close() did not throw";
  } catch (const WriteError& e) {
    EXPECT_NE(std::string(e.what()).find("7 joints"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}
