#include "nudge/physics/mujoco_slave.hpp"

#include "mujoco_error.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>

#include "nudge/math/lie.hpp"
#include "nudge/physics/mjcf.hpp"

namespace nudge::physics {
namespace {

// mj_loadXML keeps global parser state ("last XML"): serialise model compilation.
std::mutex& load_mutex() {
  static std::mutex m;
  return m;
}

mjModel* compile(const std::string& xml) {
  std::lock_guard<std::mutex> lock(load_mutex());
  // mjVFS holds 2000 file names of 1000 chars: keep it off the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* file = "nudge_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("MuJoCo: cannot create the in-memory scene file");
  const int idx = mj_findFileVFS(vfs.get(), file);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  char error[1024] = "";
  mjModel* m = mj_loadXML(file, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!m) throw std::runtime_error(std::string("MuJoCo rejected the generated MJCF: ") + error);
  return m;
}

int id_or_throw(const mjModel* m, int type, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) throw std::runtime_error(std::string("MuJoCo model lacks '") + name + "'");
  return id;
}

Pose pose_from(const double* pos, const double* mat) {
  Pose t = Pose::Identity();
  t.translation() = Vec3(pos[0], pos[1], pos[2]);
  t.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(mat);
  return t;
}

}  // namespace

MujocoSlave::MujocoSlave(const model::Model& model, const PhysicsOptions& options)
    : model_(model), options_(options) {
  namespace n = mjcf_names;
  mjcf_ = make_mjcf(model_, options_);  // validates the options
  m_ = compile(mjcf_);
  detail::MujocoErrorTrap trap;
  if (!detail::guarded(trap, [&] { d_ = mj_makeData(m_); })) {
    mj_deleteModel(m_);
    throw std::runtime_error(std::string("MuJoCo: cannot allocate mjData: ") + trap.message);
  }
  if (!d_) {
    mj_deleteModel(m_);
    throw std::runtime_error("MuJoCo: cannot allocate mjData");
  }
  try {
    for (int i = 0; i < model_.nq; ++i) {
      const auto& j = model_.joints[static_cast<std::size_t>(i)];
      const std::string jname = j.name.empty() ? "joint" + std::to_string(i + 1) : j.name;
      const int jid = id_or_throw(m_, mjOBJ_JOINT, jname.c_str());
      arm_qpos_[i] = m_->jnt_qposadr[jid];
      arm_dof_[i] = m_->jnt_dofadr[jid];
    }
    const char* fj[2] = {n::kFingerJointLeft, n::kFingerJointRight};
    const char* fa[2] = {n::kFingerActLeft, n::kFingerActRight};
    const char* pg[2] = {n::kPadGeomLeft, n::kPadGeomRight};
    for (int s = 0; s < 2; ++s) {
      const int jid = id_or_throw(m_, mjOBJ_JOINT, fj[s]);
      finger_qpos_[s] = m_->jnt_qposadr[jid];
      finger_dof_[s] = m_->jnt_dofadr[jid];
      finger_act_[s] = id_or_throw(m_, mjOBJ_ACTUATOR, fa[s]);
      pad_geom_[s] = id_or_throw(m_, mjOBJ_GEOM, pg[s]);
    }
    object_body_ = id_or_throw(m_, mjOBJ_BODY, n::kObjectBody);
    object_qpos_ = m_->jnt_qposadr[id_or_throw(m_, mjOBJ_JOINT, n::kObjectJoint)];
    object_geom_ = id_or_throw(m_, mjOBJ_GEOM, n::kObjectGeom);
    table_geom_ = id_or_throw(m_, mjOBJ_GEOM, n::kTableGeom);
    tool_site_ = id_or_throw(m_, mjOBJ_SITE, n::kToolSite);
    flange_site_ = id_or_throw(m_, mjOBJ_SITE, n::kFlangeSite);
    // Robot bodies are link1 .. the last finger, contiguous in MuJoCo's depth-first order.
    robot_geom_begin_ = id_or_throw(m_, mjOBJ_BODY, "link1");
    robot_geom_end_ = object_body_;  // [begin, end) body ids of the robot
    if (m_->nv != model_.nq + 2 + 6) throw std::runtime_error("MuJoCo model has an unexpected number of DoF");
  } catch (...) {
    mj_deleteData(d_);
    mj_deleteModel(m_);
    throw;
  }
  acc_ = std::make_unique<double[]>(static_cast<std::size_t>(m_->nv));
  tau_ = std::make_unique<double[]>(static_cast<std::size_t>(m_->nv));
  // Start at the middle of the joint ranges with the block at its default place.
  Pose object = Pose::Identity();
  object.translation() = Vec3(options_.scene.object_x_m, options_.scene.object_y_m,
                              options_.scene.table_top_z_m + options_.scene.object_half_size_m.z());
  reset(0.5 * (model_.q_min + model_.q_max), object);
}

MujocoSlave::~MujocoSlave() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

void MujocoSlave::reset(const JointVec& q0, const Pose& base_T_object) {
  if (!q0.allFinite()) throw std::invalid_argument("MujocoSlave::reset: non-finite joint positions");
  if (!all_finite(base_T_object)) throw std::invalid_argument("MujocoSlave::reset: non-finite object pose");
  q_reset_ = q0.cwiseMax(model_.q_min).cwiseMin(model_.q_max);
  object_reset_ = base_T_object;
  broken_ = false;
  detail::guarded_or_throw("MujocoSlave::reset", [&] { load_reset_pose(); });

  q_ref_ = q_reset_;
  qd_cmd_prev_.setZero();
  qdd_ff_.setZero();
  const auto& c = options_.control;
  for (int i = 0; i < model_.nq; ++i) {
    const int dof = arm_dof_[i];
    const double mii = d_->qM[m_->dof_Madr[dof]];  // diagonal of M at the reset pose
    kp_[i] = c.bandwidth_rad_s * c.bandwidth_rad_s * mii;
    kd_[i] = 2.0 * c.damping_ratio * c.bandwidth_rad_s * mii;
  }
  pressure_ = -1.0;
  pressure_target_ = -1.0;
  valve_closed_ = false;
  valve_changed_t_ = -1.0;
  have_tool_T_object_ = false;
  rel_speed_filtered_ = 0.0;
  table_contact_ticks_ = 0;
  contact_info_ = ContactInfo{};
  state_ = hw::SlaveState{};
  scan_contacts(options_.timestep_s);
  update_state();
}

void MujocoSlave::load_reset_pose() noexcept {
  mj_resetData(m_, d_);
  for (int i = 0; i < model_.nq; ++i) d_->qpos[arm_qpos_[i]] = q_reset_[i];
  for (int s = 0; s < 2; ++s) d_->qpos[finger_qpos_[s]] = 0.0;  // fully open
  const Vec3 p = object_reset_.translation();
  Eigen::Quaterniond qo(object_reset_.linear());
  qo.normalize();
  double* qp = d_->qpos + object_qpos_;
  qp[0] = p.x(), qp[1] = p.y(), qp[2] = p.z();
  qp[3] = qo.w(), qp[4] = qo.x(), qp[5] = qo.y(), qp[6] = qo.z();
  mj_forward(m_, d_);
}

void MujocoSlave::restore_reset_state() noexcept {
  detail::MujocoErrorTrap trap;
  if (!detail::guarded(trap, [&] { load_reset_pose(); })) broken_ = true;  // every step faults until reset()
  q_ref_ = q_reset_;
  qd_cmd_prev_.setZero();
  qdd_ff_.setZero();
  pressure_ = pressure_target_ = -1.0;
  valve_closed_ = false;
  have_tool_T_object_ = false;
}

hw::SlaveStatus MujocoSlave::step(const hw::SlaveCommand& cmd, double dt_s) noexcept {
  if (broken_ || !cmd.qd.allFinite() || !std::isfinite(dt_s) || dt_s <= 0.0 || dt_s > 1.0)
    return hw::SlaveStatus::kFault;
  const double h = m_->opt.timestep;
  const long n = std::max(1L, std::lround(dt_s / h));
  bool clamped = false;
  // The velocity command's change over this tick, as acceleration feedforward: without it a
  // PD lags a changing command by qdd/ω² (2 mrad at 1 rad/s, 0.5 Hz, ω = 40 rad/s).
  qdd_ff_ = options_.control.acceleration_feedforward ? JointVec((cmd.qd - qd_cmd_prev_) / dt_s) : JointVec::Zero();
  qd_cmd_prev_ = cmd.qd;
  for (long k = 0; k < n; ++k) {
    // A MuJoCo fatal error inside the step (mju_error) comes back here, not to exit().
    detail::MujocoErrorTrap trap;
    if (!detail::guarded(trap, [&] { physics_tick(cmd, h, clamped); })) {
      ++fatal_errors_;
      std::snprintf(last_fatal_error_, sizeof last_fatal_error_, "%s", trap.message);
      restore_reset_state();
      update_state();
      return hw::SlaveStatus::kFault;
    }
    if (d_->warning[mjWARN_BADQACC].number > 0 || d_->warning[mjWARN_BADQPOS].number > 0 ||
        d_->warning[mjWARN_BADQVEL].number > 0) {
      // MuJoCo already reset itself; go back to the last reset() state and report.
      restore_reset_state();
      update_state();
      return hw::SlaveStatus::kFault;
    }
  }
  if (clamped) ++state_.joint_limit_clamps;
  update_state();
  return clamped ? hw::SlaveStatus::kClamped : hw::SlaveStatus::kOk;
}

void MujocoSlave::physics_tick(const hw::SlaveCommand& cmd, double h, bool& clamped) noexcept {
  const GripperSpec& g = options_.gripper;
  const JointControllerSpec& c = options_.control;

  // Pneumatic valve: switches after the dead time, pressure follows with a first-order lag.
  if (cmd.close_gripper != valve_closed_) {
    valve_closed_ = cmd.close_gripper;
    valve_changed_t_ = d_->time;
  }
  if (d_->time - valve_changed_t_ >= g.valve_dead_time_s - 1e-12) pressure_target_ = valve_closed_ ? 1.0 : -1.0;
  pressure_ += (pressure_target_ - pressure_) * (1.0 - std::exp(-h / g.pressure_time_constant_s));

  // Integrated joint reference; a joint at its range limit pushed outward is stopped there.
  // The PD acts on the reference at the current time, q_ref(t); q_ref(t + h) is taken after
  // the step (semi-implicit Euler then lands the arm on it with no lag).
  JointVec qd_ff = cmd.qd, qdd = qdd_ff_;
  JointVec q_next = q_ref_;
  for (int i = 0; i < model_.nq; ++i) {
    q_next[i] += qd_ff[i] * h;
    if (q_next[i] >= model_.q_max[i]) {
      q_next[i] = model_.q_max[i];
      if (qd_ff[i] > 0.0) qd_ff[i] = 0.0, qdd[i] = 0.0, clamped = true;
    } else if (q_next[i] <= model_.q_min[i]) {
      q_next[i] = model_.q_min[i];
      if (qd_ff[i] < 0.0) qd_ff[i] = 0.0, qdd[i] = 0.0, clamped = true;
    }
  }

  mj_step1(m_, d_);  // kinematics, contacts, M(q) and qfrc_bias for the current state

  const double wn2 = c.bandwidth_rad_s * c.bandwidth_rad_s, two_zw = 2.0 * c.damping_ratio * c.bandwidth_rad_s;
  std::fill(acc_.get(), acc_.get() + m_->nv, 0.0);
  for (int i = 0; i < model_.nq; ++i) {
    const double e = q_ref_[i] - d_->qpos[arm_qpos_[i]];
    const double ed = qd_ff[i] - d_->qvel[arm_dof_[i]];
    if (c.inertia_scaling)
      acc_[static_cast<std::size_t>(arm_dof_[i])] = qdd[i] + wn2 * e + two_zw * ed;
    else
      tau_[static_cast<std::size_t>(arm_dof_[i])] = kp_[i] * e + kd_[i] * ed;  // plain PD
  }
  if (c.inertia_scaling) mj_mulM(m_, d_, tau_.get(), acc_.get());  // τ = M(q) a
  for (int i = 0; i < model_.nq; ++i) {
    const int dof = arm_dof_[i];
    double tau = tau_[static_cast<std::size_t>(dof)];
    // Model-based compensation: gravity + Coriolis (qfrc_bias) and the joints' viscous
    // friction (qfrc_passive), so the PD only handles what the model does not know.
    if (c.gravity_compensation) tau += d_->qfrc_bias[dof] - d_->qfrc_passive[dof];
    const double lim = options_.arm.torque_limit_Nm[static_cast<std::size_t>(i)];
    d_->qfrc_applied[dof] = std::clamp(tau, -lim, lim);
  }
  for (int s = 0; s < 2; ++s) d_->ctrl[finger_act_[s]] = pressure_ * g.finger_force_N;

  mj_step2(m_, d_);
  q_ref_ = q_next;
  scan_contacts(h);
}

void MujocoSlave::scan_contacts(double h) noexcept {
  ContactInfo info;
  info.contacts = d_->ncon;
  const int left_body = m_->geom_bodyid[pad_geom_[0]], right_body = m_->geom_bodyid[pad_geom_[1]];
  for (int k = 0; k < d_->ncon; ++k) {
    const mjContact& con = d_->contact[k];
    const int g1 = con.geom1, g2 = con.geom2;
    const int other = g1 == object_geom_ ? g2 : (g2 == object_geom_ ? g1 : -1);
    if (other >= 0) {
      const int b = m_->geom_bodyid[other];
      if (b == left_body) info.left_pad_on_object = true;
      if (b == right_body) info.right_pad_on_object = true;
      if (other == table_geom_) info.object_on_table = true;
    }
    const int robot = g1 == table_geom_ ? g2 : (g2 == table_geom_ ? g1 : -1);
    if (robot >= 0) {
      const int b = m_->geom_bodyid[robot];
      if (b >= robot_geom_begin_ && b < robot_geom_end_) info.robot_on_table = true;
    }
  }
  // Speed of the block in the tool frame, both poses from the same kinematics pass.
  const Pose base_T_tool = pose_from(d_->site_xpos + 3 * tool_site_, d_->site_xmat + 9 * tool_site_);
  const Pose base_T_obj = pose_from(d_->xpos + 3 * object_body_, d_->xmat + 9 * object_body_);
  const Pose tool_T_object = base_T_tool.inverse() * base_T_obj;
  if (have_tool_T_object_) {
    const double speed = (tool_T_object.translation() - tool_T_object_prev_.translation()).norm() / h;
    const double alpha = 1.0 - std::exp(-h / 0.02);  // 20 ms low-pass
    rel_speed_filtered_ += alpha * (speed - rel_speed_filtered_);
  }
  tool_T_object_prev_ = tool_T_object;
  have_tool_T_object_ = true;
  info.object_speed_in_gripper_m_s = rel_speed_filtered_;
  if (info.robot_on_table) ++table_contact_ticks_;
  contact_info_ = info;
}

void MujocoSlave::update_state() noexcept {
  const GripperSpec& g = options_.gripper;
  state_.t_s = d_->time;
  for (int i = 0; i < model_.nq; ++i) {
    state_.q[i] = d_->qpos[arm_qpos_[i]];
    state_.qd[i] = d_->qvel[arm_dof_[i]];
  }
  const double s_l = d_->qpos[finger_qpos_[0]], s_r = d_->qpos[finger_qpos_[1]];
  state_.gripper_opening_m = g.max_opening_m - s_l - s_r;
  const double finger_speed = std::abs(d_->qvel[finger_dof_[0]]) + std::abs(d_->qvel[finger_dof_[1]]);
  state_.gripper_closed = valve_closed_ && pressure_ > 0.9 && finger_speed < 0.005;
  const double* qp = d_->qpos + object_qpos_;
  Pose obj = Pose::Identity();
  obj.translation() = Vec3(qp[0], qp[1], qp[2]);
  obj.linear() = Eigen::Quaterniond(qp[3], qp[4], qp[5], qp[6]).normalized().toRotationMatrix();
  state_.base_T_object = obj;
  const ContactInfo& c = contact_info_;
  state_.object_grasped = valve_closed_ && c.left_pad_on_object && c.right_pad_on_object &&
                          c.object_speed_in_gripper_m_s < options_.grasp_relative_speed_m_s;
  state_.table_contact = c.robot_on_table;
}

Pose MujocoSlave::base_T_tool() const noexcept {
  return pose_from(d_->site_xpos + 3 * tool_site_, d_->site_xmat + 9 * tool_site_);
}

Pose MujocoSlave::base_T_flange() const noexcept {
  return pose_from(d_->site_xpos + 3 * flange_site_, d_->site_xmat + 9 * flange_site_);
}

std::unique_ptr<hw::Slave> make_mujoco_slave(const model::Model& model, const PhysicsOptions& options) {
  return std::make_unique<MujocoSlave>(model, options);
}

std::string mujoco_version() { return mj_versionString(); }

}  // namespace nudge::physics
