#pragma once
// Test-side counting allocator. Linking prescient_test_support replaces the
// global operator new/delete family and interposes malloc/calloc/realloc/
// posix_memalign/aligned_alloc/memalign, so every heap allocation made by the
// process — Eigen, FCL, libstdc++ or the runtime — is counted while a
// CountingScope is alive on the calling thread.
#include <cstddef>

namespace prescient::test {

/// Counts heap allocations made on this thread during its lifetime.
class CountingScope {
 public:
  CountingScope();
  ~CountingScope();
  CountingScope(const CountingScope&) = delete;
  CountingScope& operator=(const CountingScope&) = delete;
  /// Number of allocations (new, malloc, calloc, realloc, aligned) so far.
  std::size_t allocations() const;

 private:
  std::size_t start_;
  bool previous_;
};

/// Total allocations counted on this thread while counting was enabled.
std::size_t countedAllocations();

}  // namespace prescient::test
