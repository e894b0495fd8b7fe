#pragma once
// Per-thread heap-allocation counter for tests that prove "no allocation after warm-up".
//
// The global operator new/delete replacements live in tests/alloc_counter_impl.cpp, which is linked
// into every test executable exactly once (tests/CMakeLists.txt). They count C++ allocations made by
// the calling thread while at least one AllocCountScope is alive on that thread; outside a scope
// they only forward to malloc/free. C allocations (malloc from C libraries) are not counted.
//
//   galibr::test::AllocCountScope scope;      // starts counting on this thread
//   pipeline.process(scan);
//   EXPECT_EQ(scope.allocations(), 0);
//
// Header-only so any suite (core, rt, ...) can use it without extra sources.
#include <cstddef>
#include <cstdint>

namespace galibr::test {

namespace alloc_detail {
// Constant-initialised thread-locals: safe to touch from operator new at any time.
inline thread_local int active_scopes = 0;
inline thread_local std::int64_t allocations = 0;
inline thread_local std::int64_t deallocations = 0;
inline thread_local std::int64_t bytes = 0;
}  // namespace alloc_detail

// Called by the replacement operators (alloc_counter_impl.cpp).
inline void note_allocation(std::size_t size) noexcept {
  if (alloc_detail::active_scopes > 0) {
    ++alloc_detail::allocations;
    alloc_detail::bytes += static_cast<std::int64_t>(size);
  }
}
inline void note_deallocation() noexcept {
  if (alloc_detail::active_scopes > 0) ++alloc_detail::deallocations;
}

// RAII scope: counts allocations of the current thread from construction until destruction.
class AllocCountScope {
 public:
  AllocCountScope() noexcept
      : start_allocs_(alloc_detail::allocations),
        start_deallocs_(alloc_detail::deallocations),
        start_bytes_(alloc_detail::bytes) {
    ++alloc_detail::active_scopes;
  }
  ~AllocCountScope() { --alloc_detail::active_scopes; }
  AllocCountScope(const AllocCountScope&) = delete;
  AllocCountScope& operator=(const AllocCountScope&) = delete;

  std::int64_t allocations() const noexcept { return alloc_detail::allocations - start_allocs_; }
  std::int64_t deallocations() const noexcept { return alloc_detail::deallocations - start_deallocs_; }
  std::int64_t bytes() const noexcept { return alloc_detail::bytes - start_bytes_; }

 private:
  std::int64_t start_allocs_, start_deallocs_, start_bytes_;
};

}  // namespace galibr::test
