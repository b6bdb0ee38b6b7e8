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

namespace cfid::testing {
inline void* CountedMalloc(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return std::malloc(size == 0 ? 1 : size);
}
}  // namespace cfid::testing

void* operator new(std::size_t size) {
  if (void* p = cfid::testing::CountedMalloc(size)) return p;
  throw std::bad_alloc();
}
// The nothrow forms too (std::stable_sort's temporary buffer uses them): the standard's default
// calls the replaced operator new, but AddressSanitizer supplies its own, whose blocks the
// replaced delete would then free with free() (scripts/sanitize.sh: alloc-dealloc-mismatch).
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return cfid::testing::CountedMalloc(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
