#pragma once
// Shared setup for the physics tests: the experiment's scene, the Viper with its gripper,
// IK by Newton on nudge's own model, and a joint-space min-jerk trajectory driver.
#include <cmath>
#include <functional>

#include "nudge/math/lie.hpp"
#include "nudge/model/model.hpp"
#include "nudge/model/robots.hpp"
#include "nudge/physics/mujoco_slave.hpp"
#include "nudge/physics/options.hpp"
#include "nudge/sim/scene.hpp"
#include "nudge/slaves/physics_scene.hpp"

namespace nudge::physics::test {

inline sim::Scene scene() { return sim::Scene{}; }

inline model::Model robot(const sim::Scene& s) {
  Pose flange_T_tool = Pose::Identity();
  flange_T_tool.translation() = Vec3(0, 0, s.gripper.tcp_offset_m);
  return model::viper850(flange_T_tool);
}

inline Pose object_rest(const sim::Scene& s) {
  return make_pose(rot_z(s.object_yaw_rad), Vec3(s.object_x_m, s.object_y_m, 0.5 * s.object.size_m.z()));
}

// Top grasp of the block: Z_G = −Z_O, X_G = ±Y_O (the sign closer to `near`), TCP on the
// block's vertical axis at height z_tcp.
inline Pose top_grasp(const Pose& base_T_object, double z_tcp, const Pose& near) {
  const Vec3 z_g(0, 0, -1);
  Vec3 x_g = base_T_object.linear().col(1);
  if (x_g.dot(near.linear().col(0)) < 0) x_g = -x_g;
  Mat3 r;
  r.col(0) = x_g;
  r.col(1) = z_g.cross(x_g);
  r.col(2) = z_g;
  Vec3 p = base_T_object.translation();
  p.z() = z_tcp;
  return make_pose(r, p);
}

// Newton iterations on the base-frame geometric Jacobian of the tool.
inline bool solve_ik(const model::Model& m, const Pose& base_T_tool_goal, JointVec& q) {
  model::Data d;
  Jacobian j;
  for (int it = 0; it < 200; ++it) {
    model::forward_kinematics(m, q, d);
    Vec6 e;
    e.head<3>() = base_T_tool_goal.translation() - d.base_T_tool.translation();
    e.tail<3>() = log_so3(base_T_tool_goal.linear() * d.base_T_tool.linear().transpose());
    if (e.norm() < 1e-10) return model::within_limits(m, q);
    model::jacobian_base(m, d, model::Frame::kTool, j);
    const Vec6 dq6 = j.leftCols<6>().partialPivLu().solve(e);  // the 6-joint arms these tests use
    const double n = dq6.norm();
    q.head<6>() += n > 0.2 ? Vec6(dq6 * (0.2 / n)) : dq6;
  }
  return false;
}

// Min-jerk joint move from the slave's current reference to q_goal in `duration` seconds,
// with a small position feedback so tracking errors do not accumulate.
inline void move_joints(MujocoSlave& slave, const JointVec& q_goal, double duration, bool close,
                        const std::function<void()>& each_tick = {}) {
  const JointVec q_start = slave.state().q;
  const double dt = 1e-3;
  const int n = static_cast<int>(std::lround(duration / dt));
  for (int k = 1; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    const double sd = 30.0 * s * s * (1 - s) * (1 - s) / duration;  // d/dt of 10s³−15s⁴+6s⁵
    const double pos = s * s * s * (10 - 15 * s + 6 * s * s);
    const JointVec q_des = q_start + pos * (q_goal - q_start);
    hw::SlaveCommand cmd;
    cmd.qd = sd * (q_goal - q_start) + 5.0 * (q_des - slave.state().q);
    cmd.close_gripper = close;
    slave.step(cmd, dt);
    if (each_tick) each_tick();
  }
}

inline void hold(MujocoSlave& slave, double duration, bool close, const std::function<void()>& each_tick = {}) {
  hw::SlaveCommand cmd;
  cmd.close_gripper = close;
  const int n = static_cast<int>(std::lround(duration / 1e-3));
  for (int k = 0; k < n; ++k) {
    slave.step(cmd, 1e-3);
    if (each_tick) each_tick();
  }
}

}  // namespace nudge::physics::test
