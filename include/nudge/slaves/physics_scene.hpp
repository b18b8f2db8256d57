#pragma once
// The MuJoCo slave's options for a scene: the task's block, table and gripper (sim::Scene)
// in the physics module's terms (physics::PhysicsOptions). Only in builds with MuJoCo.
#include "nudge/physics/options.hpp"
#include "nudge/sim/scene.hpp"

namespace nudge::slaves {

physics::PhysicsOptions physics_options(const sim::Scene& scene);

}  // namespace nudge::slaves
