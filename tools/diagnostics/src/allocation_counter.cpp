#include "dmoc/diagnostics/allocation_counter.hpp"

#include <cstdlib>
#include <new>

// Under AddressSanitizer (GCC's macro, or Clang's feature test) malloc is the sanitizer's.
#if defined(__SANITIZE_ADDRESS__)
#define DMOC_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DMOC_ADDRESS_SANITIZER 1
#endif
#endif

namespace {
// Per thread: a hot path is measured on its own thread, and other threads (LCM's receive
// thread grows its buffer pool) must not count against it.
thread_local long allocations __attribute__((tls_model("initial-exec"))) = 0;
}  // namespace

namespace dmoc::diagnostics {
long allocation_count() {
  return allocations;
}
bool counting() {
  return true;
}
#if defined(DMOC_ADDRESS_SANITIZER)
bool counts_malloc() {
  return false;
}
#else
bool counts_malloc() {
  return true;
}
#endif
}  // namespace dmoc::diagnostics

#if !defined(DMOC_ADDRESS_SANITIZER)
// glibc's own entry points; interposing malloc lets every C allocation be counted too.
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_calloc(std::size_t count, std::size_t size);
extern "C" void* __libc_realloc(void* pointer, std::size_t size);

extern "C" void* malloc(std::size_t size) {
  ++allocations;
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t count, std::size_t size) {
  ++allocations;
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* pointer, std::size_t size) {
  ++allocations;
  return __libc_realloc(pointer, size);
}
#define DMOC_RAW_MALLOC __libc_malloc
#else
#define DMOC_RAW_MALLOC std::malloc
#endif

void* operator new(std::size_t size) {
  ++allocations;
  if (void* pointer = DMOC_RAW_MALLOC(size == 0 ? 1 : size)) return pointer;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  ++allocations;
  return DMOC_RAW_MALLOC(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return operator new(size, tag);
}
void operator delete(void* pointer) noexcept {
  std::free(pointer);
}
void operator delete[](void* pointer) noexcept {
  std::free(pointer);
}
void operator delete(void* pointer, std::size_t) noexcept {
  std::free(pointer);
}
void operator delete[](void* pointer, std::size_t) noexcept {
  std::free(pointer);
}
