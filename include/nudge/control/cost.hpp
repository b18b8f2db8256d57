#pragma once
// Joint-limit cost H(q) of Sect. II-C.1 and its gradient.
//   H(q) = k_H Σ h_i,  h_i = (q_i − (q_max,i − q_th))² above the upper threshold,
//                           (q_min,i + q_th − q_i)² below the lower one, 0 otherwise.
#include "nudge/math/types.hpp"

namespace nudge::control {

struct JointLimitCostParams {
  double k_h = 20.0;         // k_H (N·rad⁻² equivalent: cue force per unit cost rate)
  double q_threshold_rad = 0.35;  // q_th: width of the activation band inside each limit
};

struct JointLimitCost {
  JointVec q_min, q_max;
  JointLimitCostParams params;

  double value(const JointVec& q) const noexcept;
  JointVec gradient(const JointVec& q) const noexcept;  // ∂H/∂q
  // H(q) and ∂H/∂q in one pass (the tick's form; equal to value() and gradient()).
  double value_and_gradient(const JointVec& q, JointVec& gradient) const noexcept;
  // Whether any joint is inside its activation band.
  bool active(const JointVec& q) const noexcept;
};

// Any other constraint cost of the slave's joints (table proximity, obstacles). Its gradient
// is added to ∇H(q) in the cues, so the operator feels every constraint through one formula
// (f_i = −∇(H + H_extra)ᵀ J_G⁻¹ n_i). Real-time: no allocation, no exceptions.
class CostTerm {
 public:
  virtual ~CostTerm() = default;
  // Returns the cost at q and writes its gradient.
  virtual double evaluate(const JointVec& q, JointVec& gradient) const noexcept = 0;
};

}  // namespace nudge::control
