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
}

double finite_or_zero(double x) { return std::isfinite(x) ? x : 0.0; }

}  // namespace

MasterPassivity::MasterPassivity(const PassivityParams& p, double dt_s) : p_(p), dt_(dt_s) { check(p, dt_s); }

void MasterPassivity::reset() noexcept {
  e_ = {};
  alpha_.setZero();
  dissipated_ = 0.0;
}

Wrench MasterPassivity::filter(const Wrench& f_channel, const Vec6& v_m, const Vec6& remote_in) noexcept {
  Wrench f;
  for (int i = 0; i < 6; ++i) {
    double fi = finite_or_zero(f_channel[i]);
    const double vi = finite_or_zero(v_m[i]);
    const double remote = finite_or_zero(remote_in[i]);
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

SlavePassivity::SlavePassivity(const PassivityParams& p, double dt_s) : p_(p), dt_(dt_s) { check(p, dt_s); }

void SlavePassivity::reset() noexcept {
  e_ = {};
  beta_.setZero();
  dissipated_ = 0.0;
}

Vec6 SlavePassivity::filter(const Vec6& v_channel, const Wrench& f_s, const Vec6& remote_in) noexcept {
  Vec6 v;
  for (int i = 0; i < 6; ++i) {
    double vi = finite_or_zero(v_channel[i]);
    const double fi = finite_or_zero(f_s[i]);
    const double remote = finite_or_zero(remote_in[i]);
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
