#pragma once
// Heap-allocation counting for the tests and benchmarks that check "no allocation
// in a step". tests/support/alloc_counter.cpp replaces the global operator new/delete
// and, on glibc, interposes malloc/calloc/realloc/free (Eigen allocates through
// malloc, not operator new) of the program it is linked into. Counting is off until
// an AllocScope switches it on. Under AddressSanitizer (which brings its own
// allocator) the replacement is compiled out and available() is false.
//
// A debugger can break on ptsurg_alloc_hit() to see who allocated:
//   gdb --args build/bench/ptsurg_bench --alloc-check=1
//   (gdb) break ptsurg_alloc_hit
//   (gdb) run
//   (gdb) bt

namespace ptsurg::support {

struct AllocCounts {
  long news = 0;     ///< calls of global operator new (all forms)
  long mallocs = 0;  ///< calls of malloc, calloc, realloc
  long total() const { return news + mallocs; }
};

/// True when the allocation functions are replaced (not under AddressSanitizer).
bool alloc_counting_available();

/// Counts the allocations of this process between construction and stop().
class AllocScope {
 public:
  AllocScope();
  ~AllocScope();
  AllocScope(const AllocScope&) = delete;
  AllocScope& operator=(const AllocScope&) = delete;
  AllocCounts stop();
};

}  // namespace ptsurg::support
