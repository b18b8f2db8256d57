#include <algorithm>

#include "nudge/physics/options.hpp"
#include "nudge/sim/scene.hpp"

namespace nudge::physics {

PhysicsOptions options_from_scene(const sim::Scene& scene) {
  PhysicsOptions o;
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
  p.finger_force_n = g.grip_force_N;
  p.finger_length_m = g.finger_length_m;
  p.pad_half_size_m.x() = 0.5 * g.finger_thickness_m;
  p.pad_half_size_m.y() = 0.5 * g.finger_width_m;
  p.pad_half_size_m.z() = std::min(p.pad_half_size_m.z(), 0.4 * g.finger_length_m);
  p.palm_half_size_m.x() = std::max(p.palm_half_size_m.x(), 0.5 * g.max_opening_m + 2.0 * p.pad_half_size_m.x() + 0.01);
  // A free finger crosses its half stroke in the scene's closing time (after the valve lag).
  const double half_stroke = 0.5 * (g.max_opening_m - g.min_opening_m);
  const double travel_time = std::max(0.02, g.close_time_s - p.valve_dead_time_s - p.pressure_time_constant_s);
  p.finger_damping_n_s_m = g.grip_force_N > 0.0 ? g.grip_force_N * travel_time / half_stroke : p.finger_damping_n_s_m;
  return o;
}

}  // namespace nudge::physics
