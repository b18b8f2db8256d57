#pragma once
// Table-proximity cost: a cost term next to the joint limits (Sect. II-C.1 of the paper).
//
//   H_table(q) = k Σ_p max(0, h_min − h_p(q))²,   h_p(q) = z of point p in F_B − table_top_z
//   ∂H_table/∂q = −2k Σ_p max(0, h_min − h_p) · e_zᵀ J_p(q)
//
// over a few points p fixed to the gripper (the fingertip corners at full opening and the
// palm's lower corners) and the flange, with J_p the positional Jacobian of p. The control
// core's cue f_i = −∇H(q)ᵀ J_G⁻¹ n_i takes any joint-space gradient, so the trial runner
// adds it to the joint-limit gradient:
//
//   JointVec grad = joint_limit_cost.gradient(q) + table_cost.gradient(q);
//   f_i = −grad · (J_G⁻¹ n_i)        (same J_G⁻¹ and n_i the controller already uses)
//
// Purely kinematic (nudge's Model only), so it works with either slave. No allocation.
#include <array>

#include "nudge/control/cost.hpp"
#include "nudge/model/model.hpp"
#include "nudge/physics/options.hpp"

namespace nudge::physics {

struct TableCostParams {
  double k = 2000.0;      // cue scale per m² of intrusion (cost units as the joint-limit H)
  // Activation height above the table: below the block's mid-height (1.5 cm), where the
  // fingertips must go to grasp it, so the cue warns of contact without blocking the grasp.
  double h_min_m = 0.012;
};

class TableCost {
 public:
  static constexpr int kMaxPoints = 12;

  // Points are placed on the gripper described by `gripper` (tool-frame coordinates) and
  // the flange; table height from `scene`.
  TableCost(const model::Model& model, const SceneSpec& scene, const GripperSpec& gripper,
            const TableCostParams& params = TableCostParams{});

  double value(const JointVec& q) const noexcept;
  JointVec gradient(const JointVec& q) const noexcept;
  // Lowest height of the watched points above the table (m), negative when below it.
  double min_height(const JointVec& q) const noexcept;

  int point_count() const noexcept { return n_points_; }
  const Vec3& tool_p_point(int i) const noexcept { return tool_p_points_[static_cast<std::size_t>(i)]; }
  const TableCostParams& params() const noexcept { return params_; }

 private:
  model::Model model_;
  double table_top_z_m_;
  TableCostParams params_;
  std::array<Vec3, kMaxPoints> tool_p_points_{};
  int n_points_ = 0;
};

// The table cost as a cue term of the controller (control::ControlInput::extra_cost).
class TableCostTerm final : public control::CostTerm {
 public:
  explicit TableCostTerm(TableCost cost) : cost_(std::move(cost)) {}
  double evaluate(const JointVec& q, JointVec& gradient) const noexcept override {
    gradient = cost_.gradient(q);
    return cost_.value(q);
  }
  const TableCost& cost() const noexcept { return cost_; }

 private:
  TableCost cost_;
};

}  // namespace nudge::physics
