#pragma once
// Timing histograms filled from the real-time tick (relaxed atomic counters, fixed bins,
// no allocation after construction) and summarised from any other thread.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

namespace nudge::runtime {

struct TimingSummary {
  std::uint64_t count = 0;
  double min_us = 0.0, median_us = 0.0, p99_us = 0.0, p999_us = 0.0, max_us = 0.0, mean_us = 0.0;
};

// Values in nanoseconds, bins of `bin_ns` from 0 to bins*bin_ns; values above fall into an
// overflow bin (the exact maximum is still tracked). Negative values count into bin 0.
class TimingHistogram {
 public:
  explicit TimingHistogram(std::size_t bins = 20000, std::int64_t bin_ns = 1000);
  void add(std::int64_t value_ns) noexcept;  // real-time safe
  void clear() noexcept;                     // not concurrently with add()
  TimingSummary summary() const;             // percentiles at bin resolution (upper edge)
  std::uint64_t count() const noexcept { return count_.load(std::memory_order_relaxed); }
  std::uint64_t count_above(std::int64_t threshold_ns) const noexcept;
  std::size_t bins() const noexcept { return bins_; }
  std::int64_t bin_ns() const noexcept { return bin_ns_; }

 private:
  std::size_t bins_;
  std::int64_t bin_ns_;
  std::unique_ptr<std::atomic<std::uint64_t>[]> counts_;  // bins_ + 1 (overflow)
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> min_{INT64_MAX}, max_{INT64_MIN};
  std::atomic<std::int64_t> sum_{0};
};

std::string to_string(const TimingSummary& s);  // "n=... median=...us p99=...us max=...us"

}  // namespace nudge::runtime
