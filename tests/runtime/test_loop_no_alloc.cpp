// docs/runtime.md: ControlLoop::step "does no allocation". Checked with the allocation
// counters of tests/support/alloc_counter.hpp, armed around step() only, through every mode
// of the loop (waiting, neutral, resuming, running, paused, watchdog stop, invalid input,
// slave fault, heartbeat stall, acknowledgement), with an object source and an extra cost.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "support/alloc_counter.hpp"
#include "nudge/control/cost.hpp"
#include "nudge/sim/camera.hpp"
#include "support/fakes.hpp"

using namespace nudge;
using namespace nudge::runtime;

namespace {

constexpr TimeNs kMs = 1'000'000;

// A constant-gradient cost so that the extra-cost path of the tick runs.
class PlaneCost final : public control::CostTerm {
 public:
  double evaluate(const JointVec& q, JointVec& gradient) const noexcept override {
    gradient = JointVec::Constant(1e-3);
    return 1e-3 * q.sum();
  }
};

}  // namespace

TEST(RealTime, ControlLoopStepMakesNoHeapAllocationInAnyMode) {
  for (const char* condition : {"S+PV", "T+VV"}) {
    SCOPED_TRACE(condition);
    const model::Model m = model::viper850();
    control::Controller ctl =
        control::make_controller(m, control::default_control_settings(), control::parse_condition(condition));
    test::IntegratorSlave slave;
    slave.reset(test::kHome, test::object_in_front(m, test::kHome));
    test::ScriptedDevice dev;
    LoopConfig cfg;
    cfg.resume_ramp_s = 0.05;
    ControlLoop loop(ctl, slave, dev, cfg);
    sim::ObjectSensorSpec spec;
    spec.noise_position_m = 0.001;
    sim::SimulatedCamera camera(spec, 3, 4);
    loop.set_object_source(&camera);
    PlaneCost cost;
    loop.set_extra_cost(&cost);

    TimeNs now = 5'000 * kMs;
    long news = 0, mallocs = 0;
    bool seen[8] = {};
    auto tick = [&](bool fresh = true) {
      now += kMs;
      if (fresh) dev.sample.t_ns = now;
      nudge_test::g_news = 0;
      nudge_test::g_mallocs = 0;
      nudge_test::g_counting = true;
      const LoopMode mode = loop.step(now);
      nudge_test::g_counting = false;
      news += nudge_test::g_news.load();
      mallocs += nudge_test::g_mallocs.load();
      seen[static_cast<int>(mode)] = true;
      return mode;
    };
    auto ticks = [&](int n, bool fresh = true) {
      for (int i = 0; i < n; ++i) tick(fresh);
    };

    dev.sample.valid = false;
    ticks(3);  // waiting for input
    dev.sample.valid = true;
    dev.sample.x.setZero();
    dev.sample.x[0] = 0.05;  // off-centre: PV waits for neutral
    ticks(5);
    dev.sample.x[0] = 0.0;
    dev.sample.xd.setZero();
    dev.sample.xd[0] = 0.02;  // VV drives with the rate
    ticks(100);               // resuming, then running
    dev.sample.x[0] = 0.01;
    ticks(200);
    LoopCommand pause;
    pause.pause = true;
    loop.submit(pause);
    ticks(20);  // paused
    loop.submit(LoopCommand{});
    ticks(60);
    ticks(20, false);  // stale input: watchdog stop
    ticks(80);         // back, ramping in
    dev.sample.x[1] = std::numeric_limits<double>::quiet_NaN();
    ticks(5);  // invalid sample
    dev.sample.x[1] = 0.0;
    dev.read_ok = false;
    ticks(15);  // missed reads
    dev.read_ok = true;
    dev.write_ok = false;
    ticks(80);  // failed writes while running
    dev.write_ok = true;
    slave.fault_next = true;
    ticks(3);  // slave fault: latched
    slave.fault_next = false;
    loop.acknowledge();
    ticks(100);  // acknowledged, resumes
    slave.freeze_clock = true;
    ticks(30);  // heartbeat stall: latched
    slave.freeze_clock = false;
    loop.acknowledge();
    ticks(20);

    EXPECT_EQ(news, 0);
    if (!NUDGE_TEST_ASAN) {
      EXPECT_EQ(mallocs, 0);
    }
    // Every mode was visited, so every path of step() was measured.
    for (LoopMode mode : {LoopMode::kWaitingForInput, LoopMode::kResuming, LoopMode::kRunning, LoopMode::kPaused,
                          LoopMode::kWatchdogStop, LoopMode::kFault, LoopMode::kSlaveStall})
      EXPECT_TRUE(seen[static_cast<int>(mode)]) << to_string(mode);
    if (std::string(condition) == "S+PV") {
      EXPECT_TRUE(seen[static_cast<int>(LoopMode::kWaitingForNeutral)]);
    }
    const LoopCounters c = loop.counters();
    EXPECT_GT(c.failed_writes, 0u);
    EXPECT_GT(c.invalid_inputs + c.stale_ticks, 0u);
    EXPECT_GT(c.acks_accepted, 0u);
    EXPECT_GT(camera.samples(), 0u);
  }
}
