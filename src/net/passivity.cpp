#include "nudge/net/passivity.hpp"

#include <cmath>
#include <stdexcept>

namespace nudge::net {
namespace {

void check(const PassivityParams& p, double dt) {
  if (!(std::isfinite(dt) && dt > 0.0)) throw std::invalid_argument("passivity: dt_s must be > 0");
  if (!p.max_damping.allFinite() || (p.max_damping.array() < 0.0).any())
    throw std::invalid_argument("passivity: max_damping must be finite and >= 0");
  if (!p.max_admittance.allFinite() || (p.max_admittance.array() < 0.0).any())
    throw std::invalid_argument("passivity: max_admittance must be finite and >= 0");
  if (p.max_remote_power_W.hasNaN() || (p.max_remote_power_W.array() < 0.0).any())
    throw std::invalid_argument("passivity: max_remote_power_W must be >= 0 (infinity: no bound)");
  if (!(std::isfinite(p.remote_bank_s) && p.remote_bank_s >= 0.0))
    throw std::invalid_argument("passivity: remote_bank_s must be finite and >= 0");
}

double finite_or_zero(double x) { return std::isfinite(x) ? x : 0.0; }

}  // namespace

void RemoteEnergyCredit::reset(const PassivityParams& p) noexcept {
  credited_.setZero();
  ceiling_ = p.max_remote_power_W * p.remote_bank_s;  // a full bank: honest start-up bursts pass
  capped_ = 0;
}

double RemoteEnergyCredit::update(int i, double claim_J, const PassivityParams& p, double dt_s) noexcept {
  const double rate = p.max_remote_power_W[i];
  // The ceiling rises at the bounded rate and banks at most remote_bank_s of it.
  const double bank_top = credited_[i] + rate * p.remote_bank_s;
  double c = ceiling_[i] + rate * dt_s;
  if (!(c <= bank_top)) c = bank_top;  // (also inf - inf = NaN with an unbounded rate)
  if (std::isnan(c)) c = rate;          // rate = +inf: no bound
  ceiling_[i] = c;
  if (claim_J > c) {
    ++capped_;
    claim_J = c;
  }
  credited_[i] = claim_J;
  return claim_J;
}

MasterPassivity::MasterPassivity(const PassivityParams& p, double dt_s) : p_(p), dt_(dt_s) {
  check(p, dt_s);
  credit_.reset(p_);
}

void MasterPassivity::reset() noexcept {
  e_ = {};
  credit_.reset(p_);
  alpha_.setZero();
  dissipated_ = 0.0;
}

Wrench MasterPassivity::filter(const Wrench& f_channel, const Vec6& v_m, const Vec6& remote_in) noexcept {
  Wrench f;
  for (int i = 0; i < 6; ++i) {
    double fi = finite_or_zero(f_channel[i]);
    const double vi = finite_or_zero(v_m[i]);
    const double remote = credit_.update(i, finite_or_zero(remote_in[i]), p_, dt_);
    alpha_[i] = 0.0;
    const double p_out = fi * vi;  // power the channel would deliver to the master
    if (p_out > 0.0 && p_.enabled) {
      // Passivity observer: the budget left after this tick's output.
      const double w = remote - e_.out[i] - p_out * dt_;
      if (w < 0.0 && std::abs(vi) > p_.min_velocity) {
        double a = -w / (dt_ * vi * vi);
        if (a > p_.max_damping[i]) a = p_.max_damping[i];
        alpha_[i] = a;
        fi -= a * vi;
        dissipated_ += a * vi * vi * dt_;
      }
    }
    const double p = fi * vi;
    if (p > 0.0)
      e_.out[i] += p * dt_;
    else
      e_.in[i] -= p * dt_;
    f[i] = fi;
  }
  return f;
}

SlavePassivity::SlavePassivity(const PassivityParams& p, double dt_s) : p_(p), dt_(dt_s) {
  check(p, dt_s);
  credit_.reset(p_);
}

void SlavePassivity::reset() noexcept {
  e_ = {};
  credit_.reset(p_);
  beta_.setZero();
  dissipated_ = 0.0;
}

Vec6 SlavePassivity::filter(const Vec6& v_channel, const Wrench& f_s, const Vec6& remote_in) noexcept {
  Vec6 v;
  for (int i = 0; i < 6; ++i) {
    double vi = finite_or_zero(v_channel[i]);
    const double fi = finite_or_zero(f_s[i]);
    const double remote = credit_.update(i, finite_or_zero(remote_in[i]), p_, dt_);
    beta_[i] = 0.0;
    const double p_out = -fi * vi;  // power the channel would deliver to the slave
    if (p_out > 0.0 && p_.enabled) {
      const double w = remote - e_.out[i] - p_out * dt_;
      if (w < 0.0 && std::abs(fi) > p_.min_force) {
        double b = -w / (dt_ * fi * fi);
        if (b > p_.max_admittance[i]) b = p_.max_admittance[i];
        beta_[i] = b;
        vi += b * fi;
        dissipated_ += b * fi * fi * dt_;
      }
    }
    const double p = -fi * vi;
    if (p > 0.0)
      e_.out[i] += p * dt_;
    else
      e_.in[i] -= p * dt_;
    v[i] = vi;
  }
  return v;
}

void SlavePassivity::observe(const Vec6& v_channel, const Wrench& f_s) noexcept {
  beta_.setZero();
  for (int i = 0; i < 6; ++i) {
    const double p = -finite_or_zero(f_s[i]) * finite_or_zero(v_channel[i]);
    if (p > 0.0)
      e_.out[i] += p * dt_;
    else
      e_.in[i] -= p * dt_;
  }
}

double channel_energy(const PortEnergy& master, const PortEnergy& slave) noexcept {
  return (master.in + slave.in - master.out - slave.out).sum();
}

}  // namespace nudge::net
