#pragma once
// Time-domain passivity for the delayed, lossy master-slave channel (Hannaford & Ryu 2002;
// Ryu, Artigas & Preusche 2010 for the two-port network version with distributed
// observers).
//
// The channel is a two-port per master axis i. Master port: the master sends its velocity
// v_m, the channel returns the force f_m rendered on the handle (impedance causality).
// Slave port: the channel delivers v_s (the delayed v_m) to the slave, which answers with
// the cue force f_s (admittance causality). Power INTO the channel is −f_m·v_m at the master
// port and +f_s·v_s at the slave port; without delay or loss they cancel. With delay the
// channel can generate energy; it stays passive iff, at each port, the energy it has put out
// never exceeds the energy the other port has put in:
//
//     E_out,M(k) ≤ E_in,S(k − T)      E_out,S(k) ≤ E_in,M(k − T)
//
// Each side observes its own E_in / E_out, sends E_in with every sample, and a passivity
// controller (an adaptive damper) removes any excess at its output: the master adds
// −α v_m to the force, the slave adds β f_s to the velocity. E_in of the other side is
// monotone, so a delayed or lost value is only conservative.
//
// Real-time: no allocation, no exceptions.
#include <cstdint>

#include "nudge/math/types.hpp"

namespace nudge::net {

struct PassivityParams {
  bool enabled = true;               // false: observe only (for comparison)
  Vec6 max_damping = (Vec6() << 500, 500, 500, 5, 5, 5).finished();  // α_max per axis (N·s/m, N·m·s/rad)
  Vec6 max_admittance = (Vec6() << 0.5, 0.5, 0.5, 50, 50, 50).finished();  // β_max per axis (m/(N·s), rad/(N·m·s))
  double min_velocity = 1e-6;        // below this |v| the damper cannot act (power ≈ 0 anyway)
  double min_force = 1e-9;
  // The other side's E_in is only a claim: a faulty or hostile peer could send 1e9 J and so
  // switch this side's controller off. It is credited no faster than a real port could take
  // energy in: max_remote_power_W per axis, with up to remote_bank_s of that rate saved while
  // the claim is flat (an honest burst after a stalled link is credited at once). So a peer
  // gains at most max_remote_power_W · remote_bank_s at once and max_remote_power_W after.
  // Defaults: the Virtuose-class cue limits (30 N, 3 N·m) at 2 m/s and 10 rad/s.
  Vec6 max_remote_power_W = (Vec6() << 60, 60, 60, 30, 30, 30).finished();
  double remote_bank_s = 1.0;
};

// What a peer's E_in claim is credited with, per axis (PassivityParams::max_remote_power_W).
// It follows a claim down at once (a restarted peer) and up at the bounded rate.
class RemoteEnergyCredit {
 public:
  void reset(const PassivityParams& p) noexcept;
  // One tick of dt_s: the credited energy of axis i for this claim.
  double update(int i, double claim_J, const PassivityParams& p, double dt_s) noexcept;
  const Vec6& credited_J() const noexcept { return credited_; }
  std::uint64_t capped_ticks() const noexcept { return capped_; }  // axis-ticks a claim was cut

 private:
  Vec6 credited_ = Vec6::Zero();
  Vec6 ceiling_ = Vec6::Zero();
  std::uint64_t capped_ = 0;
};

struct PortEnergy {
  Vec6 in = Vec6::Zero();   // energy that entered the channel at this port (J), per axis
  Vec6 out = Vec6::Zero();  // energy the channel put out at this port (J), per axis
};

// Master side: filters the force the channel renders on the handle.
class MasterPassivity {
 public:
  explicit MasterPassivity(const PassivityParams& p = {}, double dt_s = 1e-3);
  void reset() noexcept;
  // f_channel: force from the slave's cues (master axes); v_m: handle velocity now;
  // remote_in: latest E_in of the slave port. Returns the force to render.
  Wrench filter(const Wrench& f_channel, const Vec6& v_m, const Vec6& remote_in) noexcept;
  const PortEnergy& energy() const noexcept { return e_; }
  const Vec6& damping() const noexcept { return alpha_; }  // α applied in the last tick
  double dissipated_J() const noexcept { return dissipated_; }
  const RemoteEnergyCredit& remote_credit() const noexcept { return credit_; }

 private:
  PassivityParams p_;
  double dt_;
  PortEnergy e_;
  RemoteEnergyCredit credit_;
  Vec6 alpha_ = Vec6::Zero();
  double dissipated_ = 0.0;
};

// Slave side: filters the velocity the channel delivers to the slave.
class SlavePassivity {
 public:
  explicit SlavePassivity(const PassivityParams& p = {}, double dt_s = 1e-3);
  void reset() noexcept;
  // v_channel: received master velocity; f_s: the slave's cue force (master axes) for this
  // tick; remote_in: latest E_in of the master port. Returns the velocity to use.
  Vec6 filter(const Vec6& v_channel, const Wrench& f_s, const Vec6& remote_in) noexcept;
  // When the slave cannot act on the velocity (e.g. position-velocity coupling, where λ
  // follows x_M), it still observes the port.
  void observe(const Vec6& v_channel, const Wrench& f_s) noexcept;
  const PortEnergy& energy() const noexcept { return e_; }
  const Vec6& admittance() const noexcept { return beta_; }
  double dissipated_J() const noexcept { return dissipated_; }
  const RemoteEnergyCredit& remote_credit() const noexcept { return credit_; }

 private:
  PassivityParams p_;
  double dt_;
  PortEnergy e_;
  RemoteEnergyCredit credit_;
  Vec6 beta_ = Vec6::Zero();
  double dissipated_ = 0.0;
};

// Energy stored in the channel according to both observers: E_in,M + E_in,S − E_out,M −
// E_out,S. Passive channel: never below zero (summed over axes).
double channel_energy(const PortEnergy& master, const PortEnergy& slave) noexcept;

}  // namespace nudge::net
