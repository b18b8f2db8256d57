#pragma once
// Deterministic in-process model of a lossy, delaying datagram link, for tests and
// simulations of the distributed setup without a network: each sample is lost with
// probability `loss` (a seeded SplitMix64 stream, identical on every platform) or delivered
// after delay_s + U(0, jitter_s). With jitter, samples can overtake each other, as UDP
// datagrams may. Fixed capacity, no allocation.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>

namespace nudge::net {

struct ChannelModelParams {
  double delay_s = 0.0;
  double jitter_s = 0.0;
  double loss = 0.0;  // probability in [0, 1)
  std::uint64_t seed = 1;
};

template <class T, std::size_t Capacity = 1024>
class ChannelModel {
 public:
  explicit ChannelModel(const ChannelModelParams& p = {}) : p_(p), rng_(p.seed) {
    if (!(p.delay_s >= 0.0 && p.jitter_s >= 0.0 && p.loss >= 0.0 && p.loss < 1.0))
      throw std::invalid_argument("ChannelModel: need delay_s >= 0, jitter_s >= 0, loss in [0, 1)");
  }

  void send(const T& value, std::int64_t now_ns) noexcept {
    ++sent_;
    if (uniform() < p_.loss) {
      ++lost_;
      return;
    }
    const double delay = p_.delay_s + p_.jitter_s * uniform();
    if (count_ == Capacity) {  // full: the oldest in flight is dropped
      pop_front();
      ++overflow_;
    }
    // Insert keeping the queue ordered by due time (stable for equal times).
    const std::int64_t due = now_ns + static_cast<std::int64_t>(std::llround(delay * 1e9));
    std::size_t i = count_;
    while (i > 0 && at(i - 1).due > due) {
      at(i) = at(i - 1);
      --i;
    }
    at(i) = Item{due, value};
    ++count_;
  }

  // Calls f(value) for every sample due at or before now, in arrival order.
  template <class F>
  void deliver(std::int64_t now_ns, F&& f) {
    while (count_ > 0 && at(0).due <= now_ns) {
      const T v = at(0).value;
      pop_front();
      f(v);
    }
  }

  std::uint64_t sent() const noexcept { return sent_; }
  std::uint64_t lost() const noexcept { return lost_; }
  std::uint64_t overflow() const noexcept { return overflow_; }
  std::size_t in_flight() const noexcept { return count_; }
  void cut(bool cut_link) noexcept { p_.loss = cut_link ? 1.0 : saved_loss(); }

 private:
  struct Item {
    std::int64_t due = 0;
    T value{};
  };
  Item& at(std::size_t i) noexcept { return q_[(head_ + i) % Capacity]; }
  void pop_front() noexcept {
    head_ = (head_ + 1) % Capacity;
    --count_;
  }
  double saved_loss() const noexcept { return loss_saved_; }
  double uniform() noexcept {  // SplitMix64 -> [0, 1)
    std::uint64_t z = (rng_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }

  ChannelModelParams p_;
  double loss_saved_ = p_.loss;
  std::uint64_t rng_;
  std::array<Item, Capacity> q_{};
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t sent_ = 0, lost_ = 0, overflow_ = 0;
};

}  // namespace nudge::net
