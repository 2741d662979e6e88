#pragma once
// Test support: counts heap allocations while armed, to show that a steady-state hot path
// allocates nothing. glibc lets a program replace malloc and friends; not under ASan, which owns
// the allocator (BAUSTELLE_COUNT_ALLOCATIONS is then left undefined and the tests skip).
// Include in exactly one source file of a test binary: it defines malloc, calloc, realloc, free.

#include <atomic>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__)
#define BAUSTELLE_NO_ALLOCATION_COUNT 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BAUSTELLE_NO_ALLOCATION_COUNT 1
#endif
#endif

#if !defined(BAUSTELLE_NO_ALLOCATION_COUNT)
#define BAUSTELLE_COUNT_ALLOCATIONS 1
#endif

namespace baustelle::testing {
inline std::atomic<long> allocations{0};  ///< malloc/calloc/realloc calls while counting
inline std::atomic<bool> counting{false};
}  // namespace baustelle::testing

#if defined(BAUSTELLE_COUNT_ALLOCATIONS)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t size) {
  if (baustelle::testing::counting.load(std::memory_order_relaxed))
    ++baustelle::testing::allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  if (baustelle::testing::counting.load(std::memory_order_relaxed))
    ++baustelle::testing::allocations;
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  if (baustelle::testing::counting.load(std::memory_order_relaxed))
    ++baustelle::testing::allocations;
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
}
#endif
