// malloc/calloc/realloc interposed (glibc's __libc_* do the work); see allocation_counter.hpp.
#include "skein/allocation_counter.hpp"

#include <atomic>
#include <cstddef>

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
inline void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" void* malloc(size_t n) {
  note();
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b) {
  note();
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n) {
  note();
  return __libc_realloc(p, n);
}

namespace skein {
AllocationCount::AllocationCount() {
  g_allocations = 0;
  g_counting = true;
}
AllocationCount::~AllocationCount() { g_counting = false; }
long AllocationCount::count() const { return g_allocations.load(); }
}  // namespace skein
