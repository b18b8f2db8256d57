#pragma once
// The 1 kHz tick must not touch the heap. Two counters, armed only inside the measured
// window:
//  - every replaced operator new (C++ allocations: std::vector, std::function, ...);
//  - every malloc/calloc/realloc/aligned allocation, by interposing the C allocator in this
//    executable (the dynamic linker binds all libraries' calls to these definitions) and
//    forwarding to glibc's own entry points (__libc_malloc, ...). Eigen's dynamic matrices
//    and C code allocate through std::malloc, which operator new alone does not see.
// Two ways to arm them:
//  - count_allocations(body): every thread's allocations while body runs;
//  - TickAllocations (a scope): only the allocations of the thread that made it. The ros2
//    slave's step() runs while Cyclone's listener thread deserializes joint states and the
//    slave's writer thread serializes commands, and both of those allocate by design.
// Under AddressSanitizer (scripts/sanitize.sh) the malloc interposition is left out: ASan
// owns malloc, and memory from __libc_malloc would bypass its shadow bookkeeping (a pointer
// ASan allocated and this free() released, or the reverse, is heap corruption). The
// operator-new counter still runs there; the Release build runs both.
//
// Include this header in exactly ONE source file of a test executable: it defines the
// replaced operator new/delete and the C allocator entry points for the whole program.

#include <Eigen/Core>  // first: its <mm_malloc.h> declares posix_memalign, defined below

#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>


#if defined(__SANITIZE_ADDRESS__)
#define NUDGE_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define NUDGE_TEST_ASAN 1
#endif
#endif
#ifndef NUDGE_TEST_ASAN
#define NUDGE_TEST_ASAN 0
#endif

namespace nudge_test {
inline std::atomic<bool> g_counting{false};
inline std::atomic<long> g_news{0};
inline std::atomic<long> g_mallocs{0};
// Static TLS of the executable (initial-exec): reading it never allocates.
inline thread_local bool t_armed = false;
inline thread_local long t_count = 0;
inline void count(std::atomic<long>& c) {
  if (g_counting.load(std::memory_order_relaxed)) c.fetch_add(1, std::memory_order_relaxed);
  if (t_armed) ++t_count;
}
}  // namespace nudge_test

void* operator new(std::size_t n) {
  nudge_test::count(nudge_test::g_news);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// The nothrow forms too (std::stable_sort's temporary buffer uses them): under ASan an
// unreplaced one would come from ASan's own allocator and meet the free() above.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  nudge_test::count(nudge_test::g_news);
  return std::malloc(n ? n : 1);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }

#if !NUDGE_TEST_ASAN
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  nudge_test::count(nudge_test::g_mallocs);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  nudge_test::count(nudge_test::g_mallocs);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  nudge_test::count(nudge_test::g_mallocs);
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  nudge_test::count(nudge_test::g_mallocs);
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  nudge_test::count(nudge_test::g_mallocs);
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  nudge_test::count(nudge_test::g_mallocs);
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr && n != 0) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}
#endif

namespace nudge_test {

struct Counts {
  long news = 0, mallocs = 0;
};

// Counts the allocations of this thread (operator new and the C allocator together) from
// construction to destruction.
class TickAllocations {
 public:
  TickAllocations() {
    t_count = 0;
    t_armed = true;
  }
  ~TickAllocations() { t_armed = false; }
  TickAllocations(const TickAllocations&) = delete;
  TickAllocations& operator=(const TickAllocations&) = delete;
  long count() const { return t_count; }
};

template <class F>
Counts count_allocations(F&& body) {
  g_news = 0;
  g_mallocs = 0;
  g_counting = true;
  body();
  g_counting = false;
  return {g_news.load(), g_mallocs.load()};
}

}  // namespace nudge_test
