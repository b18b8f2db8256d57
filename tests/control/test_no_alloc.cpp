// The 1 kHz tick must not touch the heap: allocation counters in tests/support/alloc_counter.hpp.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include "support/alloc_counter.hpp"
#include "nudge/control/condition.hpp"
#include "nudge/model/urdf.hpp"
#include "nudge/control/master_dynamics.hpp"
#include "nudge/model/robots.hpp"
#include "test_robot.hpp"

using namespace nudge;
using namespace nudge::control;
using nudge_test::count_allocations;
using nudge_test::Counts;

namespace {

class RisingCost final : public CostTerm {
 public:
  double evaluate(const JointVec& q, JointVec& g) const noexcept override {
    g.setZero();
    g[1] = 2.0;
    return 2.0 * q[1];
  }
};

}  // namespace

// The counters themselves must see what they claim to, or a zero below proves nothing.
TEST(RealTime, AllocationCountersSeeNewAndMalloc) {
  // Through volatile pointers, so the compiler cannot elide the allocation pairs.
  static int* volatile sink_new;
  static void* (*volatile c_malloc)(std::size_t) = &std::malloc;
  static void (*volatile c_free)(void*) = &std::free;
  const Counts c = count_allocations([] {
    sink_new = new int(3);
    delete sink_new;
    c_free(c_malloc(64));
    Eigen::MatrixXd m(40, 40);  // Eigen's dynamic storage: std::malloc, not operator new
    m.setZero();
    volatile double sum = m.sum();
    (void)sum;
  });
  EXPECT_GE(c.news, 1);
  if (NUDGE_TEST_ASAN) GTEST_SKIP() << "malloc interposition disabled under AddressSanitizer";
  EXPECT_GE(c.mallocs, 3);  // new's own malloc, the direct one and Eigen's
}

TEST(RealTime, ControllerTickMakesNoHeapAllocation) {
  const model::Model m = nudge::test::viper_with_gripper();
  const ControlSettings s = default_control_settings();
  for (const Condition& cond : kPaperConditions) {
    Controller c = make_controller(m, s, cond);
    MasterDynamics dev;
    ControlInput in;
    in.q << 0.2, -1.2, 2.6, 0.3, 1.9, -0.4, 0.0;
    in.base_T_object.translation() << 0.6, 0.1, 0.0;
    ControlOutput out;
    Wrench hand = Wrench::Zero();
    hand[0] = 3.0;
    c.step(in, out);  // warm-up outside the count
    const Counts n = count_allocations([&] {
      for (int i = 0; i < 2000; ++i) {
        in.master = dev.state();
        in.master.clutch = (i / 500) % 2 == 1;
        c.step(in, out);
        in.q += out.qd_command * 1e-3;
        dev.step(out.master_wrench, hand, 1e-3);
      }
    });
    EXPECT_EQ(n.news, 0) << to_string(cond);
    EXPECT_EQ(n.mallocs, 0) << to_string(cond);
  }
}

TEST(RealTime, SevenJointControllerTickMakesNoHeapAllocation) {
  // The Franka Panda: the redundant inverse, its null-space projector and the secondary motion,
  // through free motion, the limit zones and a stretched (near-singular, damped) elbow.
  const model::Model m =
      model::from_urdf_file(std::string(NUDGE_SOURCE_DIR) + "/robots/panda.urdf", "panda_link0", "panda_hand_tcp");
  const ControlSettings s = default_control_settings();
  for (const Condition& cond : kPaperConditions) {
    Controller c = make_controller(m, s, cond);
    MasterDynamics dev;
    ControlInput in;
    ControlOutput out;
    Wrench hand = Wrench::Zero();
    hand[0] = 3.0;
    in.q << 0.1, 0.3, 2.75, -1.8, 0.2, 2.0, 0.8;
    in.base_T_object.translation() << 0.5, 0.1, 0.0;
    c.step(in, out);  // warm-up outside the count
    int damped = 0;
    const Counts n = count_allocations([&] {
      for (int i = 0; i < 2000; ++i) {
        if (i == 1000) in.q << 0.1, 0.3, 0.0, -0.075, 0.0, 1.0, 0.0;  // elbow stretched out
        in.master = dev.state();
        in.master.clutch = (i / 500) % 2 == 1;
        c.step(in, out);
        damped += out.inverse.damped ? 1 : 0;
        in.q += out.qd_command * 1e-3;
        dev.step(out.master_wrench, hand, 1e-3);
      }
    });
    EXPECT_EQ(n.news, 0) << to_string(cond);
    EXPECT_EQ(n.mallocs, 0) << to_string(cond);
    EXPECT_GT(damped, 0) << to_string(cond) << ": the near-singular path was not taken";
  }
}

// Whole ticks (controller + master device + slave integration) through every path a tick can
// take, for every condition and for the 3-DoF roll task: free motion, clutch, cues near a
// joint limit with force saturation, a near-singular pose, an extra cost term, no object,
// NaN master and joints, the stop ramp and the resume after it.
TEST(RealTime, EveryPathOfAWholeTickMakesNoHeapAllocation) {
  const model::Model m = nudge::test::viper_with_gripper();
  ControlSettings shared4 = default_control_settings();
  ControlSettings shared3 = shared4;
  shared3.shared_task = TaskKind::kApproachAxisRoll;
  shared3.shared_map.dof = 3;
  shared3.shared_map.axis = {0, 1, 2, 3, 4, 5};
  const RisingCost extra;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const ControlSettings* s : {&shared4, &shared3}) {
    for (const Condition& cond : kPaperConditions) {
      if (s == &shared3 && cond.involvement == Involvement::kTeleop) continue;
      Controller c = make_controller(m, *s, cond);
      MasterDynamics dev;
      JointVec q = JointVec::Zero();
      q << 0.2, -1.2, 2.6, 0.3, 1.9, -0.4, 0.0;
      ControlInput in;
      in.base_T_object.translation() << 0.6, 0.1, 0.0;
      ControlOutput out;
      in.q = q;
      c.step(in, out);  // warm-up outside the count
      const Counts n = count_allocations([&] {
        for (int i = 0; i < 3000; ++i) {
          const int phase = i / 250;
          Wrench hand = Wrench::Zero();
          hand[0] = 3.0;
          hand[2] = -2.0;
          hand[3] = 0.4;
          in.master = dev.state();
          in.q = q;
          in.object_valid = phase != 2;
          in.extra_cost = phase == 3 ? &extra : nullptr;
          in.master.clutch = phase == 4;
          in.stop = phase == 5;
          if (phase == 6 && i % 2 == 0) in.master.xd[1] = nan;
          if (phase == 7 && i % 3 == 0) in.q[3] = nan;
          if (phase == 8) in.q[4] = 0.02 * ((i % 50) - 25) / 25.0;  // across the wrist singularity
          if (phase == 9) in.q[4] = m.q_max[4] - 0.05;               // deep in the cue band
          if (phase == 10) hand *= 40.0;                              // saturating hand force
          c.step(in, out);
          q += out.qd_command * 1e-3;
          dev.step(out.master_wrench, hand, 1e-3);
        }
      });
      EXPECT_EQ(n.news, 0) << to_string(cond) << " dof " << c.task().operator_dof();
      EXPECT_EQ(n.mallocs, 0) << to_string(cond) << " dof " << c.task().operator_dof();
      EXPECT_TRUE(q.allFinite());
    }
  }
}
