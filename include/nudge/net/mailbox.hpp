#pragma once
// Latest-value mailbox between exactly one writer thread and one reader thread: a triple
// buffer. write() and read() never block, never allocate and never fail; the reader always
// gets the most recent complete value (intermediate ones may be skipped, like DDS
// keep-last-1). T must be copyable without allocating (fixed-size structs).
#include <array>
#include <atomic>
#include <cstdint>

namespace nudge::net {

template <class T>
class Mailbox {
 public:
  // Writer side.
  void write(const T& value) noexcept {
    slots_[back_] = value;
    // Publish the back slot as the middle one; mark it fresh.
    const std::uint8_t old = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = old & kIndex;
    writes_.fetch_add(1, std::memory_order_release);
  }

  // Reader side: true and `out` updated if a value newer than the last read exists.
  bool read(T& out) noexcept {
    if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return false;
    const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & kIndex;
    out = slots_[front_];
    return true;
  }

  // Number of write() calls so far (any thread).
  std::uint64_t writes() const noexcept { return writes_.load(std::memory_order_acquire); }

 private:
  static constexpr std::uint8_t kIndex = 0x3, kFresh = 0x4;
  std::array<T, 3> slots_{};
  std::atomic<std::uint8_t> middle_{1};
  std::uint8_t back_ = 0;   // writer-owned
  std::uint8_t front_ = 2;  // reader-owned
  std::atomic<std::uint64_t> writes_{0};
};

}  // namespace nudge::net
