#include "nudge/mcap/ros2_channels.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <set>
#include <stdexcept>

#include "ros2_msg_defs.hpp"

namespace nudge::mcap {
namespace {

static_assert(std::endian::native == std::endian::little, "the CDR writer writes the host's bytes as little-endian");

// ---------------------------------------------------------------------------------------
// Schemas: the embedded .msg texts and the types their fields name.

// "pkg/msg/Name" or "pkg/Name" -> "pkg/Name".
std::string normalize_type(std::string_view type) {
  const auto first = type.find('/');
  const auto last = type.rfind('/');
  if (first == std::string_view::npos || first == 0 || last + 1 >= type.size())
    throw std::invalid_argument("ros2msg: '" + std::string(type) + "' is not a pkg/Name type");
  if (first != last && type.substr(first, last - first) != "/msg")
    throw std::invalid_argument("ros2msg: '" + std::string(type) + "' is not a pkg/msg/Name type");
  return std::string(type.substr(0, first)) + "/" + std::string(type.substr(last + 1));
}

std::string_view definition(const std::string& type) {
  for (const auto& d : detail::msg_definitions())
    if (d.type == type) return d.text;
  throw std::invalid_argument("ros2msg: no definition of " + type + " in third_party/ros2_interfaces");
}

bool is_primitive(std::string_view t) {
  static constexpr std::string_view kPrimitives[] = {"bool",   "byte",  "char",   "float32", "float64",
                                                     "int8",   "uint8", "int16",  "uint16",  "int32",
                                                     "uint32", "int64", "uint64", "string",  "wstring"};
  return std::find(std::begin(kPrimitives), std::end(kPrimitives), t) != std::end(kPrimitives);
}

// The non-primitive field types of a .msg text, as pkg/Name, in field order.
std::vector<std::string> field_types(std::string_view text, std::string_view package) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    auto end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string_view::npos) continue;
    line = line.substr(b);
    std::string_view type = line.substr(0, line.find_first_of(" \t"));
    type = type.substr(0, type.find_first_of("[<"));  // float64[], Point[3], string<=10
    if (is_primitive(type)) continue;
    out.push_back(type.find('/') == std::string_view::npos ? std::string(package) + "/" + std::string(type)
                                                           : normalize_type(type));
  }
  return out;
}

void collect_dependencies(const std::string& type, std::vector<std::string>& order, std::set<std::string>& seen) {
  const std::string package = type.substr(0, type.find('/'));
  for (const auto& dep : field_types(definition(type), package)) {
    if (!seen.insert(dep).second) continue;
    order.push_back(dep);
    collect_dependencies(dep, order, seen);
  }
}

// ---------------------------------------------------------------------------------------
// CDR (XCDR1, little-endian): primitives aligned to their size (at most 8) from the end of
// the 4-byte encapsulation header; strings as uint32 length (with the NUL), bytes, NUL;
// sequences as uint32 count, elements.
class CdrWriter {
 public:
  explicit CdrWriter(std::vector<std::uint8_t>& out) : out_(out) {
    out_.assign(4, 0);
    out_[1] = 0x01;  // 00 01: CDR_LE; 00 00: options
  }
  void u32(std::uint32_t v) { put(&v, 4); }
  void i32(std::int32_t v) { put(&v, 4); }
  void f64(double v) { put(&v, 8); }
  void str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    out_.insert(out_.end(), s.begin(), s.end());
    out_.push_back(0);
  }
  void f64s(const double* v, std::size_t n) {
    u32(static_cast<std::uint32_t>(n));
    for (std::size_t i = 0; i < n; ++i) f64(v[i]);
  }
  void stamp(std::int64_t t_ns) {  // builtin_interfaces/Time: int32 sec, uint32 nanosec
    std::int64_t sec = t_ns / 1'000'000'000, nsec = t_ns % 1'000'000'000;
    if (nsec < 0) {
      nsec += 1'000'000'000;
      --sec;
    }
    i32(static_cast<std::int32_t>(sec));
    u32(static_cast<std::uint32_t>(nsec));
  }
  void header(std::int64_t t_ns, std::string_view frame_id) {
    stamp(t_ns);
    str(frame_id);
  }
  void vec3(const double* v) {
    for (int i = 0; i < 3; ++i) f64(v[i]);
  }
  // geometry_msgs/Pose (Point, Quaternion) and geometry_msgs/Transform (Vector3, Quaternion)
  // have the same layout: seven float64.
  void pose(const std::array<double, 3>& p, const std::array<double, 4>& q_wxyz) {
    vec3(p.data());
    f64(q_wxyz[1]);  // geometry_msgs/Quaternion: x y z w
    f64(q_wxyz[2]);
    f64(q_wxyz[3]);
    f64(q_wxyz[0]);
  }
  // geometry_msgs/TransformStamped: parent_T_child (header.frame_id = parent).
  void transform_stamped(std::int64_t t_ns, std::string_view parent, std::string_view child,
                         const std::array<double, 3>& parent_p_child, const std::array<double, 4>& parent_q_child_wxyz) {
    header(t_ns, parent);
    str(child);
    pose(parent_p_child, parent_q_child_wxyz);
  }
  // std_msgs/Float64MultiArray with one dimension.
  void multi_array(std::string_view label, const double* v, std::size_t n) {
    u32(1);  // layout.dim: one MultiArrayDimension
    str(label);
    u32(static_cast<std::uint32_t>(n));  // size
    u32(static_cast<std::uint32_t>(n));  // stride
    u32(0);                              // data_offset
    f64s(v, n);
  }

 private:
  void put(const void* p, std::size_t n) {
    while ((out_.size() - 4) % n != 0) out_.push_back(0);
    const auto* b = static_cast<const std::uint8_t*>(p);
    out_.insert(out_.end(), b, b + n);
  }
  std::vector<std::uint8_t>& out_;
};

RecordChannel channel(std::string topic, std::string_view type,
                      std::function<void(const TickRecord&, CdrWriter&)> encode) {
  RecordChannel c;
  c.topic = std::move(topic);
  c.message_encoding = "cdr";
  c.schema_name = std::string(type);
  c.schema_encoding = "ros2msg";
  c.schema_data = ros2msg_schema(type);
  c.encode = [encode = std::move(encode)](const TickRecord& r, std::vector<std::uint8_t>& out) {
    CdrWriter w(out);
    encode(r, w);
    return true;
  };
  return c;
}

}  // namespace

std::string ros2msg_schema(std::string_view type) {
  const std::string root = normalize_type(type);
  std::string out(definition(root));
  std::vector<std::string> deps;
  std::set<std::string> seen{root};
  collect_dependencies(root, deps, seen);
  for (const auto& d : deps) {
    if (!out.empty() && out.back() != '\n') out += '\n';
    out += std::string(80, '=') + "\nMSG: " + d + "\n";
    out += definition(d);
  }
  return out;
}

static_assert(kGuidanceFields.size() <= 64, "TickRecord::guidance_unavailable has one bit per guidance field");

runtime::GuidanceValues guidance_values(const TickRecord& r) noexcept {
  runtime::GuidanceValues g;
  g.lambda = r.lambda;
  g.cues = r.cues;
  g.cost_H = r.cost_H;
  g.operator_dof = r.operator_dof;
  g.mode = r.mode;
  g.step_result = r.step_result;
  g.slave_status = r.slave_status;
  g.task_status = r.task_status;
  g.guard_flags = r.guard_flags;
  g.distance_m = r.distance_m;
  g.gripper_opening_m = r.gripper_opening_m;
  g.close_gripper = r.close_gripper;
  g.gripper_closed = r.gripper_closed;
  g.object_grasped = r.object_grasped;
  g.table_contact = r.table_contact;
  g.energy_in_J = r.energy_in_J;
  g.energy_out_J = r.energy_out_J;
  g.tick = static_cast<double>(r.tick);
  g.period_s = static_cast<double>(r.period_ns) * 1e-9;
  g.compute_s = static_cast<double>(r.compute_ns) * 1e-9;
  g.n_joints = r.n_joints;
  return g;
}

runtime::TfInput tf_input(const TickRecord& r) noexcept {
  runtime::TfInput in;
  in.base_p_tool = r.base_p_tool_m;
  in.base_q_tool_wxyz = r.base_q_tool_wxyz;
  in.base_p_object = r.base_p_object_m;
  in.base_q_object_wxyz = r.base_q_object_wxyz;
  return in;
}

std::vector<RecordChannel> ros2_channels(const std::vector<std::string>& joint_names, const Ros2ChannelOptions& o,
                                         const std::map<std::string, std::string>& trial_metadata) {
  if (joint_names.empty() || joint_names.size() > static_cast<std::size_t>(kMaxDof))
    throw std::invalid_argument("ros2_channels: 1.." + std::to_string(kMaxDof) + " joint names, got " +
                                std::to_string(joint_names.size()));
  for (std::size_t i = 0; i < joint_names.size(); ++i) {
    if (joint_names[i].empty()) throw std::invalid_argument("ros2_channels: empty joint name");
    for (std::size_t j = 0; j < i; ++j)
      if (joint_names[i] == joint_names[j])
        throw std::invalid_argument("ros2_channels: joint name '" + joint_names[i] + "' given twice");
  }
  const std::int64_t offset = o.stamp_offset_ns;
  const std::size_t n = joint_names.size();
  const bool joint_velocity = o.joint_velocity;
  // Guidance fields the source lacks: NaN, so that a plot shows a gap, never a made-up 0.
  std::array<bool, kGuidanceFields.size()> unavailable{};
  std::string unavailable_list;
  for (const auto& name : o.guidance_unavailable) {
    const auto it = std::find(kGuidanceFields.begin(), kGuidanceFields.end(), name);
    if (it == kGuidanceFields.end()) throw std::invalid_argument("ros2_channels: no guidance field '" + name + "'");
    unavailable[static_cast<std::size_t>(it - kGuidanceFields.begin())] = true;
    if (!unavailable_list.empty()) unavailable_list += ',';
    unavailable_list += name;
  }
  auto check_n = [n](const TickRecord& r) {
    if (r.n_joints != static_cast<std::int32_t>(n))
      throw std::runtime_error("ros2_channels: a record with " + std::to_string(r.n_joints) +
                               " joints, the robot has " + std::to_string(n));
  };
  std::vector<RecordChannel> out;
  out.push_back(channel("/joint_states", "sensor_msgs/msg/JointState", [=](const TickRecord& r, CdrWriter& w) {
    check_n(r);
    w.header(r.t_ns + offset, "");
    w.u32(static_cast<std::uint32_t>(n));
    for (const auto& name : joint_names) w.str(name);
    w.f64s(r.q_rad.data(), n);
    w.f64s(r.qd_rad_s.data(), joint_velocity ? n : 0);
    w.f64s(nullptr, 0);  // effort: not measured
  }));
  out.push_back(
      channel("/nudge/joint_command", "std_msgs/msg/Float64MultiArray", [=](const TickRecord& r, CdrWriter& w) {
        check_n(r);
        w.multi_array("joints", r.qd_command_rad_s.data(), n);
      }));
  const std::string master = o.master_frame_id, base = o.base_frame_id;
  out.push_back(channel("/nudge/master/pose", "geometry_msgs/msg/PoseStamped", [=](const TickRecord& r, CdrWriter& w) {
    w.header(r.t_ns + offset, master);
    w.pose(r.master_p_m, r.master_q_wxyz);
  }));
  out.push_back(
      channel("/nudge/master/twist", "geometry_msgs/msg/TwistStamped", [=](const TickRecord& r, CdrWriter& w) {
        w.header(r.t_ns + offset, master);
        w.vec3(r.master_twist.data());
        w.vec3(r.master_twist.data() + 3);
      }));
  const bool master_wrench = o.master_wrench;
  RecordChannel wrench =
      channel("/nudge/master/wrench", "geometry_msgs/msg/WrenchStamped", [=](const TickRecord& r, CdrWriter& w) {
        w.header(r.t_ns + offset, master);
        constexpr double nan = std::numeric_limits<double>::quiet_NaN();
        const std::array<double, 6> none{nan, nan, nan, nan, nan, nan};
        const std::array<double, 6>& v = master_wrench ? r.master_wrench : none;
        w.vec3(v.data());
        w.vec3(v.data() + 3);
      });
  if (!master_wrench) wrench.metadata["unavailable"] = "wrench";
  out.push_back(std::move(wrench));
  out.push_back(channel("/nudge/tool/pose", "geometry_msgs/msg/PoseStamped", [=](const TickRecord& r, CdrWriter& w) {
    w.header(r.t_ns + offset, base);
    w.pose(r.base_p_tool_m, r.base_q_tool_wxyz);
  }));
  out.push_back(channel("/nudge/object/pose", "geometry_msgs/msg/PoseStamped", [=](const TickRecord& r, CdrWriter& w) {
    w.header(r.t_ns + offset, base);
    w.pose(r.base_p_object_m, r.base_q_object_wxyz);
  }));
  RecordChannel guidance =
      channel("/nudge/guidance", "std_msgs/msg/Float64MultiArray", [unavailable](const TickRecord& r, CdrWriter& w) {
        const runtime::GuidanceValues g = guidance_values(r);
        runtime::GuidanceArray v;
        runtime::guidance_array(g, v);
        for (std::size_t k = 0; k < v.size(); ++k)
          if (unavailable[k] || ((r.guidance_unavailable >> k) & 1u) != 0) v[k] = std::numeric_limits<double>::quiet_NaN();
        w.multi_array("guidance", v.data(), v.size());
      });
  std::string fields;
  for (const auto f : kGuidanceFields) {
    if (!fields.empty()) fields += ',';
    fields += f;
  }
  guidance.metadata["fields"] = fields;
  if (!unavailable_list.empty()) guidance.metadata["unavailable"] = unavailable_list;
  out.push_back(std::move(guidance));
  // /tf: runtime::tf_dynamic's list (ros2_view.hpp, shared with `nudge slave`'s live /tf), and
  // flange -> tool with it when flange_T_tool is given (a recording has no /tf_static). A pose
  // the source does not have (e.g. the trial logs' object orientation) is left out, not NaN.
  const std::array<std::string, 4> ids = {o.base_frame_id, o.flange_frame_id, o.tool_frame_id, o.object_frame_id};
  const std::optional<Pose> flange_T_tool = o.flange_T_tool;
  out.push_back(channel("/tf", "tf2_msgs/msg/TFMessage", [=](const TickRecord& r, CdrWriter& w) {
    const runtime::TfInput in = tf_input(r);
    std::array<runtime::TfTransform, runtime::kMaxTfDynamic + 1> t;
    std::array<runtime::TfTransform, runtime::kMaxTfDynamic> dyn;
    std::size_t n = runtime::tf_dynamic(in, flange_T_tool ? &*flange_T_tool : nullptr, dyn);
    for (std::size_t i = 0; i < n; ++i) t[i] = dyn[i];
    if (flange_T_tool && n > 0 && dyn[0].child == runtime::TfFrame::kFlange) t[n++] = runtime::tf_flange_tool(*flange_T_tool);
    w.u32(static_cast<std::uint32_t>(n));
    for (std::size_t i = 0; i < n; ++i)
      w.transform_stamped(r.t_ns + offset, ids[static_cast<std::size_t>(t[i].parent)],
                          ids[static_cast<std::size_t>(t[i].child)], t[i].p, t[i].q_wxyz);
  }));
  if (o.trial) {
    out.push_back(channel("/nudge/operator/hand_wrench", "geometry_msgs/msg/WrenchStamped",
                          [=](const TickRecord& r, CdrWriter& w) {
                            w.header(r.t_ns + offset, master);
                            w.vec3(r.hand_wrench.data());
                            w.vec3(r.hand_wrench.data() + 3);
                          }));
    RecordChannel trial =
        channel("/nudge/trial", "std_msgs/msg/Float64MultiArray", [](const TickRecord& r, CdrWriter& w) {
          const std::array<double, kTrialFields.size()> v{static_cast<double>(r.trial_phase),
                                                          static_cast<double>(r.trial_event),
                                                          static_cast<double>(r.clutch), r.task_error_rad};
          w.multi_array("trial", v.data(), v.size());
        });
    trial.metadata = trial_metadata;
    std::string names;
    for (const auto f : kTrialFields) {
      if (!names.empty()) names += ',';
      names += f;
    }
    trial.metadata["fields"] = names;
    out.push_back(std::move(trial));
  }
  if (o.cue_wrench) {
    out.push_back(channel("/nudge/cue_wrench", "geometry_msgs/msg/WrenchStamped", [=](const TickRecord& r, CdrWriter& w) {
      w.header(r.t_ns + offset, master);
      w.vec3(r.cue_wrench.data());
      w.vec3(r.cue_wrench.data() + 3);
    }));
  }
  return out;
}

}  // namespace nudge::mcap
