#pragma once
// Counts allocations while `g_counting` is set, to prove that an online path allocates nothing.
// It replaces the global operator new and delete: include it from exactly one source file of a
// test binary.

#include <atomic>
#include <cstdlib>
#include <new>

namespace cfid::testing {
inline std::atomic<bool> g_counting{false};
inline std::atomic<long> g_allocations{0};
}  // namespace cfid::testing

// GCC sees free() on memory from operator new and warns, not knowing that this very file
// replaces operator new with malloc.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t size) {
  if (cfid::testing::g_counting.load(std::memory_order_relaxed)) cfid::testing::g_allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
