#include "nudge/sim/kinematic_slave.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "nudge/math/lie.hpp"

namespace nudge::sim {

KinematicSlave::KinematicSlave(const model::Model& robot, const Scene& scene)
    : scene_(scene), model_(robot), lever_m_(model::tool_lever_bound_m(model_)) {
  reset(scene_.q_home, object_rest_pose(scene_));
}

const model::Data& KinematicSlave::kinematics() const noexcept {
  if (state_.q != q_data_) {
    model::forward_kinematics(model_, state_.q, data_);
    q_data_ = state_.q;
  }
  return data_;
}

const model::Data* KinematicSlave::current_kinematics() const noexcept {
  // Bit for bit (not ==, which equates −0 and +0): the data must be exactly those of q.
  return std::memcmp(state_.q.data(), q_data_.data(), sizeof(double) * kMaxDof) == 0 ? &data_ : nullptr;
}

void KinematicSlave::reset(const JointVec& q0, const Pose& base_T_object) {
  if (!q0.allFinite() || !model::within_limits(model_, q0))
    throw std::invalid_argument("kinematic slave: initial joints are not finite or outside the joint limits");
  if (!all_finite(base_T_object)) throw std::invalid_argument("kinematic slave: object pose is not finite");
  state_ = hw::SlaveState{};
  state_.q = q0;
  state_.gripper_opening_m = scene_.gripper.max_opening_m;
  state_.base_T_object = base_T_object;
  closing_ = false;
  last_check_ = GraspCheck{};
  model::forward_kinematics(model_, q0, data_);
  q_data_ = q0;
}

hw::SlaveStatus KinematicSlave::step(const hw::SlaveCommand& cmd, double dt) noexcept {
  if (!(dt > 0.0) || !std::isfinite(dt)) return hw::SlaveStatus::kFault;
  bool clamped = false;
  const bool cmd_ok = cmd.qd.allFinite();
  for (int i = 0; i < model_.nq; ++i) {  // the padding stays at rest
    // Follow the command within the rate limits (a non-finite command means stop).
    const double target = cmd_ok ? std::clamp(cmd.qd[i], -model_.qd_max[i], model_.qd_max[i]) : 0.0;
    const double dv_max = model_.qdd_max[i] * dt;
    const double v = state_.qd[i];
    double qd;
    if (std::abs(target - v) > dv_max && (target - v) * v < 0.0) {
      // Braking: toward the target, or toward rest when the target reverses, at the brake limit.
      const double dv_brake = dv_max * scene_.brake_decel_scale;
      const double stop_at = target * v > 0.0 ? target : 0.0;
      qd = v > 0.0 ? std::max(stop_at, v - dv_brake) : std::min(stop_at, v + dv_brake);
    } else {
      qd = v + std::clamp(target - v, -dv_max, dv_max);
    }
    double q = state_.q[i] + qd * dt;
    if (q > model_.q_max[i]) {
      q = model_.q_max[i];
      qd = 0.0;
      clamped = true;
    } else if (q < model_.q_min[i]) {
      q = model_.q_min[i];
      qd = 0.0;
      clamped = true;
    }
    state_.q[i] = q;
    state_.qd[i] = qd;
  }
  if (clamped) ++state_.joint_limit_clamps;
  state_.t_s += dt;

  // Pneumatic gripper: constant-rate stroke; fingers stall on the block if it is between them.
  const GripperSpec& g = scene_.gripper;
  const double stroke = g.max_opening_m - g.min_opening_m;
  const double width = scene_.object.size_m.y();
  if (cmd.close_gripper) {
    if (!closing_) {
      closing_ = true;
      opening_at_close_start_ = state_.gripper_opening_m;
    }
    if (!state_.object_grasped && !state_.gripper_closed) {
      const double before = state_.gripper_opening_m;
      const double after = std::max(g.min_opening_m, before - stroke * dt / g.close_time_s);
      if (before > width && after <= width) {
        // The fingers reach the block's width now: do they close on it?
        const Pose& base_T_tool = kinematics().base_T_tool;
        last_check_ = check_grasp(scene_, base_T_tool, state_.base_T_object, opening_at_close_start_);
        if (last_check_.ok) {
          state_.object_grasped = true;
          state_.gripper_closed = true;
          state_.gripper_opening_m = width;
          tool_T_object_ = base_T_tool.inverse() * state_.base_T_object;
        } else {
          state_.gripper_opening_m = after;
        }
      } else {
        state_.gripper_opening_m = after;
      }
      if (!state_.object_grasped && state_.gripper_opening_m <= g.min_opening_m) state_.gripper_closed = true;
    }
  } else {
    closing_ = false;
    state_.gripper_closed = false;
    if (state_.object_grasped) {
      // Released: the block drops flat onto the table below where it was held.
      state_.object_grasped = false;
      const Pose& o = state_.base_T_object;
      const Vec3 x = o.linear().col(0);
      const double yaw = std::atan2(x.y(), x.x());
      state_.base_T_object = make_pose(rot_z(yaw), Vec3(o.translation().x(), o.translation().y(), 0.5 * scene_.object.size_m.z()));
    }
    state_.gripper_opening_m = std::min(g.max_opening_m, state_.gripper_opening_m + stroke * dt / g.open_time_s);
  }
  if (state_.object_grasped) state_.base_T_object = kinematics().base_T_tool * tool_T_object_;

  // Fingertips (at the TCP) or the palm below the table top. Since the last evaluation at
  // q_data_ the TCP has moved by at most Σ|Δq_i|·lever_i; while that leaves it above the
  // table (with 1 µm for rounding) there is no contact, and no need for the kinematics.
  const double moved_max_m = (state_.q - q_data_).cwiseAbs().dot(lever_m_);
  state_.table_contact = data_.base_T_tool.translation().z() - moved_max_m > 1e-6
                             ? false
                             : kinematics().base_T_tool.translation().z() < 0.0;
  return clamped ? hw::SlaveStatus::kClamped : hw::SlaveStatus::kOk;
}

}  // namespace nudge::sim
