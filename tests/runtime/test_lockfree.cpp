#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <thread>
#include <vector>

#include "nudge/runtime/lockfree.hpp"
#include "nudge/runtime/timing.hpp"

using namespace nudge::runtime;

TEST(SpscRing, FifoOrderAndDropsWhenFull) {
  SpscRing<int> r(5);  // rounded up to 8
  EXPECT_EQ(r.capacity(), 8u);
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(r.push(i));
  EXPECT_FALSE(r.push(99));
  EXPECT_EQ(r.dropped(), 1u);
  int v = -1;
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(r.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(r.pop(v));
  EXPECT_TRUE(r.push(8));  // wraps around
  ASSERT_TRUE(r.pop(v));
  EXPECT_EQ(v, 8);
}

TEST(SpscRing, ThreadedSequenceArrivesInOrderWithoutLoss) {
  SpscRing<std::uint64_t> r(64);
  constexpr std::uint64_t kN = 50000;
  std::thread prod([&] {
    for (std::uint64_t i = 0; i < kN;)
      if (r.push(i))
        ++i;
      else
        std::this_thread::yield();  // 2 shared cores: let the consumer run
  });
  std::uint64_t expect = 0, v = 0;
  while (expect < kN)
    if (r.pop(v)) {
      ASSERT_EQ(v, expect);
      ++expect;
    } else {
      std::this_thread::yield();
    }
  prod.join();
  EXPECT_EQ(r.size(), 0u);
}

TEST(TripleBuffer, ReaderGetsNewestValueOnce) {
  TripleBuffer<int> b(7);
  int v = 0;
  EXPECT_FALSE(b.read(v));
  EXPECT_EQ(v, 7);  // initial value
  b.publish(1);
  b.publish(2);
  b.publish(3);
  EXPECT_TRUE(b.read(v));
  EXPECT_EQ(v, 3);
  EXPECT_FALSE(b.read(v));  // nothing newer
  EXPECT_EQ(v, 3);
  b.publish(4);
  EXPECT_EQ(b.latest(), 4);
}

TEST(TripleBuffer, ThreadedReadsAreNeverTornAndMonotone) {
  struct Big {
    std::uint64_t a[32];
  };
  Big init{};
  TripleBuffer<Big> b(init);
  constexpr std::uint64_t kN = 20000;
  std::thread w([&] {
    for (std::uint64_t i = 1; i <= kN; ++i) {
      Big& s = b.write_slot();
      for (auto& x : s.a) x = i;
      b.publish();
    }
  });
  std::uint64_t last = 0;
  Big got{};
  while (last < kN) {
    b.read(got);
    for (auto x : got.a) ASSERT_EQ(x, got.a[0]) << "torn read";
    ASSERT_GE(got.a[0], last);
    last = got.a[0];
  }
  w.join();
}

TEST(TimingHistogram, PercentilesMatchSortedDataAtBinResolution) {
  TimingHistogram h(20000, 1000);
  std::mt19937 rng(3);
  std::lognormal_distribution<double> d(std::log(1.0e6), 0.3);  // around 1 ms
  std::vector<std::int64_t> v;
  for (int i = 0; i < 20000; ++i) {
    const auto x = static_cast<std::int64_t>(d(rng));
    v.push_back(x);
    h.add(x);
  }
  std::sort(v.begin(), v.end());
  const auto s = h.summary();
  EXPECT_EQ(s.count, v.size());
  auto exact = [&](double p) { return static_cast<double>(v[static_cast<std::size_t>(p * (v.size() - 1))]) * 1e-3; };
  EXPECT_NEAR(s.median_us, exact(0.5), 1.01);  // 1 µs bins
  EXPECT_NEAR(s.p99_us, exact(0.99), 1.01);
  EXPECT_DOUBLE_EQ(s.max_us, static_cast<double>(v.back()) * 1e-3);
  EXPECT_DOUBLE_EQ(s.min_us, static_cast<double>(v.front()) * 1e-3);
  EXPECT_EQ(h.count_above(2'000'000),
            static_cast<std::uint64_t>(std::count_if(v.begin(), v.end(), [](auto x) { return x >= 2'000'000; })));
}

TEST(TimingHistogram, OverflowKeepsExactMaximum) {
  TimingHistogram h(10, 1000);  // 0..10 µs
  h.add(500);
  for (int i = 0; i < 10; ++i) h.add(4'000'000 + i);  // all in the overflow bin
  const auto s = h.summary();
  EXPECT_EQ(s.count, 11u);
  EXPECT_DOUBLE_EQ(s.max_us, 4000.009);
  EXPECT_DOUBLE_EQ(s.median_us, 4000.009);  // overflow: reported as the exact maximum
  EXPECT_DOUBLE_EQ(s.min_us, 0.5);
  EXPECT_THROW(TimingHistogram(0, 1000), std::invalid_argument);
}
