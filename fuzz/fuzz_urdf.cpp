// URDF loading (model::from_urdf_string, urdfdom). Input: an optional first line
// "<base_link> <tip_link>" followed by the URDF text; without it the chain base_link ->
// tool0 is loaded. Errors must be std::invalid_argument / std::runtime_error. An accepted
// model must be usable: finite, ordered limits; finite forward kinematics with a proper
// rotation; a base Jacobian that matches finite differences of the forward kinematics
// (for models of sane size); a finite damped inverse.
#include <algorithm>
#include <stdexcept>

#include "fuzz_common.hpp"
#include "nudge/model/inverse.hpp"
#include "nudge/model/urdf.hpp"


int nudge_fuzz_urdf(const std::uint8_t* data, std::size_t size) {
  using namespace nudge;
  std::string text = fuzz::as_string(data, size);
  std::string base = "base_link", tip = "tool0";
  if (!text.empty() && text[0] != '<') {
    const auto nl = text.find('\n');
    const std::string head = text.substr(0, nl);
    text = nl == std::string::npos ? std::string() : text.substr(nl + 1);
    const auto sp = head.find(' ');
    base = head.substr(0, sp);
    tip = sp == std::string::npos ? std::string() : head.substr(sp + 1);
  }
  model::Model m;
  try {
    m = model::from_urdf_string(text, base, tip);
  } catch (const std::invalid_argument&) {
    return 0;
  } catch (const std::runtime_error&) {
    return 0;
  }
  double scale = 0.0;  // largest constant translation: FD checks only for sane sizes
  NUDGE_FUZZ_CHECK(m.nq == 6 || m.nq == 7, "joint count");
  for (int i = 0; i < m.nq; ++i) {
    const auto& j = m.joints[static_cast<std::size_t>(i)];
    NUDGE_FUZZ_CHECK(std::isfinite(j.q_min) && std::isfinite(j.q_max) && j.q_min < j.q_max, "joint limits");
    NUDGE_FUZZ_CHECK(j.qd_max > 0 && std::isfinite(j.qd_max) && j.qdd_max > 0, "rate limits");
    NUDGE_FUZZ_CHECK(j.parent_T_joint.matrix().allFinite(), "joint transform not finite");
    scale = std::max(scale, j.parent_T_joint.translation().norm());
  }
  scale = std::max(scale, m.last_T_flange.translation().norm());
  JointVec q = JointVec::Zero();
  for (int i = 0; i < m.nq; ++i) {
    const auto& j = m.joints[i];
    q[i] = std::clamp(0.3 + 0.1 * i, j.q_min, j.q_max);
  }
  model::Data d;
  model::forward_kinematics(m, q, d);
  NUDGE_FUZZ_CHECK(d.base_T_tool.matrix().allFinite(), "FK not finite");
  const Mat3 r = d.base_T_flange.linear();
  NUDGE_FUZZ_CHECK((r.transpose() * r - Mat3::Identity()).norm() < 1e-6 * (1.0 + scale), "FK rotation not orthonormal");
  Jacobian jb;
  model::jacobian_base(m, d, model::Frame::kFlange, jb);
  NUDGE_FUZZ_CHECK(jb.allFinite(), "Jacobian not finite");
  if (scale < 100.0) {
    const double h = 1e-6;
    for (int i = 0; i < m.nq; ++i) {
      JointVec qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      model::Data dp, dm;
      model::forward_kinematics(m, qp, dp);
      model::forward_kinematics(m, qm, dm);
      const Vec3 v_fd = (dp.base_T_flange.translation() - dm.base_T_flange.translation()) / (2 * h);
      NUDGE_FUZZ_CHECK((v_fd - jb.col(i).head<3>()).norm() < 1e-5 * (1.0 + scale),
                       "Jacobian does not match finite differences of FK");
    }
  }
  JointInverse inv;
  model::InverseInfo info;
  model::damped_inverse_local(m, d, model::Frame::kFlange, model::DampingParams{}, inv, info);
  NUDGE_FUZZ_CHECK(inv.allFinite(), "damped inverse not finite");
  return 0;
}

NUDGE_FUZZ_ENTRY(urdf)
