#include "nudge/physics/table_cost.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace nudge::physics {

TableCost::TableCost(const model::Model& model, const SceneSpec& scene, const GripperSpec& g,
                     const TableCostParams& params)
    : model_(model), table_top_z_m_(scene.table_top_z_m), params_(params) {
  if (!std::isfinite(params.k) || params.k < 0.0) throw std::invalid_argument("table cost: k must be >= 0");
  if (!std::isfinite(params.h_min_m) || params.h_min_m <= 0.0)
    throw std::invalid_argument("table cost: h_min_m must be > 0");
  if (!std::isfinite(scene.table_top_z_m)) throw std::invalid_argument("table cost: non-finite table height");
  // Fingertip corners at full opening (at O_G's height along the approach axis z_G) and
  // the palm's corners, in the tool frame (same geometry as the MJCF gripper).
  const double x_out = 0.5 * g.max_opening_m + 2.0 * g.pad_half_size_m.x();
  auto add = [&](const Vec3& p) { tool_p_points_[static_cast<std::size_t>(n_points_++)] = p; };
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) add(Vec3(sx * x_out, sy * g.pad_half_size_m.y(), 0.0));
  const Vec3& ph = g.palm_half_size_m;
  const double palm_z = -g.finger_length_m - ph.z();
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) add(Vec3(sx * ph.x(), sy * ph.y(), palm_z + sz * ph.z()));
}

double TableCost::value(const JointVec& q) const noexcept {
  model::Data data;
  model::forward_kinematics(model_, q, data);
  double h_total = 0.0;
  for (int k = 0; k < n_points_; ++k) {
    const double h = (data.base_T_tool * tool_p_points_[static_cast<std::size_t>(k)]).z() - table_top_z_m_;
    const double e = params_.h_min_m - h;
    if (e > 0.0) h_total += params_.k * e * e;
  }
  return h_total;
}

JointVec TableCost::gradient(const JointVec& q) const noexcept {
  model::Data data;
  model::forward_kinematics(model_, q, data);
  JointVec grad = JointVec::Zero();
  for (int k = 0; k < n_points_; ++k) {
    const Vec3 p = data.base_T_tool * tool_p_points_[static_cast<std::size_t>(k)];
    const double e = params_.h_min_m - (p.z() - table_top_z_m_);
    if (e <= 0.0) continue;
    // ∂h/∂q_i = e_z · (z_i × (p − o_i)) (revolute) or e_z · z_i (prismatic).
    for (int i = 0; i < model_.nq; ++i) {
      const Pose& f = data.base_T_joint[static_cast<std::size_t>(i)];
      const Vec3 z = f.linear().col(2);
      const double dh = model_.joints[static_cast<std::size_t>(i)].type == model::JointType::kRevolute
                            ? z.cross(p - f.translation()).z()
                            : z.z();
      grad[i] += -2.0 * params_.k * e * dh;
    }
  }
  return grad;
}

double TableCost::min_height(const JointVec& q) const noexcept {
  model::Data data;
  model::forward_kinematics(model_, q, data);
  double h_min = std::numeric_limits<double>::infinity();
  for (int k = 0; k < n_points_; ++k)
    h_min = std::min(h_min, (data.base_T_tool * tool_p_points_[static_cast<std::size_t>(k)]).z() - table_top_z_m_);
  return h_min;
}

}  // namespace nudge::physics
