#pragma once
// The seam between the V4L2 capture code and the kernel. The real implementation calls libc;
// tests inject a fake driver behind the same calls (same ioctl request codes and structs).
// Conventions follow libc: -1 / MAP_FAILED with errno set on failure.
#include <poll.h>
#include <sys/types.h>

#include <cstddef>

namespace galibr::drivers::v4l2 {

class V4l2Syscalls {
 public:
  virtual ~V4l2Syscalls() = default;
  virtual int open(const char* path, int flags) = 0;
  virtual int close(int fd) = 0;
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual void* mmap(void* addr, std::size_t length, int prot, int flags, int fd, off_t offset) = 0;
  virtual int munmap(void* addr, std::size_t length) = 0;
  virtual int poll(pollfd* fds, nfds_t nfds, int timeout_ms) = 0;
  // Back-off between reopen attempts (a seam too, so tests see the schedule without waiting).
  virtual void sleep_ms(int ms) = 0;
};

// The libc-backed implementation (a process-wide instance).
V4l2Syscalls& real_v4l2_syscalls();

}  // namespace galibr::drivers::v4l2
