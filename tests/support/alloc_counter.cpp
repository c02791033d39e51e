// Counting allocator (see alloc_counter.hpp): global operator new/delete are
// replaced and, on glibc, malloc/calloc/realloc/free are interposed. operator new
// forwards to __libc_malloc directly so that one `new` is counted once, as a `new`,
// and not a second time as a `malloc`.

#include "tests/support/alloc_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> g_on{false};
std::atomic<long> g_new{0};
std::atomic<long> g_malloc{0};
}  // namespace

extern "C" __attribute__((noinline)) void ptsurg_alloc_hit() { asm volatile(""); }

namespace ptsurg::support {
#if defined(__SANITIZE_ADDRESS__)
bool alloc_counting_available() { return false; }
#else
bool alloc_counting_available() { return true; }
#endif
AllocScope::AllocScope() {
  g_new.store(0);
  g_malloc.store(0);
  g_on.store(true);
}
AllocScope::~AllocScope() { g_on.store(false); }
AllocCounts AllocScope::stop() {
  g_on.store(false);
  return {g_new.load(), g_malloc.load()};
}
}  // namespace ptsurg::support

#if !defined(__SANITIZE_ADDRESS__)
namespace {

inline void note_new() {
  if (g_on.load(std::memory_order_relaxed)) {
    g_new.fetch_add(1, std::memory_order_relaxed);
    ptsurg_alloc_hit();
  }
}
inline void note_malloc() {
  if (g_on.load(std::memory_order_relaxed)) {
    g_malloc.fetch_add(1, std::memory_order_relaxed);
    ptsurg_alloc_hit();
  }
}

}  // namespace

#if defined(__GLIBC__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) noexcept {
  note_malloc();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  note_malloc();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  note_malloc();
  return __libc_realloc(p, n);
}
void free(void* p) noexcept { __libc_free(p); }
}
namespace {
inline void* raw_alloc(std::size_t n) { return __libc_malloc(n ? n : 1); }
inline void* raw_aligned(std::size_t n, std::size_t a) { return __libc_memalign(a, n ? n : 1); }
inline void raw_free(void* p) { __libc_free(p); }
}  // namespace
#else
namespace {
inline void* raw_alloc(std::size_t n) { return std::malloc(n ? n : 1); }
inline void* raw_aligned(std::size_t n, std::size_t a) {
  return std::aligned_alloc(a, (n + a - 1) / a * a);
}
inline void raw_free(void* p) { std::free(p); }
}  // namespace
#endif

void* operator new(std::size_t n) {
  note_new();
  if (void* p = raw_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  note_new();
  if (void* p = raw_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note_new();
  return raw_alloc(n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  note_new();
  return raw_alloc(n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  note_new();
  if (void* p = raw_aligned(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  note_new();
  if (void* p = raw_aligned(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { raw_free(p); }
void operator delete[](void* p) noexcept { raw_free(p); }
void operator delete(void* p, std::size_t) noexcept { raw_free(p); }
void operator delete[](void* p, std::size_t) noexcept { raw_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { raw_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { raw_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { raw_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { raw_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { raw_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { raw_free(p); }
#endif  // !__SANITIZE_ADDRESS__
