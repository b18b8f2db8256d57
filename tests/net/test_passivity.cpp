// Time-domain passivity over a delayed, lossy channel (deterministic ChannelModel).
//
// Benchmark system (1 DoF on master axis x): a 1 kg master with device friction, held by a
// hand modelled as a spring-damper pulling it towards a target behind a stiff virtual wall
// at the slave. The slave follows the received master velocity; its environment (the wall)
// returns a force. With a 2 x 50 ms delay this force-feedback loop is a textbook unstable
// case; the passivity controller must keep the channel's energy non-negative and the motion
// bounded. The energy is checked against independent bookkeeping (work of the forces
// actually applied at the two ports, integrated here, not by the observers).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "nudge/net/channel_model.hpp"
#include "nudge/net/passivity.hpp"

using namespace nudge;
using namespace nudge::net;

namespace {

struct ToSlave {
  double v = 0.0;
  Vec6 energy_in = Vec6::Zero();
};
struct ToMaster {
  double f = 0.0;
  Vec6 energy_in = Vec6::Zero();
};

struct Result {
  double min_channel_energy_J = 0.0;  // observers
  double min_channel_work_J = 0.0;    // independent: ∫ (−f_m v_m + f_s v_s) dt
  double max_speed_late = 0.0;        // |v_m| over the last 3 s
  double max_x = 0.0;
  double final_x = 0.0, final_xs = 0.0;
  double dissipated_J = 0.0;
  std::uint64_t credit_capped = 0;  // axis-ticks a remote energy claim was cut (both sides)
};

Result run(bool pc_enabled, double delay_s, double loss, std::uint64_t seed, double seconds = 10.0) {
  const double dt = 1e-3;
  PassivityParams pp;
  pp.enabled = pc_enabled;
  MasterPassivity mpc(pp, dt);
  SlavePassivity spc(pp, dt);
  ChannelModel<ToSlave> down({delay_s, 0.0, loss, seed});
  ChannelModel<ToMaster> up({delay_s, 0.0, loss, seed + 1});

  const double m = 1.0, b_dev = 2.0;            // master
  const double k_h = 300.0, b_h = 4.0, x_goal = 0.10;  // hand
  const double k_wall = 3000.0, x_wall = 0.05;  // slave environment
  double x = 0.0, v = 0.0, xs = 0.0;
  ToSlave rx_s;   // latest received at the slave (keep last)
  ToMaster rx_m;  // latest received at the master
  Result r;
  double work = 0.0;
  const int n = static_cast<int>(seconds / dt);
  for (int k = 0; k < n; ++k) {
    const std::int64_t now = static_cast<std::int64_t>(k) * 1'000'000;
    // Master tick: render the (passivity-controlled) force, integrate, send.
    up.deliver(now, [&](const ToMaster& s) { rx_m = s; });
    Wrench f_ch = Wrench::Zero();
    f_ch[0] = rx_m.f;
    Vec6 v6 = Vec6::Zero();
    v6[0] = v;
    const Wrench f_m = mpc.filter(f_ch, v6, rx_m.energy_in);
    work += -f_m[0] * v * dt;
    const double f_hand = k_h * (x_goal - x) - b_h * v;
    v += dt * (f_m[0] + f_hand - b_dev * v) / m;
    x += dt * v;
    down.send({v, mpc.energy().in}, now);

    // Slave tick: velocity from the channel (passivity-controlled), environment force.
    down.deliver(now, [&](const ToSlave& s) { rx_s = s; });
    const double f_s = xs > x_wall ? -k_wall * (xs - x_wall) : 0.0;
    Vec6 vin = Vec6::Zero();
    vin[0] = rx_s.v;
    Wrench fs6 = Wrench::Zero();
    fs6[0] = f_s;
    const Vec6 vs = spc.filter(vin, fs6, rx_s.energy_in);
    work += f_s * vs[0] * dt;
    xs += dt * vs[0];
    up.send({f_s, spc.energy().in}, now);

    r.min_channel_energy_J = std::min(r.min_channel_energy_J, channel_energy(mpc.energy(), spc.energy()));
    r.min_channel_work_J = std::min(r.min_channel_work_J, work);
    if (k > n - 3000) r.max_speed_late = std::max(r.max_speed_late, std::abs(v));
    r.max_x = std::max(r.max_x, std::abs(x));
  }
  r.final_x = x;
  r.final_xs = xs;
  r.dissipated_J = mpc.dissipated_J() + spc.dissipated_J();
  r.credit_capped = mpc.remote_credit().capped_ticks() + spc.remote_credit().capped_ticks();
  return r;
}

}  // namespace

TEST(Passivity, WithoutTheControllerTheDelayedLoopGeneratesEnergy) {
  // Sanity check of the benchmark: it must be a case that needs the controller.
  const Result r = run(false, 0.050, 0.05, 11);
  EXPECT_LT(r.min_channel_work_J, -0.5) << "the channel should create energy";
  EXPECT_GT(r.max_speed_late, 0.05) << "and the contact should not settle";
}

TEST(Passivity, ChannelStaysPassiveAndContactSettlesUnderDelayAndLoss) {
  for (double delay : {0.010, 0.050, 0.100}) {
    SCOPED_TRACE(testing::Message() << "one-way delay " << delay << " s, 5 % loss");
    const Result r = run(true, delay, 0.05, 7);
    EXPECT_GE(r.min_channel_energy_J, -1e-9);
    EXPECT_GE(r.min_channel_work_J, -1e-9) << "independent port-work bookkeeping";
    EXPECT_LT(r.max_speed_late, 0.02) << "handle at rest against the wall";
    // Energy bound: the hand spring starts with ½k(x_goal)² and everything else is passive,
    // so the handle cannot swing further than 2 x_goal.
    EXPECT_LT(r.max_x, 0.20) << "bounded motion";
    EXPECT_GT(r.dissipated_J, 0.0);
    EXPECT_EQ(r.credit_capped, 0u) << "honest claims are credited in full";
  }
}

TEST(Passivity, TransparentWhenTheChannelIsIdeal) {
  // No delay, no loss (only the one-tick sample-and-hold of the force path): the damper
  // acts only briefly at the impact, and at rest the force felt equals the wall force
  // (k_h (x_goal − x) = k_wall (x_s − x_wall)). The slave-side damper lets the slave
  // position drift from the master's by a few millimetres (the known TDPA drift).
  const Result r = run(true, 0.0, 0.0, 1, 10.0);
  EXPECT_LT(r.dissipated_J, 0.1);
  const double f_hand = 300.0 * (0.10 - r.final_x), f_wall = 3000.0 * (r.final_xs - 0.05);
  EXPECT_NEAR(f_hand, f_wall, 0.05) << "late speed " << r.max_speed_late;
  EXPECT_LT(std::abs(r.final_x - r.final_xs), 0.006);
}

TEST(Passivity, NonFiniteInputsAreIgnoredNotPropagated) {
  MasterPassivity m;
  Wrench f = Wrench::Zero();
  f[0] = std::nan("");
  Vec6 v = Vec6::Zero();
  v[1] = INFINITY;
  const Wrench out = m.filter(f, v, Vec6::Zero());
  EXPECT_TRUE(out.allFinite());
  EXPECT_TRUE(m.energy().in.allFinite() && m.energy().out.allFinite());
}

TEST(Passivity, DampsExactlyTheEnergyExcess) {
  // Remote input 1 mJ; the channel wants to output 2 N at 0.5 m/s for 1 ms = 1 mJ each tick.
  MasterPassivity m({}, 1e-3);
  Wrench f = Wrench::Zero();
  f[0] = 2.0;
  Vec6 v = Vec6::Zero();
  v[0] = 0.5;
  Vec6 remote = Vec6::Zero();
  remote[0] = 1e-3;
  Wrench out = m.filter(f, v, remote);
  EXPECT_DOUBLE_EQ(out[0], 2.0) << "within budget";
  out = m.filter(f, v, remote);  // budget used up: the damper removes the whole output
  EXPECT_NEAR(out[0], 0.0, 1e-12);
  EXPECT_NEAR(m.energy().out[0], 1e-3, 1e-15);
  EXPECT_NEAR(m.damping()[0], 4.0, 1e-9);  // α = 2 N / 0.5 m/s
}

// A hostile (or broken) slave claims 1e9 J of input at its port. The master port wants to put
// out 5 W (10 N at 0.5 m/s, an active cue). The claim is credited at no more than
// max_remote_power_W = 1 W with 0.5 s banked, so after t s the channel has put out at most
// 0.5 + t J: closed form, against 10 J in 2 s with no bound.
TEST(Passivity, AHugeRemoteEnergyClaimIsCreditedAtABoundedRate) {
  const double dt = 1e-3;
  auto run_claim = [&](double rate_W) {
    PassivityParams p;
    p.max_remote_power_W.setConstant(rate_W);
    p.remote_bank_s = 0.5;
    MasterPassivity m(p, dt);
    Wrench f = Wrench::Zero();
    f[0] = 10.0;
    Vec6 v = Vec6::Zero();
    v[0] = 0.5;
    Vec6 claim = Vec6::Zero();
    claim[0] = 1e9;
    for (int k = 0; k < 2000; ++k) m.filter(f, v, claim);
    return std::make_pair(m.energy().out[0], m.remote_credit());
  };
  const auto [bounded_out, credit] = run_claim(1.0);
  EXPECT_NEAR(bounded_out, 0.5 + 2.0, 2e-3);
  EXPECT_NEAR(credit.credited_J()[0], 0.5 + 1999 * dt, 1e-9);  // the bank, then 1 W from the 2nd tick
  EXPECT_EQ(credit.capped_ticks(), 2000u);
  const auto [unbounded_out, free_credit] = run_claim(INFINITY);
  EXPECT_NEAR(unbounded_out, 10.0, 1e-9) << "no bound: the claim switches the controller off";
  EXPECT_EQ(free_credit.capped_ticks(), 0u);
}

TEST(Passivity, RemoteCreditFollowsAClaimDownAtOnceAndPassesAnHonestBurst) {
  PassivityParams p;
  p.max_remote_power_W.setConstant(1.0);
  p.remote_bank_s = 1.0;
  RemoteEnergyCredit c;
  c.reset(p);
  const double dt = 1e-3;
  // Rising at 0.5 W: credited in full.
  for (int k = 1; k <= 1000; ++k) EXPECT_DOUBLE_EQ(c.update(0, 0.5e-3 * k, p, dt), 0.5e-3 * k);
  // A stalled link: the claim stays at 0.5 J for 0.8 s, then the late samples bring 0.7 J at
  // once, which the bank (at most 1 s at 1 W) covers.
  for (int k = 0; k < 800; ++k) c.update(0, 0.5, p, dt);
  EXPECT_DOUBLE_EQ(c.update(0, 1.2, p, dt), 1.2);
  EXPECT_EQ(c.capped_ticks(), 0u);
  // The peer restarts: its claim drops to zero and is credited as zero at once.
  EXPECT_DOUBLE_EQ(c.update(0, 0.0, p, dt), 0.0);
  // A jump beyond the bank is cut to the bank (1 J).
  EXPECT_NEAR(c.update(0, 100.0, p, dt), 1.0, 1e-12);
  EXPECT_EQ(c.capped_ticks(), 1u);
  // Other axes are independent.
  EXPECT_DOUBLE_EQ(c.credited_J()[3], 0.0);
}

TEST(Passivity, RemoteCreditParametersAreChecked) {
  PassivityParams p;
  p.max_remote_power_W[2] = -1.0;
  EXPECT_THROW(MasterPassivity(p, 1e-3), std::invalid_argument);
  p = {};
  p.max_remote_power_W[0] = std::nan("");
  EXPECT_THROW(SlavePassivity(p, 1e-3), std::invalid_argument);
  p = {};
  p.remote_bank_s = INFINITY;
  EXPECT_THROW(SlavePassivity(p, 1e-3), std::invalid_argument);
}
