#include "nudge/physics/mjcf.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "nudge/math/lie.hpp"

namespace nudge::physics {
namespace {

// Full precision so the generated kinematics match nudge's to ~1e-15.
std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec(const Vec3& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

// MuJoCo quaternions are w x y z.
std::string quat(const Mat3& r) {
  Eigen::Quaterniond q(r);
  q.normalize();
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

std::string pose_attrs(const Pose& t) {
  return "pos=\"" + vec(t.translation()) + "\" quat=\"" + quat(t.linear()) + "\"";
}

// Rotation whose z axis is the unit vector d.
Mat3 frame_with_z(const Vec3& d) {
  const Vec3 z = d.normalized();
  const Vec3 helper = std::abs(z.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 x = helper.cross(z).normalized();
  Mat3 r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return r;
}

// Uniform solid cylinder along the segment 0 → end (sphere of radius r if too short):
// mass, centre and full inertia about the centre in the body frame.
std::string cylinder_inertial(double mass, double radius, const Vec3& end) {
  const double len = end.norm();
  Mat3 inertia_body;
  Vec3 com = 0.5 * end;
  if (len < 2.0 * radius) {  // short link: a solid sphere around the joint
    const double i = 0.4 * mass * radius * radius;
    inertia_body = Mat3::Identity() * i;
  } else {
    const double ia = 0.5 * mass * radius * radius;
    const double ip = mass * (3.0 * radius * radius + len * len) / 12.0;
    const Mat3 r = frame_with_z(end);
    inertia_body = r * Vec3(ip, ip, ia).asDiagonal() * r.transpose();
  }
  const Mat3& i = inertia_body;
  return "<inertial pos=\"" + vec(com) + "\" mass=\"" + num(mass) + "\" fullinertia=\"" + num(i(0, 0)) + " " +
         num(i(1, 1)) + " " + num(i(2, 2)) + " " + num(i(0, 1)) + " " + num(i(0, 2)) + " " + num(i(1, 2)) +
         "\"/>";
}

// Capsules along the polyline 0 → (0,0,end.z) → end (axis-aligned links look like links).
void link_geoms(std::ostringstream& x, const std::string& name, double radius, const Vec3& end,
                const std::string& collide) {
  const Vec3 corner(0.0, 0.0, end.z());
  int k = 0;
  auto capsule = [&](const Vec3& a, const Vec3& b) {
    if ((b - a).norm() < 1e-4) return;
    x << "        <geom name=\"" << name << "_seg" << k++ << "\" type=\"capsule\" size=\"" << num(radius)
      << "\" fromto=\"" << vec(a) << " " << vec(b) << "\" material=\"arm\" " << collide << "/>\n";
  };
  capsule(Vec3::Zero(), corner);
  capsule(corner, end);
  // Joint housing: a short cylinder about the joint axis.
  x << "        <geom name=\"" << name << "_housing\" type=\"cylinder\" size=\"" << num(radius * 1.15) << " "
    << num(radius * 1.1) << "\" material=\"housing\" " << collide << "/>\n";
}

// A URDF <collision> primitive (model::CollisionShape) as an MJCF geom of its body.
void shape_geom(std::ostringstream& x, const std::string& name, const model::CollisionShape& c,
                const std::string& collide) {
  using T = model::CollisionShape::Type;
  const Vec3& z = c.size_m;
  const std::string size = c.type == T::kBox        ? vec(z)
                           : c.type == T::kCylinder ? num(z.x()) + " " + num(z.y())
                                                    : num(z.x());
  const char* type = c.type == T::kBox ? "box" : c.type == T::kCylinder ? "cylinder" : "sphere";
  x << "        <geom name=\"" << name << "\" type=\"" << type << "\" size=\"" << size << "\" "
    << pose_attrs(c.joint_T_geom) << " material=\"arm\" " << collide << "/>\n";
}

}  // namespace

void validate(const PhysicsOptions& o) {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("physics options: ") + what);
  };
  need(std::isfinite(o.timestep_s) && o.timestep_s > 0.0 && o.timestep_s <= 0.01, "timestep_s must be in (0, 0.01]");
  need(std::isfinite(o.impratio) && o.impratio >= 1.0, "impratio must be >= 1");
  need(o.solver_iterations >= 1 && o.solver_iterations <= 1000, "solver_iterations must be in [1, 1000]");
  const SceneSpec& s = o.scene;
  need(s.table_half_size_m.allFinite() && (s.table_half_size_m.array() > 0).all(), "scene.table_half_size_m must be > 0");
  need(s.object_half_size_m.allFinite() && (s.object_half_size_m.array() > 0).all(),
       "scene.object_half_size_m must be > 0");
  need(std::isfinite(s.table_top_z_m) && s.table_center_m.allFinite(), "scene table position must be finite");
  need(std::isfinite(s.object_x_m) && std::isfinite(s.object_y_m), "scene object position must be finite");
  need(std::isfinite(s.object_mass_kg) && s.object_mass_kg > 0.0, "scene.object_mass_kg must be > 0");
  need(std::isfinite(s.object_friction) && s.object_friction > 0.0, "scene.object_friction must be > 0");
  need(std::isfinite(s.table_friction) && s.table_friction > 0.0, "scene.table_friction must be > 0");
  const GripperSpec& g = o.gripper;
  need(std::isfinite(g.max_opening_m) && std::isfinite(g.min_opening_m) && g.min_opening_m >= 0.0 &&
           g.max_opening_m > g.min_opening_m,
       "gripper needs 0 <= min_opening_m < max_opening_m");
  need(std::isfinite(g.finger_force_N) && g.finger_force_N >= 0.0, "gripper.finger_force_N must be >= 0");
  need(std::isfinite(g.valve_dead_time_s) && g.valve_dead_time_s >= 0.0, "gripper.valve_dead_time_s must be >= 0");
  need(std::isfinite(g.pressure_time_constant_s) && g.pressure_time_constant_s > 0.0,
       "gripper.pressure_time_constant_s must be > 0");
  need(std::isfinite(g.finger_damping_Ns_per_m) && g.finger_damping_Ns_per_m > 0.0,
       "gripper.finger_damping_Ns_per_m must be > 0");
  need(g.finger_mass_kg > 0.0 && g.palm_mass_kg > 0.0, "gripper masses must be > 0");
  need(std::isfinite(g.finger_armature_kg) && g.finger_armature_kg >= 0.0, "gripper.finger_armature_kg must be >= 0");
  need(g.pad_half_size_m.allFinite() && (g.pad_half_size_m.array() > 0).all(), "gripper.pad_half_size_m must be > 0");
  need(std::isfinite(g.finger_length_m) && g.finger_length_m > 2.0 * g.pad_half_size_m.z(),
       "gripper.finger_length_m must exceed the pad height");
  need(g.palm_half_size_m.allFinite() && (g.palm_half_size_m.array() > 0).all() &&
           g.palm_half_size_m.x() >= 0.5 * g.max_opening_m + 2.0 * g.pad_half_size_m.x(),
       "gripper.palm_half_size_m must be > 0 and cover the open fingers in x");
  need(g.pad_friction > 0.0 && g.torsional_friction >= 0.0, "gripper frictions must be >= 0 (pad > 0)");
  for (int i = 0; i < kMaxDof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    need(o.arm.link_mass_kg[k] > 0.0 && std::isfinite(o.arm.link_mass_kg[k]), "arm.link_mass_kg must be > 0");
    need(o.arm.link_radius_m[k] > 0.0 && std::isfinite(o.arm.link_radius_m[k]), "arm.link_radius_m must be > 0");
    need(o.arm.armature[k] >= 0.0 && o.arm.joint_damping[k] >= 0.0, "arm armature and damping must be >= 0");
    need(o.arm.torque_limit_Nm[k] > 0.0, "arm.torque_limit_Nm must be > 0");
  }
  for (const auto& body : o.arm_shapes.shapes)
    for (const model::CollisionShape& c : body) {
      using T = model::CollisionShape::Type;
      const int n = c.type == T::kBox ? 3 : c.type == T::kCylinder ? 2 : 1;
      const bool ok = c.joint_T_geom.matrix().allFinite() && c.size_m.allFinite() && (c.size_m.head(n).array() > 0).all();
      if (!ok) throw std::invalid_argument("physics options: arm_shapes: link '" + c.link +
                                           "': a collision primitive needs positive finite sizes and a finite pose");
    }
  need(std::isfinite(o.control.bandwidth_rad_s) && o.control.bandwidth_rad_s > 0.0 &&
           o.control.bandwidth_rad_s * o.timestep_s < 0.5,
       "control.bandwidth_rad_s must be > 0 and well below the physics rate");
  need(std::isfinite(o.control.damping_ratio) && o.control.damping_ratio > 0.0, "control.damping_ratio must be > 0");
  need(std::isfinite(o.grasp_relative_speed_m_s) && o.grasp_relative_speed_m_s > 0.0,
       "grasp_relative_speed_m_s must be > 0");
}

std::string make_mjcf(const model::Model& model, const PhysicsOptions& o) {
  validate(o);
  namespace n = mjcf_names;
  const SceneSpec& s = o.scene;
  const GripperSpec& g = o.gripper;
  const ArmDynamicsSpec& a = o.arm;

  const std::string robot_collide = "contype=\"" + std::to_string(kCollideRobot) + "\" conaffinity=\"" +
                                    std::to_string(kCollideTable | (o.arm_block_collisions ? kCollideObject : 0)) +
                                    "\"";
  const std::string pad_collide = "contype=\"" + std::to_string(kCollideRobot) + "\" conaffinity=\"" +
                                  std::to_string(kCollideTable | kCollideObject) + "\"";
  const std::string no_collide = "contype=\"0\" conaffinity=\"0\"";

  std::ostringstream x;
  x << "<mujoco model=\"nudge_" << model.name << "\">\n";
  x << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" boundmass=\"1e-6\" boundinertia=\"1e-9\"/>\n";
  // Euler integrates joint damping implicitly; elliptic cones + impratio give stiff, non-
  // slipping friction at the pads.
  x << "  <option timestep=\"" << num(o.timestep_s) << "\" integrator=\"Euler\" cone=\"elliptic\" impratio=\""
    << num(o.impratio) << "\" iterations=\"" << o.solver_iterations
    << "\" tolerance=\"1e-10\" solver=\"Newton\" gravity=\"0 0 -9.81\"/>\n";
  x << "  <size njmax=\"200\" nconmax=\"60\"/>\n";
  x << "  <visual><global offwidth=\"1920\" offheight=\"1080\"/><quality shadowsize=\"2048\"/>"
       "<headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.5 0.5 0.5\"/></visual>\n";
  x << "  <asset>\n"
       "    <texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"0.85 0.9 0.95\" rgb2=\"0.55 0.6 0.7\" "
       "width=\"64\" height=\"64\"/>\n"
       "    <texture name=\"floor\" type=\"2d\" builtin=\"checker\" rgb1=\"0.42 0.44 0.46\" rgb2=\"0.36 0.38 0.4\" "
       "width=\"256\" height=\"256\"/>\n"
       "    <material name=\"floor\" texture=\"floor\" texrepeat=\"8 8\"/>\n"
       "    <material name=\"arm\" rgba=\"0.93 0.93 0.9 1\" specular=\"0.3\"/>\n"
       "    <material name=\"housing\" rgba=\"0.25 0.3 0.4 1\" specular=\"0.3\"/>\n"
       "    <material name=\"gripper\" rgba=\"0.2 0.2 0.22 1\"/>\n"
       "    <material name=\"pad\" rgba=\"0.85 0.3 0.15 1\"/>\n"
       "    <material name=\"table\" rgba=\"0.55 0.6 0.65 1\"/>\n"
       "    <material name=\"wood\" rgba=\"0.8 0.6 0.35 1\"/>\n"
       "  </asset>\n";

  x << "  <worldbody>\n";
  x << "    <light name=\"key\" pos=\"1.2 -1.0 2.5\" dir=\"-0.4 0.35 -1\" diffuse=\"0.6 0.6 0.6\" castshadow=\"true\"/>\n";
  // Table: the collision geom is the plane of the table top (plane contacts are analytic and
  // a plane skips the broadphase's bounding spheres, which for a 1.4 m slab would send every
  // arm geom to the narrow phase); the slab and legs are visual only. Nothing in the task
  // reaches below the table's edge, so the plane's infinite extent does not matter.
  const double table_z = s.table_top_z_m - s.table_half_size_m.z();
  x << "    <geom name=\"" << n::kTableGeom << "\" type=\"plane\" size=\"" << num(s.table_half_size_m.x()) << " "
    << num(s.table_half_size_m.y()) << " 0.05\" pos=\"" << num(s.table_center_m.x()) << " " << num(s.table_center_m.y())
    << " " << num(s.table_top_z_m) << "\" rgba=\"0 0 0 0\" group=\"3\" friction=\"" << num(s.table_friction)
    << " 0.005 0.0001\" contype=\"" << kCollideTable << "\" conaffinity=\"" << (kCollideRobot | kCollideObject)
    << "\"/>\n";
  x << "    <geom name=\"table_slab\" type=\"box\" size=\"" << vec(s.table_half_size_m) << "\" pos=\""
    << num(s.table_center_m.x()) << " " << num(s.table_center_m.y()) << " " << num(table_z)
    << "\" material=\"table\" " << no_collide << "/>\n";
  const double floor_z = s.table_top_z_m - 0.75;
  x << "    <geom name=\"floor\" type=\"plane\" size=\"3 3 0.1\" pos=\"0 0 " << num(floor_z)
    << "\" material=\"floor\" " << no_collide << "/>\n";
  // Table legs and robot pedestal: visual only.
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) {
      const Vec3 leg(s.table_center_m.x() + sx * (s.table_half_size_m.x() - 0.04),
                     s.table_center_m.y() + sy * (s.table_half_size_m.y() - 0.04), 0.0);
      x << "    <geom type=\"box\" size=\"0.025 0.025 " << num(0.5 * (table_z - floor_z)) << "\" pos=\"" << num(leg.x())
        << " " << num(leg.y()) << " " << num(0.5 * (table_z + floor_z)) << "\" material=\"table\" " << no_collide
        << "/>\n";
    }
  // Robot pedestal from the table to the base frame (visual only).
  if (s.table_top_z_m < 0.06)
    x << "    <geom name=\"base\" type=\"cylinder\" size=\"0.11\" fromto=\"0 0 " << num(s.table_top_z_m)
      << " 0 0 0.06\" material=\"housing\" " << no_collide << "/>\n";

  // Arm chain. Body i frame = parent_T_joint_i · Motion_z(q_offset_i).
  std::string indent = "    ";
  for (int i = 0; i < model.nq; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const model::Joint& j = model.joints[k];
    Pose body = j.parent_T_joint;
    if (j.type == model::JointType::kRevolute)
      body.linear() = body.linear() * rot_z(j.q_offset);
    else
      body.translation() += j.q_offset * body.linear().col(2);
    const std::string name = "link" + std::to_string(i + 1);
    x << indent << "<body name=\"" << name << "\" " << pose_attrs(body) << ">\n";
    // Segment to the next joint origin (or the flange), in this body's frame.
    const Vec3 end = i + 1 < model.nq ? model.joints[k + 1].parent_T_joint.translation()
                                     : model.last_T_flange.translation();
    x << indent << "  " << cylinder_inertial(a.link_mass_kg[k], a.link_radius_m[k], end) << "\n";
    const std::string jname = j.name.empty() ? "joint" + std::to_string(i + 1) : j.name;
    x << indent << "  <joint name=\"" << jname << "\" type=\""
      << (j.type == model::JointType::kRevolute ? "hinge" : "slide")
      << "\" axis=\"0 0 1\" limited=\"true\" range=\"" << num(j.q_min) << " " << num(j.q_max) << "\" armature=\""
      << num(a.armature[k]) << "\" damping=\"" << num(a.joint_damping[k]) << "\"/>\n";
    std::ostringstream geoms;
    // The URDF's primitives where it has them; capsules where a link's collision is a mesh
    // (not read) or missing. Same collision classes either way.
    if (o.arm_shapes.capsules[k]) link_geoms(geoms, name, a.link_radius_m[k], end, robot_collide);
    int n_shape = 0;
    for (const model::CollisionShape& c : o.arm_shapes.shapes[k])
      shape_geom(geoms, name + "_col" + std::to_string(n_shape++), c, robot_collide);
    x << geoms.str();
    indent += "  ";
  }
  // Flange and tool sites in link 6.
  const Pose link6_T_tool = model.last_T_flange * model.flange_T_tool;
  x << indent << "<site name=\"" << n::kFlangeSite << "\" " << pose_attrs(model.last_T_flange)
    << " size=\"0.01\" rgba=\"0 0 1 0.5\" group=\"3\"/>\n";
  x << indent << "<site name=\"" << n::kToolSite << "\" " << pose_attrs(link6_T_tool)
    << " size=\"0.008\" rgba=\"1 0 0 0.5\" group=\"3\"/>\n";

  // Gripper body in the tool frame: fingertips at O_G, the palm face finger_length behind
  // them, an adapter from the palm back to the flange.
  const double palm_half_z = g.palm_half_size_m.z();
  const double palm_z = -g.finger_length_m - palm_half_z;  // palm centre (tool z)
  const double half_open = 0.5 * g.max_opening_m;
  x << indent << "<body name=\"" << n::kGripperBody << "\" " << pose_attrs(link6_T_tool) << ">\n";
  x << indent << "  <inertial pos=\"0 0 " << num(palm_z) << "\" mass=\"" << num(g.palm_mass_kg)
    << "\" diaginertia=\"0.0012 0.0012 0.0008\"/>\n";
  x << indent << "  <geom name=\"palm\" type=\"box\" size=\"" << vec(g.palm_half_size_m) << "\" pos=\"0 0 "
    << num(palm_z) << "\" material=\"gripper\" " << robot_collide << "/>\n";
  {
    const Vec3 tool_p_flange = model.flange_T_tool.inverse().translation();
    const double palm_back = palm_z - palm_half_z;
    if (tool_p_flange.z() < palm_back - 1e-3)
      x << indent << "  <geom name=\"adapter\" type=\"cylinder\" size=\"0.032\" fromto=\"" << vec(tool_p_flange)
        << " " << vec(Vec3(0, 0, palm_z)) << "\" material=\"housing\" " << robot_collide << "/>\n";
  }
  // Each finger slides toward the centre along its joint axis (X_G); q = 0 is fully open.
  const double finger_travel = 0.5 * (g.max_opening_m - g.min_opening_m);
  const Vec3& ph = g.pad_half_size_m;
  const double stem_half_z = 0.5 * (g.finger_length_m - 2.0 * ph.z());
  for (int side : {+1, -1}) {
    const bool left = side > 0;
    const char* jn = left ? n::kFingerJointLeft : n::kFingerJointRight;
    const char* pad = left ? n::kPadGeomLeft : n::kPadGeomRight;
    const double x_pad = side * (half_open + ph.x());
    x << indent << "  <body name=\"" << (left ? "finger_left_body" : "finger_right_body") << "\" pos=\""
      << num(x_pad) << " 0 0\">\n";
    x << indent << "    <inertial pos=\"0 0 " << num(-0.5 * g.finger_length_m) << "\" mass=\"" << num(g.finger_mass_kg)
      << "\" diaginertia=\"4e-5 4e-5 1e-5\"/>\n";
    x << indent << "    <joint name=\"" << jn << "\" type=\"slide\" axis=\"" << -side
      << " 0 0\" limited=\"true\" range=\"0 " << num(finger_travel) << "\" damping=\"" << num(g.finger_damping_Ns_per_m)
      << "\" armature=\"" << num(g.finger_armature_kg) << "\" solreflimit=\"" << num(2.0 * o.timestep_s)
      << " 1\" solimplimit=\"0.95 0.99 0.001\"/>\n";
    x << indent << "    <geom name=\"" << pad << "\" type=\"box\" size=\"" << vec(ph) << "\" pos=\"0 0 " << num(-ph.z())
      << "\" material=\"pad\" condim=\"4\" friction=\"" << num(g.pad_friction) << " " << num(g.torsional_friction)
      << " 0.0001\" solref=\"0.004 1\" " << pad_collide << "/>\n";
    x << indent << "    <geom name=\"" << (left ? "stem_left" : "stem_right") << "\" type=\"box\" size=\""
      << num(ph.x() + 0.002) << " " << num(ph.y()) << " " << num(stem_half_z) << "\" pos=\"" << num(side * 0.002)
      << " 0 " << num(-2.0 * ph.z() - stem_half_z) << "\" material=\"gripper\" " << robot_collide << "/>\n";
    x << indent << "  </body>\n";
  }
  x << indent << "</body>\n";
  for (int i = model.nq - 1; i >= 0; --i) {
    indent.resize(indent.size() - 2);
    x << indent << "</body>\n";
  }

  // The wooden block: a free body (pose set by reset()).
  x << "    <body name=\"" << n::kObjectBody << "\" pos=\"" << num(s.object_x_m) << " " << num(s.object_y_m) << " " << num(s.table_top_z_m + s.object_half_size_m.z()) << "\">\n";
  x << "      <freejoint name=\"" << n::kObjectJoint << "\"/>\n";
  {
    const Vec3 d = 2.0 * s.object_half_size_m;
    const double m = s.object_mass_kg;
    x << "      <inertial pos=\"0 0 0\" mass=\"" << num(m) << "\" diaginertia=\""
      << num(m * (d.y() * d.y() + d.z() * d.z()) / 12.0) << " " << num(m * (d.x() * d.x() + d.z() * d.z()) / 12.0)
      << " " << num(m * (d.x() * d.x() + d.y() * d.y()) / 12.0) << "\"/>\n";
  }
  x << "      <geom name=\"" << n::kObjectGeom << "\" type=\"box\" size=\"" << vec(s.object_half_size_m)
    << "\" material=\"wood\" friction=\"" << num(s.object_friction) << " 0.004 0.0001\" contype=\"" << kCollideObject
    << "\" conaffinity=\"" << (kCollideTable | kCollideRobot) << "\"/>\n";
  x << "    </body>\n";
  x << "  </worldbody>\n";
  // Link 1 turns about the vertical axis where the robot is bolted to the table.
  x << "  <contact><exclude body1=\"world\" body2=\"link1\"/></contact>\n";

  // Synchronised fingers (rack of a parallel gripper) and the cylinder force on each.
  x << "  <equality><joint joint1=\"" << n::kFingerJointLeft << "\" joint2=\"" << n::kFingerJointRight
    << "\" polycoef=\"0 1 0 0 0\" solref=\"0.005 1\"/></equality>\n";
  const double f = g.finger_force_N;
  x << "  <actuator>\n";
  x << "    <motor name=\"" << n::kFingerActLeft << "\" joint=\"" << n::kFingerJointLeft
    << "\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\"" << num(-f) << " " << num(f) << "\"/>\n";
  x << "    <motor name=\"" << n::kFingerActRight << "\" joint=\"" << n::kFingerJointRight
    << "\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\"" << num(-f) << " " << num(f) << "\"/>\n";
  x << "  </actuator>\n";
  x << "</mujoco>\n";
  return x.str();
}

}  // namespace nudge::physics
