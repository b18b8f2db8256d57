// ViSP side of bench_anchors.cpp (see anchors_visp.hpp). Built as C++17.
#include "anchors_visp.hpp"

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpVelocityTwistMatrix.h>
#include <visp3/robot/vpViper850.h>

namespace nudge_bench {
namespace {

const vpViper850& robot() {
  static const vpViper850 r;
  return r;
}

}  // namespace

void visp_tool_kinematics(const double q[6], double tool_z_m, bool pinv, double base_T_tool[16], double j_inv[36]) {
  vpColVector qv(6);
  for (unsigned i = 0; i < 6; ++i) qv[i] = q[i];
  vpHomogeneousMatrix fMe;
  vpMatrix eJe;
  robot().get_fMe(qv, fMe);
  robot().get_eJe(qv, eJe);
  const vpHomogeneousMatrix eMt(0, 0, tool_z_m, 0, 0, 0);
  const vpHomogeneousMatrix fMt = fMe * eMt;
  // Twist of the tool origin in the tool frame: tVe · eJe.
  const vpVelocityTwistMatrix tVe(eMt.inverse());
  const vpMatrix tJt = tVe * eJe;
  const vpMatrix inv = pinv ? tJt.pseudoInverse() : tJt.inverseByLU();
  for (unsigned r = 0; r < 4; ++r)
    for (unsigned c = 0; c < 4; ++c) base_T_tool[4 * r + c] = fMt[r][c];
  for (unsigned r = 0; r < 6; ++r)
    for (unsigned c = 0; c < 6; ++c) j_inv[6 * r + c] = inv[r][c];
}

void visp_fk_jacobian(const double q[6], double fMe[16], double eJe[36]) {
  vpColVector qv(6);
  for (unsigned i = 0; i < 6; ++i) qv[i] = q[i];
  vpHomogeneousMatrix m;
  vpMatrix j;
  robot().get_fMe(qv, m);
  robot().get_eJe(qv, j);
  for (unsigned r = 0; r < 4; ++r)
    for (unsigned c = 0; c < 4; ++c) fMe[4 * r + c] = m[r][c];
  for (unsigned r = 0; r < 6; ++r)
    for (unsigned c = 0; c < 6; ++c) eJe[6 * r + c] = j[r][c];
}

}  // namespace nudge_bench
