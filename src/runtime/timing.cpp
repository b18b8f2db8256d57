#include "nudge/runtime/timing.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace nudge::runtime {

TimingHistogram::TimingHistogram(std::size_t bins, std::int64_t bin_ns) : bins_(bins), bin_ns_(bin_ns) {
  if (bins == 0 || bin_ns <= 0) throw std::invalid_argument("TimingHistogram: bins and bin_ns must be positive");
  counts_ = std::make_unique<std::atomic<std::uint64_t>[]>(bins + 1);
  clear();
}

void TimingHistogram::add(std::int64_t v) noexcept {
  const std::int64_t idx = v <= 0 ? 0 : v / bin_ns_;
  const std::size_t i = idx >= static_cast<std::int64_t>(bins_) ? bins_ : static_cast<std::size_t>(idx);
  counts_[i].fetch_add(1, std::memory_order_relaxed);
  count_.fetch_add(1, std::memory_order_relaxed);
  sum_.fetch_add(v, std::memory_order_relaxed);
  // Single writer: plain load/compare/store is enough for min/max.
  if (v < min_.load(std::memory_order_relaxed)) min_.store(v, std::memory_order_relaxed);
  if (v > max_.load(std::memory_order_relaxed)) max_.store(v, std::memory_order_relaxed);
}

void TimingHistogram::clear() noexcept {
  for (std::size_t i = 0; i <= bins_; ++i) counts_[i].store(0, std::memory_order_relaxed);
  count_.store(0);
  sum_.store(0);
  min_.store(INT64_MAX);
  max_.store(INT64_MIN);
}

std::uint64_t TimingHistogram::count_above(std::int64_t threshold_ns) const noexcept {
  // Bins whose lower edge is >= threshold (bin resolution).
  std::uint64_t n = 0;
  const std::int64_t first = threshold_ns <= 0 ? 0 : (threshold_ns + bin_ns_ - 1) / bin_ns_;
  for (std::size_t i = static_cast<std::size_t>(std::min<std::int64_t>(first, static_cast<std::int64_t>(bins_)));
       i <= bins_; ++i)
    n += counts_[i].load(std::memory_order_relaxed);
  return n;
}

TimingSummary TimingHistogram::summary() const {
  TimingSummary s;
  s.count = count_.load(std::memory_order_relaxed);
  if (s.count == 0) return s;
  const double mx = static_cast<double>(max_.load(std::memory_order_relaxed));
  s.min_us = static_cast<double>(min_.load(std::memory_order_relaxed)) * 1e-3;
  s.max_us = mx * 1e-3;
  s.mean_us = static_cast<double>(sum_.load(std::memory_order_relaxed)) / static_cast<double>(s.count) * 1e-3;
  // Percentile = upper edge of the bin holding the rank, capped by the exact maximum.
  auto pct = [&](double p) {
    const auto rank = static_cast<std::uint64_t>(p * static_cast<double>(s.count - 1)) + 1;
    std::uint64_t acc = 0;
    for (std::size_t i = 0; i <= bins_; ++i) {
      acc += counts_[i].load(std::memory_order_relaxed);
      if (acc >= rank) {
        if (i == bins_) return mx * 1e-3;
        return std::min(static_cast<double>((static_cast<std::int64_t>(i) + 1) * bin_ns_), mx) * 1e-3;
      }
    }
    return mx * 1e-3;
  };
  s.median_us = pct(0.5);
  s.p99_us = pct(0.99);
  s.p999_us = pct(0.999);
  return s;
}

std::string to_string(const TimingSummary& s) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "n=%llu min=%.1fus median=%.1fus p99=%.1fus p99.9=%.1fus max=%.1fus mean=%.1fus",
                static_cast<unsigned long long>(s.count), s.min_us, s.median_us, s.p99_us, s.p999_us, s.max_us,
                s.mean_us);
  return buf;
}

}  // namespace nudge::runtime
