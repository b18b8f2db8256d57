#include "visp_viper850.hpp"

#include <visp3/core/vpMatrix.h>
#include <visp3/robot/vpViper850.h>

namespace nudge_test {

void visp_viper850(const double q[6], double fMe[16], double fJe[36], double eJe[36]) {
  static const vpViper850 robot;
  vpColVector qv(6);
  for (unsigned i = 0; i < 6; ++i) qv[i] = q[i];
  vpHomogeneousMatrix m;
  vpMatrix jf, je;
  robot.get_fMe(qv, m);
  robot.get_fJe(qv, jf);
  robot.get_eJe(qv, je);
  for (unsigned r = 0; r < 4; ++r)
    for (unsigned c = 0; c < 4; ++c) fMe[4 * r + c] = m[r][c];
  for (unsigned r = 0; r < 6; ++r)
    for (unsigned c = 0; c < 6; ++c) {
      fJe[6 * r + c] = jf[r][c];
      eJe[6 * r + c] = je[r][c];
    }
}

void visp_viper850_limits(double q_min[6], double q_max[6]) {
  const vpViper850 robot;
  const vpColVector lo = robot.getJointMin(), hi = robot.getJointMax();
  for (unsigned i = 0; i < 6; ++i) {
    q_min[i] = lo[i];
    q_max[i] = hi[i];
  }
}

}  // namespace nudge_test
