#pragma once
// Lock-free hand-off between the real-time loop and other threads. Fixed capacity,
// preallocated at construction; push/pop/publish/read never allocate, lock or throw.
//
// SpscRing<T>: single-producer/single-consumer FIFO (logs from the tick to a writer thread).
// TripleBuffer<T>: "latest value" slot for one writer and one reader (state snapshots to
//   the UI, commands and device samples from other threads): the writer never waits and
//   the reader always gets the newest complete value, never a torn one.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <stdexcept>

namespace nudge::runtime {

inline constexpr std::size_t kCacheLine = 64;

template <typename T>
class SpscRing {
 public:
  // capacity is rounded up to a power of two (>= 2).
  explicit SpscRing(std::size_t capacity) {
    std::size_t c = 2;
    while (c < capacity) c <<= 1;
    mask_ = c - 1;
    slots_ = std::make_unique<T[]>(c);
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  std::size_t capacity() const noexcept { return mask_ + 1; }

  // Producer side. Returns false (and counts a drop) when full: the producer never waits.
  bool push(const T& v) noexcept {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_cache_ > mask_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (h - tail_cache_ > mask_) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
    }
    slots_[h & mask_] = v;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }

  // Consumer side.
  bool pop(T& out) noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (t == head_cache_) return false;
    }
    out = slots_[t & mask_];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }

  // Approximate (exact when called from either end while the other is idle).
  std::size_t size() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::unique_ptr<T[]> slots_;
  std::size_t mask_ = 0;
  alignas(kCacheLine) std::atomic<std::size_t> head_{0};
  std::size_t tail_cache_ = 0;  // producer's copy of tail_
  alignas(kCacheLine) std::atomic<std::size_t> tail_{0};
  std::size_t head_cache_ = 0;  // consumer's copy of head_
  alignas(kCacheLine) std::atomic<std::uint64_t> dropped_{0};
};

// Three slots: the writer owns one (back), the reader owns one (front), the third sits in
// the middle. publish() swaps back<->middle and marks it fresh; read() swaps
// middle<->front if fresh. Both are one atomic exchange: wait-free.
template <typename T>
class TripleBuffer {
 public:
  TripleBuffer() = default;
  explicit TripleBuffer(const T& initial) {
    for (auto& s : slots_) s.value = initial;
  }
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  // Writer side: fill write_slot() then publish(), or publish(value).
  T& write_slot() noexcept { return slots_[back_].value; }
  void publish() noexcept {
    const std::uint8_t prev = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = prev & kIndex;
  }
  void publish(const T& v) noexcept {
    write_slot() = v;
    publish();
  }

  // Reader side: true when a value newer than the last read was taken. `out` always
  // receives the newest published value (or the initial one).
  bool read(T& out) noexcept {
    const bool fresh = update();
    out = slots_[front_].value;
    return fresh;
  }
  // Reader side without copying: swaps in the newest value if any and returns it.
  const T& latest() noexcept {
    update();
    return slots_[front_].value;
  }
  bool has_fresh() const noexcept { return (middle_.load(std::memory_order_acquire) & kFresh) != 0; }

 private:
  static constexpr std::uint8_t kFresh = 0x4, kIndex = 0x3;
  bool update() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const std::uint8_t prev = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = prev & kIndex;
    return true;
  }
  struct alignas(kCacheLine) Slot {
    T value{};
  };
  std::array<Slot, 3> slots_{};
  alignas(kCacheLine) std::atomic<std::uint8_t> middle_{1};
  alignas(kCacheLine) std::uint8_t back_ = 0;   // writer-owned
  alignas(kCacheLine) std::uint8_t front_ = 2;  // reader-owned
};

}  // namespace nudge::runtime
