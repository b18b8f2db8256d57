// The 1 kHz tick must not touch the heap: count every operator new while it runs.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "nudge/control/condition.hpp"
#include "nudge/control/master_dynamics.hpp"
#include "nudge/model/robots.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace nudge;
using namespace nudge::control;

TEST(RealTime, ControllerTickMakesNoHeapAllocation) {
  Pose tool = Pose::Identity();
  tool.translate(Vec3(0, 0, 0.16));
  const model::Model m = model::viper850(tool);
  const ControlSettings s = default_control_settings();
  for (const Condition& cond : kPaperConditions) {
    Controller c = make_controller(m, s, cond);
    MasterDynamics dev;
    ControlInput in;
    in.q << 0.2, -1.2, 2.6, 0.3, 1.9, -0.4;
    in.base_T_object.translation() << 0.6, 0.1, 0.0;
    ControlOutput out;
    Wrench hand = Wrench::Zero();
    hand[0] = 3.0;
    c.step(in, out);  // warm-up outside the count
    g_allocations = 0;
    g_counting = true;
    for (int i = 0; i < 2000; ++i) {
      in.master = dev.state();
      in.master.clutch = (i / 500) % 2 == 1;
      c.step(in, out);
      in.q += out.qd_command * 1e-3;
      dev.step(out.master_wrench, hand, 1e-3);
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << to_string(cond);
  }
}
