// Runtime costs: one whole loop tick (device read, watchdog, controller, final check,
// slave, device write, snapshot and log), and the lock-free hand-offs it uses.
// Loop jitter (period, lateness) is measured by `nudge loop`, not here (docs/runtime.md).
#include <benchmark/benchmark.h>

#if NUDGE_HAVE_RUNTIME
#include "nudge/control/condition.hpp"
#include "nudge/hw/slave.hpp"
#include "nudge/model/robots.hpp"
#include "nudge/runtime/loop.hpp"
#if NUDGE_HAVE_DEVICES
#include "nudge/devices/backends.hpp"
#endif

namespace {

using namespace nudge;

class BenchSlave final : public hw::Slave {
 public:
  std::string_view name() const override { return "integrator"; }
  void reset(const JointVec& q0, const Pose& o) override {
    s_ = {};
    s_.q = q0;
    s_.base_T_object = o;
  }
  hw::SlaveStatus step(const hw::SlaveCommand& c, double dt) noexcept override {
    s_.q += c.qd * dt;
    s_.t_s += dt;  // the loop's slave monitor watches this heartbeat
    return hw::SlaveStatus::kOk;
  }
  const hw::SlaveState& state() const noexcept override { return s_; }

 private:
  hw::SlaveState s_;
};

class FreshDevice final : public hw::MasterDevice {
 public:
  std::string_view name() const noexcept override { return "fresh"; }
  hw::DeviceCapabilities capabilities() const override { return {}; }
  void configure(const hw::DeviceConfig&) override {}
  void activate() override {}
  void deactivate() noexcept override {}
  bool active() const noexcept override { return true; }
  bool read(hw::MasterSample& s, hw::TimeNs now) noexcept override {
    s.valid = true;
    s.t_ns = now;
    s.x.setZero();
    s.x[0] = 0.01;
    return true;
  }
  bool write(const Wrench&) noexcept override { return true; }
};

void BM_LoopTick(benchmark::State& st, const char* condition) {
  const auto m = model::viper850();
  auto ctl = control::make_controller(m, control::default_control_settings(), control::parse_condition(condition));
  const JointVec q0 = model::viper850_home();
  model::Data d;
  model::forward_kinematics(m, q0, d);
  Pose obj = d.base_T_tool;
  obj.translation() += d.base_T_tool.linear().col(2) * 0.35;
  BenchSlave slave;
  FreshDevice dev;
  runtime::LoopConfig cfg;
  cfg.log_capacity = 1 << 10;
  runtime::ControlLoop loop(ctl, slave, dev, cfg);
  hw::TimeNs t = 1'000'000'000;
  std::size_t n = 0;
  for (auto _ : st) {
    if (++n % 4096 == 0) {  // restart from home so the arm stays in its workspace
      st.PauseTiming();
      slave.reset(q0, obj);
      loop.drain_log([](const runtime::LogRecord&) {});
      st.ResumeTiming();
    }
    if (n % 512 == 0) loop.drain_log([](const runtime::LogRecord&) {});
    t += 1'000'000;
    benchmark::DoNotOptimize(loop.step(t));
  }
}
BENCHMARK_CAPTURE(BM_LoopTick, shared_pv, "S+PV");
BENCHMARK_CAPTURE(BM_LoopTick, teleop_vv, "T+VV");

void BM_TripleBufferPublishRead(benchmark::State& st) {
  runtime::TripleBuffer<runtime::LoopSnapshot> b;
  runtime::LoopSnapshot out;
  for (auto _ : st) {
    b.write_slot().tick++;
    b.publish();
    benchmark::DoNotOptimize(b.read(out));
  }
}
BENCHMARK(BM_TripleBufferPublishRead);

void BM_SpscRingPushPop(benchmark::State& st) {
  runtime::SpscRing<runtime::LogRecord> r(1024);
  runtime::LogRecord rec, out;
  for (auto _ : st) {
    r.push(rec);
    benchmark::DoNotOptimize(r.pop(out));
  }
}
BENCHMARK(BM_SpscRingPushPop);

void BM_HistogramAdd(benchmark::State& st) {
  runtime::TimingHistogram h;
  std::int64_t v = 0;
  for (auto _ : st) h.add(v = (v + 7919) % 3'000'000);
}
BENCHMARK(BM_HistogramAdd);

#if NUDGE_HAVE_DEVICES
void BM_SimMasterReadWrite(benchmark::State& st) {
  devices::SimMasterDevice dev;
  dev.configure({});
  dev.activate();
  hw::MasterSample s;
  hw::TimeNs t = 0;
  for (auto _ : st) {
    dev.read(s, ++t);
    dev.write(Wrench::Zero());
  }
}
BENCHMARK(BM_SimMasterReadWrite);
#endif

}  // namespace
#endif
