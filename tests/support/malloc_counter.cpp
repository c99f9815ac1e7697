// Counts the C allocation calls (malloc, calloc, realloc, aligned_alloc, posix_memalign,
// memalign) made by the code linked into a benchmark program. Eigen's allocator calls
// std::malloc directly, not operator new, and EIGEN_RUNTIME_NO_MALLOC only asserts in builds
// with assertions, so in a Release build an Eigen heap allocation would escape the operator
// new counter of tests/support/alloc_counter.cpp. tests/CMakeLists.txt and
// bench/CMakeLists.txt link the programs with -Wl,--wrap=<function>, which sends every call
// from the linked objects (the header-only library, the benchmarks, the operator new
// replacement) here. Calls made
// inside shared libraries are not seen; none of those is on the real-time path.
#include "malloc_counter.hpp"

#include <cstddef>

namespace {
thread_local std::size_t g_c_allocations = 0;
}

extern "C" {
void* __real_malloc(std::size_t n);
void* __real_calloc(std::size_t count, std::size_t n);
void* __real_realloc(void* p, std::size_t n);
void* __real_aligned_alloc(std::size_t alignment, std::size_t n);
int __real_posix_memalign(void** p, std::size_t alignment, std::size_t n);
void* __real_memalign(std::size_t alignment, std::size_t n);

void* __wrap_malloc(std::size_t n) {
  ++g_c_allocations;
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t count, std::size_t n) {
  ++g_c_allocations;
  return __real_calloc(count, n);
}
void* __wrap_realloc(void* p, std::size_t n) {
  ++g_c_allocations;
  return __real_realloc(p, n);
}
void* __wrap_aligned_alloc(std::size_t alignment, std::size_t n) {
  ++g_c_allocations;
  return __real_aligned_alloc(alignment, n);
}
int __wrap_posix_memalign(void** p, std::size_t alignment, std::size_t n) {
  ++g_c_allocations;
  return __real_posix_memalign(p, alignment, n);
}
void* __wrap_memalign(std::size_t alignment, std::size_t n) {
  ++g_c_allocations;
  return __real_memalign(alignment, n);
}
}

namespace rtmanip::test {
std::size_t c_allocation_count() noexcept { return g_c_allocations; }
}  // namespace rtmanip::test
