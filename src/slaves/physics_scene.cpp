#include <algorithm>
#include <cmath>

#include "nudge/slaves/physics_scene.hpp"

#include "nudge/model/urdf.hpp"

namespace nudge::slaves {

using physics::GripperSpec;

physics::PhysicsOptions physics_options(const sim::Scene& scene) {
  physics::PhysicsOptions o;
  o.scene.table_top_z_m = 0.0;  // F_B sits on the table (scene.hpp)
  o.scene.object_half_size_m = 0.5 * scene.object.size_m;
  o.scene.object_mass_kg = scene.object.mass_kg;
  o.scene.object_x_m = scene.object_x_m;
  o.scene.object_y_m = scene.object_y_m;
  o.scene.object_friction = scene.object.friction;
  const sim::GripperSpec& g = scene.gripper;
  GripperSpec& p = o.gripper;
  p.max_opening_m = g.max_opening_m;
  p.min_opening_m = g.min_opening_m;
  p.finger_force_N = g.grip_force_N;
  p.finger_length_m = g.finger_length_m;
  p.pad_half_size_m.x() = 0.5 * g.finger_thickness_m;
  p.pad_half_size_m.y() = 0.5 * g.finger_width_m;
  p.pad_half_size_m.z() = std::min(p.pad_half_size_m.z(), 0.4 * g.finger_length_m);
  p.palm_half_size_m.x() = std::max(p.palm_half_size_m.x(), 0.5 * g.max_opening_m + 2.0 * p.pad_half_size_m.x() + 0.01);
  // A free finger pair crosses its stroke in the scene's closing time, counted from the valve
  // command. After the dead time the pressure goes from −1 toward +1 with time constant τ,
  // p(s) = 1 − 2 e^{−s/τ}: it pushes the finger closed from s0 = τ ln 2 on, and the distance
  // covered at speed p F / c trails that of a constant speed F / c by τ (1 + ln 2) in the
  // end. The finger mass m (with armature) adds a lag m / c. So with A = close_time − dead
  // time − τ (1 + ln 2), the travel time T = half_stroke · c / F solves T + m half_stroke / (F T) = A.
  const double half_stroke = 0.5 * (g.max_opening_m - g.min_opening_m);
  if (g.grip_force_N > 0.0 && half_stroke > 0.0) {
    const double a = g.close_time_s - p.valve_dead_time_s - p.pressure_time_constant_s * (1.0 + std::log(2.0));
    const double m_lag = (p.finger_mass_kg + p.finger_armature_kg) * half_stroke / g.grip_force_N;
    const double disc = a * a - 4.0 * m_lag;
    // Too short a closing time for this force and mass: the fastest the model can be.
    const double travel_time = std::max(0.02, disc > 0.0 ? 0.5 * (a + std::sqrt(disc)) : 0.5 * a);
    p.finger_damping_Ns_per_m = g.grip_force_N * travel_time / half_stroke;
  }
  // A URDF arm: its own link masses and joint effort limits where the URDF gives them, and
  // its <collision> primitives (capsules where a link has a mesh or none; link radii,
  // armature and damping stay the Viper's: a URDF has no motor data, and meshes are not
  // read; docs/robots.md).
  if (!scene.robot.is_builtin()) {
    const model::UrdfDynamics d = model::urdf_dynamics_file(scene.robot.urdf, scene.robot.base_link, scene.robot.tip_link);
    for (int i = 0; i < d.nq; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (d.link_mass_kg[k] > 0.0) o.arm.link_mass_kg[k] = d.link_mass_kg[k];
      if (d.effort_limit[k] > 0.0) o.arm.torque_limit_Nm[k] = d.effort_limit[k];
    }
    const model::UrdfCollisions c =
        model::urdf_collisions_file(scene.robot.urdf, scene.robot.base_link, scene.robot.tip_link);
    o.arm_shapes.shapes = c.shapes;
    for (int i = 0; i < c.nq; ++i) o.arm_shapes.capsules[static_cast<std::size_t>(i)] = c.keep_capsules[static_cast<std::size_t>(i)];
  }
  return o;
}

}  // namespace nudge::slaves
