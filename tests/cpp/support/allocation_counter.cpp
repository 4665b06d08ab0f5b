// Global operator new/delete of the test binaries that check the real-time path allocates
// nothing (test_estimator, test_pipeline, test_tyre: linked in by tests/cpp/CMakeLists.txt),
// counting every allocation. Its own translation unit, so the optimiser does not see
// malloc/free pairs across the replacement.
#include <atomic>
#include <cstdlib>
#include <new>

#include "allocation_counter.hpp"

namespace tyrefric::testing {
std::atomic<long> g_allocations{0};
long allocation_count() noexcept { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace tyrefric::testing

void* operator new(std::size_t size) {
  tyrefric::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
// The nothrow forms too (std::stable_sort's temporary buffer uses them): every allocation is
// counted and new/delete stay one matched pair (AddressSanitizer checks that).
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  tyrefric::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
