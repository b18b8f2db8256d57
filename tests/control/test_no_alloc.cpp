// The 1 kHz tick must not touch the heap. Two counters, armed only inside the measured
// window:
//  - every replaced operator new (C++ allocations: std::vector, std::function, ...);
//  - every malloc/calloc/realloc/aligned allocation, by interposing the C allocator in this
//    executable (the dynamic linker binds all libraries' calls to these definitions) and
//    forwarding to glibc's own entry points (__libc_malloc, ...). Eigen's dynamic matrices
//    and C code allocate through std::malloc, which operator new alone does not see.
// Under AddressSanitizer (scripts/sanitize.sh) the malloc interposition is left out: ASan
// owns malloc, and memory from __libc_malloc would bypass its shadow bookkeeping (a pointer
// ASan allocated and this free() released, or the reverse, is heap corruption). The
// operator-new counter still runs there; the Release build runs both.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>

#include "nudge/control/condition.hpp"
#include "nudge/control/master_dynamics.hpp"
#include "nudge/model/robots.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define NUDGE_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define NUDGE_TEST_ASAN 1
#endif
#endif
#ifndef NUDGE_TEST_ASAN
#define NUDGE_TEST_ASAN 0
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_news{0};
std::atomic<long> g_mallocs{0};
inline void count(std::atomic<long>& c) {
  if (g_counting.load(std::memory_order_relaxed)) c.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

void* operator new(std::size_t n) {
  count(g_news);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

#if !NUDGE_TEST_ASAN
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  count(g_mallocs);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  count(g_mallocs);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  count(g_mallocs);
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  count(g_mallocs);
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  count(g_mallocs);
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  count(g_mallocs);
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr && n != 0) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}
#endif

using namespace nudge;
using namespace nudge::control;

namespace {

struct Counts {
  long news = 0, mallocs = 0;
};

template <class F>
Counts count_allocations(F&& body) {
  g_news = 0;
  g_mallocs = 0;
  g_counting = true;
  body();
  g_counting = false;
  return {g_news.load(), g_mallocs.load()};
}

model::Model robot() {
  Pose tool = Pose::Identity();
  tool.translate(Vec3(0, 0, 0.16));
  return model::viper850(tool);
}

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
  const model::Model m = robot();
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

// Whole ticks (controller + master device + slave integration) through every path a tick can
// take, for every condition and for the 3-DoF roll task: free motion, clutch, cues near a
// joint limit with force saturation, a near-singular pose, an extra cost term, no object,
// NaN master and joints, the stop ramp and the resume after it.
TEST(RealTime, EveryPathOfAWholeTickMakesNoHeapAllocation) {
  const model::Model m = robot();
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
      JointVec q;
      q << 0.2, -1.2, 2.6, 0.3, 1.9, -0.4;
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
