#include "support/alloc_counter.hpp"

#include <cerrno>
#include <cstdlib>
#include <new>

// Two ways to see every heap allocation of the process (Eigen, FCL,
// libstdc++, the runtime):
//  - a normal build interposes malloc & co. and forwards to glibc's
//    __libc_* entry points;
//  - under AddressSanitizer that interposition would bypass ASan's allocator
//    (no redzones, no use-after-free or leak checks in any test), so the
//    counter registers the sanitizer's allocation hook instead, which ASan
//    calls for every malloc/calloc/realloc/aligned/new it serves.
#if defined(__SANITIZE_ADDRESS__)
#define PRESCIENT_ALLOC_COUNTER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PRESCIENT_ALLOC_COUNTER_ASAN 1
#endif
#endif

namespace {
thread_local bool t_counting = false;
thread_local std::size_t t_count = 0;
}  // namespace

#if defined(PRESCIENT_ALLOC_COUNTER_ASAN)

#if __has_include(<sanitizer/allocator_interface.h>)
#include <sanitizer/allocator_interface.h>  // clang
#else
// gcc ships the sanitizer runtime (libasan exports the hook interface) but not this header.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
#endif

namespace {
void onMalloc(const volatile void*, std::size_t) {
  if (t_counting) ++t_count;
}
void onFree(const volatile void*) {}
// Installed before main(); the sanitizer keeps at most a handful of hooks.
const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(onMalloc, onFree);
}  // namespace

#else  // !PRESCIENT_ALLOC_COUNTER_ASAN

// glibc's real allocator entry points; interposing the public names below
// and forwarding here counts every allocation the process makes.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace {
inline void note() {
  if (t_counting) ++t_count;
}
}  // namespace

extern "C" {
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  note();
  void* p = __libc_memalign(align, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  note();
  return __libc_memalign(align, n);
}
void* memalign(std::size_t align, std::size_t n) {
  note();
  return __libc_memalign(align, n);
}
}

// operator new/delete: all forms route through malloc above (counted once).
void* operator new(std::size_t n) {
  void* p = malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return malloc(n == 0 ? 1 : n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return malloc(n == 0 ? 1 : n); }
void* operator new(std::size_t n, std::align_val_t a) {
  void* p = memalign(static_cast<std::size_t>(a), n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { free(p); }
void operator delete[](void* p) noexcept { free(p); }
void operator delete(void* p, std::size_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t) noexcept { free(p); }
void operator delete(void* p, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { free(p); }

#endif  // PRESCIENT_ALLOC_COUNTER_ASAN

namespace prescient::test {

CountingScope::CountingScope() : start_(t_count), previous_(t_counting) {
#if defined(PRESCIENT_ALLOC_COUNTER_ASAN)
  // A scope that cannot count would pass every zero-allocation test.
  if (g_hooks_installed == 0) std::abort();
#endif
  t_counting = true;
}
CountingScope::~CountingScope() { t_counting = previous_; }
std::size_t CountingScope::allocations() const { return t_count - start_; }
std::size_t countedAllocations() { return t_count; }

}  // namespace prescient::test
