// CommandGuard direction keeping and the joint-limit cost H(q) against the paper's formula.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "nudge/control/command_guard.hpp"
#include "nudge/control/cost.hpp"
#include "nudge/model/robots.hpp"

inline constexpr int kViperDof = 6;  // the 6-joint Viper S850 these tests drive

using namespace nudge;
using namespace nudge::control;

namespace {

// The Viper S850's own limits (per joint, unequal), as the Controller builds them.
GuardLimits viper_limits() {
  const model::Model m = model::viper850();
  GuardLimits lim;
  lim.q_min = m.q_min;
  lim.q_max = m.q_max;
  lim.qd_max = m.qd_max * 0.5;
  lim.qdd_max = m.qdd_max;
  lim.dt_s = 1e-3;
  return lim;
}

JointVec mid_range(const GuardLimits& lim) { return 0.5 * (lim.q_min + lim.q_max); }

double cosine(const JointVec& a, const JointVec& b) { return a.dot(b) / (a.norm() * b.norm()); }
// |sin| of the angle between a and b: a tighter measure than 1 − cos near parallel.
double sine(const JointVec& a, const JointVec& b) {
  const JointVec bu = b.normalized();
  return (a - a.dot(bu) * bu).norm() / a.norm();
}

// One tick's change within q̈max·dt on every joint (the CommandCheck rule).
::testing::AssertionResult within_accel(const JointVec& prev, const JointVec& cmd, const GuardLimits& lim) {
  for (int i = 0; i < kViperDof; ++i)
    if (std::abs(cmd[i] - prev[i]) > lim.qdd_max[i] * lim.dt_s + 1e-12)
      return ::testing::AssertionFailure() << "joint " << i << " changed by " << cmd[i] - prev[i];
  return ::testing::AssertionSuccess();
}

}  // namespace

// From rest, the acceleration-limited ramp is parallel to the wanted command on every tick,
// as fast as the most constrained joint allows, and reaches it in ceil(max_i |w_i|/(q̈_i dt)).
TEST(CommandGuard, RampFromRestIsParallelToTheWantedCommand) {
  const GuardLimits lim = viper_limits();
  const JointVec q = mid_range(lim);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    JointVec wanted = JointVec::Zero();
    for (int i = 0; i < kViperDof; ++i) wanted[i] = u(rng) * lim.qd_max[i];  // within the velocity limits
    CommandGuard g(lim);
    JointVec prev = JointVec::Zero(), cmd = JointVec::Zero();
    const int ticks = static_cast<int>(std::ceil((wanted.cwiseAbs().array() / (lim.qdd_max.array() * lim.dt_s)).maxCoeff() - 1e-9));
    for (int k = 1; k <= ticks + 3; ++k) {
      const std::uint32_t flags = g.filter(q, wanted, cmd);
      ASSERT_EQ(flags & kGuardPositionBrake, 0u);
      ASSERT_NEAR(cosine(cmd, wanted), 1.0, 1e-12) << "trial " << trial << " tick " << k;
      ASSERT_LE(sine(cmd, wanted), 1e-12) << "trial " << trial << " tick " << k;
      ASSERT_TRUE(within_accel(prev, cmd, lim)) << "trial " << trial << " tick " << k;
      if (k < ticks) {
        // The bound is reached by the most constrained joint: no slower than allowed.
        const double use = ((cmd - prev).cwiseAbs().array() / (lim.qdd_max.array() * lim.dt_s)).maxCoeff();
        ASSERT_NEAR(use, 1.0, 1e-9) << "trial " << trial << " tick " << k;
        ASSERT_TRUE(flags & kGuardAccelLimited);
      }
      prev = cmd;
    }
    EXPECT_LE((cmd - wanted).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
  }
}

// Mid-motion changes of the wanted command along one direction (faster, slower, reversed,
// beyond the velocity limits) keep the command parallel to it on every tick; when the wanted
// direction itself changes, the change of the command is parallel to wanted − previous.
TEST(CommandGuard, MidMotionChangesKeepTheDirection) {
  const GuardLimits lim = viper_limits();
  const JointVec q = mid_range(lim);
  JointVec d = JointVec::Zero();
  d << 0.3, -0.9, 0.5, 1.0, -0.2, 0.7, 0.0;
  CommandGuard g(lim);
  JointVec prev = JointVec::Zero(), cmd = JointVec::Zero();
  for (double scale : {1.0, 2.5, 0.4, -1.5, -0.1, 6.0, 0.0, 3.0}) {
    const JointVec wanted = scale * d;
    for (int k = 0; k < 1500; ++k) {
      g.filter(q, wanted, cmd);
      ASSERT_TRUE(within_accel(prev, cmd, lim)) << "scale " << scale << " tick " << k;
      ASSERT_TRUE((cmd.cwiseAbs().array() <= lim.qd_max.array() * (1 + 1e-12)).all());
      if (cmd.norm() > 1e-9) {
        ASSERT_NEAR(cosine(cmd, d) * (cmd.dot(d) >= 0 ? 1 : -1), 1.0, 1e-12) << "scale " << scale << " tick " << k;
        ASSERT_LE(sine(cmd, d), 1e-12) << "scale " << scale << " tick " << k;
      }
      prev = cmd;
    }
    if (scale == 0.0) {
      EXPECT_EQ(cmd.norm(), 0.0);
    }
  }
  // The wanted direction turns: each change is along wanted − previous.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int turn = 0; turn < 20; ++turn) {
    JointVec wanted = JointVec::Zero();
    for (int i = 0; i < kViperDof; ++i) wanted[i] = u(rng) * lim.qd_max[i];
    for (int k = 0; k < 200; ++k) {
      g.filter(q, wanted, cmd);
      ASSERT_TRUE(within_accel(prev, cmd, lim));
      if ((wanted - prev).norm() > 1e-9 && (cmd - prev).norm() > 1e-12) {
        ASSERT_NEAR(cosine(cmd - prev, wanted - prev), 1.0, 1e-12) << "turn " << turn << " tick " << k;
      }
      prev = cmd;
    }
  }
}

// A non-finite request decelerates all joints together (the path is kept) to rest.
TEST(CommandGuard, NonFiniteRequestStopsAlongThePath) {
  const GuardLimits lim = viper_limits();
  const JointVec q = mid_range(lim);
  JointVec w = JointVec::Zero();
  w << 1.0, -0.5, 0.8, 2.0, -1.5, 0.3, 0.0;
  CommandGuard g(lim);
  JointVec cmd = JointVec::Zero(), prev;
  for (int k = 0; k < 2000; ++k) g.filter(q, w, cmd);
  ASSERT_LE((cmd - w).norm(), 1e-12);
  prev = cmd;
  const JointVec nan = JointVec::Constant(std::numeric_limits<double>::quiet_NaN());
  int ticks = 0;
  while (cmd.norm() > 0.0 && ticks < 1000) {
    EXPECT_TRUE(g.filter(q, nan, cmd) & kGuardNonFinite);
    ASSERT_TRUE(within_accel(prev, cmd, lim));
    if (cmd.norm() > 0.0) {
      ASSERT_LE(sine(cmd, w), 1e-12);
    }
    prev = cmd;
    ++ticks;
  }
  const double need = (w.cwiseAbs().array() / (lim.qdd_max.array() * lim.dt_s)).maxCoeff();
  EXPECT_EQ(ticks, static_cast<int>(std::ceil(need - 1e-9)));
}

// A joint braking before its limit is limited on its own (it stops in time, never passes);
// the joints far from their limits keep their mutual direction.
TEST(CommandGuard, BrakingJointStopsAtItsLimitOthersKeepTheirDirection) {
  const GuardLimits lim = viper_limits();
  JointVec q = mid_range(lim);
  q[2] = lim.q_max[2] - 0.05;  // elbow 0.05 rad below its limit
  JointVec wanted = JointVec::Zero();
  wanted << 0.4, -0.3, 2.0, 0.6, 0.5, -0.8, 0.0;
  CommandGuard g(lim);
  JointVec prev = JointVec::Zero(), cmd = JointVec::Zero();
  bool braked = false;
  double q3_peak = q[2];
  for (int k = 0; k < 600; ++k) {
    const std::uint32_t flags = g.filter(q, wanted, cmd);
    braked = braked || (flags & kGuardPositionBrake);
    ASSERT_TRUE(within_accel(prev, cmd, lim)) << "tick " << k;
    JointVec others = cmd, others_w = wanted;
    others[2] = others_w[2] = 0.0;
    ASSERT_LE(sine(others, others_w), 1e-12) << "tick " << k;
    q += cmd * lim.dt_s;
    q3_peak = std::max(q3_peak, q[2]);
    ASSERT_LE(q[2], lim.q_max[2]) << "tick " << k;
    prev = cmd;
  }
  EXPECT_TRUE(braked);
  EXPECT_GT(q3_peak, lim.q_max[2] - 1e-3);  // it went all the way to its limit
  EXPECT_LT(std::abs(cmd[2]), 1e-9);        // and stopped there
  for (int i = 0; i < kViperDof; ++i) {
    if (i == 2) continue;
    EXPECT_NEAR(cmd[i], wanted[i], 1e-12) << "joint " << i;  // the others got there
  }
}

// The braking rule at its edge, for every joint, both limits, and the two speeds it reads
// (the wanted one and the last command): a speed v toward a limit is cut exactly when
// v·(½v/a + 1.5·dt) exceeds the room left (the header's rule, evaluated here). The guard
// skips the test far from the limits; at and a few ulps around the edge it must not.
TEST(CommandGuard, BrakingStartsExactlyWhereTheRoomRunsOut) {
  const GuardLimits lim = viper_limits();
  const double dt = lim.dt_s;
  for (int i = 0; i < kViperDof; ++i) {
    const double a = lim.qdd_max[i];
    for (const double v_frac : {1.0, 0.999, 0.5}) {
      const double v = lim.qd_max[i] * v_frac;
      const double need = v * (0.5 * v / a + 1.5 * dt);
      for (const double rel : {-1e-6, -1e-12, -4e-16, 0.0, 4e-16, 1e-12, 1e-6, 1e-3}) {
        for (const bool up : {true, false}) {
          for (const bool as_last : {false, true}) {
            JointVec q = mid_range(lim);
            q[i] = up ? lim.q_max[i] - need * (1.0 + rel) : lim.q_min[i] + need * (1.0 + rel);
            const double room = up ? lim.q_max[i] - q[i] : q[i] - lim.q_min[i];  // as the guard rounds it
            JointVec speed = JointVec::Zero();
            speed[i] = up ? v : -v;
            CommandGuard g(lim);
            g.reset(speed);  // the last command, moving toward the limit
            JointVec request = speed, cmd = JointVec::Zero();
            const int j = (i + 1) % kViperDof;
            const double step_j = lim.qdd_max[j] * dt;
            if (as_last) {
              // Joint i asked to rest: only its last speed can need braking. A braking joint
              // leaves the common factor α, which joint j's large change then sets alone.
              request[i] = 0.0;
              request[j] = 10.0 * step_j;
            }
            const std::uint32_t flags = g.filter(q, request, cmd);
            const bool must_brake = need > room;
            SCOPED_TRACE(testing::Message() << "joint " << i << " v " << v << " rel " << rel << (up ? " up" : " down")
                                            << (as_last ? " (last)" : " (wanted)"));
            if (as_last) {
              const double alpha = must_brake ? 0.1 : std::min(0.1, a * dt / v);
              EXPECT_NEAR(cmd[j], alpha * request[j], 1e-12 * step_j);
              const double cmd_i = must_brake ? speed[i] - std::copysign(a * dt, speed[i]) : (1.0 - alpha) * speed[i];
              EXPECT_NEAR(cmd[i], cmd_i, 1e-12);
            } else {
              EXPECT_EQ((flags & kGuardPositionBrake) != 0, must_brake);
              if (!must_brake) EXPECT_EQ(cmd[i], speed[i]);
            }
          }
        }
      }
    }
  }
}

// ------------------------------------------------------------------ joint-limit cost H(q)

namespace {

JointLimitCost viper_cost(double k_h = 20.0, double q_th = 0.35) {
  const model::Model m = model::viper850();
  JointLimitCost c;
  c.q_min = m.q_min;
  c.q_max = m.q_max;
  c.params.k_h = k_h;
  c.params.q_threshold_rad = q_th;
  return c;
}

// The paper's h_i (Sect. II-C.1), written out independently.
double paper_h(double q, double q_min, double q_max, double q_th) {
  if (q >= q_max - q_th) return (q - (q_max - q_th)) * (q - (q_max - q_th));
  if (q <= q_min + q_th) return (q_min + q_th - q) * (q_min + q_th - q);
  return 0.0;
}

}  // namespace

// At the band edges q_max − q_th ± ε and q_min + q_th ± ε: exactly zero cost and gradient
// inside, k_H ε² and ±2 k_H ε outside, on that joint only.
TEST(JointLimitCost, BandEdgesClosedForm) {
  for (double k_h : {20.0, 3.5}) {
    for (double q_th : {0.35, 0.1}) {
      const JointLimitCost c = viper_cost(k_h, q_th);
      const JointVec mid = 0.5 * (c.q_min + c.q_max);
      ASSERT_EQ(c.value(mid), 0.0);
      for (int i = 0; i < kViperDof; ++i) {
        const double hi = c.q_max[i] - q_th, lo = c.q_min[i] + q_th;
        for (double eps : {1e-6, 1e-4, 1e-2, 0.2, 0.5}) {
          JointVec q = mid;
          // Inside the free region (eps < the half-width of the free region for every joint).
          q[i] = hi - eps;
          EXPECT_EQ(c.value(q), 0.0) << i << " " << eps;
          EXPECT_EQ(c.gradient(q).norm(), 0.0) << i << " " << eps;
          EXPECT_FALSE(c.active(q));
          q[i] = lo + eps;
          EXPECT_EQ(c.value(q), 0.0) << i << " " << eps;
          EXPECT_EQ(c.gradient(q).norm(), 0.0) << i << " " << eps;
          // Outside: quadratic growth, gradient pointing away from the free region.
          q[i] = hi + eps;
          const double e_hi = q[i] - hi;  // eps as represented after rounding
          EXPECT_NEAR(c.value(q), k_h * e_hi * e_hi, 1e-12) << i << " " << eps;
          JointVec g_expected = JointVec::Zero();
          g_expected[i] = 2.0 * k_h * e_hi;
          EXPECT_LE((c.gradient(q) - g_expected).norm(), 1e-12) << i << " " << eps;
          EXPECT_NEAR(e_hi, eps, 1e-15 * 8);
          EXPECT_TRUE(c.active(q));
          q[i] = lo - eps;
          const double e_lo = lo - q[i];
          EXPECT_NEAR(c.value(q), k_h * e_lo * e_lo, 1e-12) << i << " " << eps;
          g_expected[i] = -2.0 * k_h * e_lo;
          EXPECT_LE((c.gradient(q) - g_expected).norm(), 1e-12) << i << " " << eps;
          EXPECT_TRUE(c.active(q));
        }
        // Exactly on the edge: zero (H is C¹ there).
        JointVec q = mid;
        q[i] = hi;
        EXPECT_EQ(c.value(q), 0.0);
        EXPECT_EQ(c.gradient(q).norm(), 0.0);
        q[i] = lo;
        EXPECT_EQ(c.value(q), 0.0);
        EXPECT_EQ(c.gradient(q).norm(), 0.0);
      }
    }
  }
}

// Quadratic growth: H(ε)/ε² = k_H at every depth, including beyond the limit itself.
TEST(JointLimitCost, GrowsQuadraticallyBeyondTheThreshold) {
  const JointLimitCost c = viper_cost();
  const JointVec mid = 0.5 * (c.q_min + c.q_max);
  for (int i = 0; i < kViperDof; ++i) {
    for (double eps : {0.01, 0.1, 0.35, 0.6}) {  // 0.6 > q_th: past the joint limit
      JointVec q = mid;
      q[i] = c.q_max[i] - 0.35 + eps;
      EXPECT_NEAR(c.value(q) / (eps * eps), 20.0, 1e-9) << i << " " << eps;
      q[i] = c.q_min[i] + 0.35 - eps;
      EXPECT_NEAR(c.value(q) / (eps * eps), 20.0, 1e-9) << i << " " << eps;
    }
  }
}

// Random configurations across the whole range (several joints in their bands at once):
// H against the paper's sum, ∇H against a central finite difference of H.
TEST(JointLimitCost, SumAndGradientMatchThePaperAndFiniteDifferences) {
  const JointLimitCost c = viper_cost();
  std::mt19937 rng(3);
  int active = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    JointVec q = JointVec::Zero();
    for (int i = 0; i < kViperDof; ++i) {
      std::uniform_real_distribution<double> u(c.q_min[i] - 0.1, c.q_max[i] + 0.1);
      q[i] = u(rng);
    }
    double h = 0.0;
    for (int i = 0; i < kViperDof; ++i) h += paper_h(q[i], c.q_min[i], c.q_max[i], 0.35);
    EXPECT_NEAR(c.value(q), 20.0 * h, 1e-12 * std::max(1.0, h));
    const JointVec g = c.gradient(q);
    for (int i = 0; i < kViperDof; ++i) {
      const double step = 1e-6;
      const double edge_dist = std::min(std::abs(q[i] - (c.q_max[i] - 0.35)), std::abs(q[i] - (c.q_min[i] + 0.35)));
      if (edge_dist < 2 * step) continue;  // the FD would straddle the kink of the second derivative
      JointVec qp = q, qm = q;
      qp[i] += step;
      qm[i] -= step;
      const double fd = (c.value(qp) - c.value(qm)) / (2 * step);
      EXPECT_NEAR(g[i], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "trial " << trial << " joint " << i;
    }
    active += c.active(q);
    EXPECT_EQ(c.active(q), h > 0.0 || g.norm() > 0.0);
    // The tick's one-pass form: bit for bit the two separate ones.
    JointVec g_one = JointVec::Constant(7.0);
    EXPECT_EQ(c.value_and_gradient(q, g_one), c.value(q));
    EXPECT_EQ(g_one, g);
  }
  EXPECT_GT(active, 500);  // the sample did exercise the bands
}
