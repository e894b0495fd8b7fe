#pragma once
// A fake V4L2 capture driver behind the V4l2Syscalls seam: it answers the same ioctl requests
// with the same structs as uvcvideo would, owns mmap-able buffers, keeps a FIFO of queued buffers,
// stamps frames with a sequence counter and CLOCK_MONOTONIC-flagged timestamps, and follows a
// script of events (EAGAIN, EIO, ENODEV, error-flagged or short buffers, sequence jumps, poll
// timeouts) so every error path of V4l2Camera can be driven deterministically.
#include "drivers/v4l2/v4l2_syscalls.hpp"

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace galibr::test {

class FakeV4l2Device : public drivers::v4l2::V4l2Syscalls {
 public:
  enum class Step { Frame, Again, Eio, Nodev, ErrorFlag, Short, Timeout, SkipSequence, NoTimestamp };

  // --- what the "driver" offers --------------------------------------------------------------
  std::string path = "/dev/video4";
  std::uint32_t device_caps = 0x00000001u | 0x04000000u;  // VIDEO_CAPTURE | STREAMING
  std::vector<std::uint32_t> formats;                     // fourccs; default {YUYV}
  int width = 640, height = 480;
  int row_padding = 0;     // extra bytes per line (bytesperline = 2*width + padding for YUYV)
  int grant_buffers = 0;   // 0 = as requested
  std::vector<std::uint8_t> mjpeg_payload;  // returned as the frame when the format is MJPEG
  int skip_by = 3;         // sequence numbers skipped by Step::SkipSequence
  int failing_reopens = 0; // after an unplug, this many open() calls fail with ENOENT

  // --- the script ----------------------------------------------------------------------------
  std::deque<Step> script;  // consumed one per DQBUF (Timeout: consumed by poll); then Frames

  // --- what happened -------------------------------------------------------------------------
  int opens = 0, closes = 0, maps = 0, unmaps = 0, streamons = 0, streamoffs = 0, qbufs = 0;
  std::vector<int> sleeps;
  bool unplugged = false;
  std::uint32_t next_sequence = 0;
  std::int64_t first_stamp_ns = 5'000'000'000LL;
  std::int64_t period_ns = 33'333'000LL;  // µs-aligned, as timeval carries µs
  std::int64_t last_stamp_ns = 0;
  std::size_t queued_count() const;

  FakeV4l2Device();
  int open(const char* path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  void* mmap(void* addr, std::size_t length, int prot, int flags, int fd, off_t offset) override;
  int munmap(void* addr, std::size_t length) override;
  int poll(pollfd* fds, nfds_t nfds, int timeout_ms) override;
  void sleep_ms(int ms) override { sleeps.push_back(ms); }

  std::uint32_t current_format() const { return format_; }
  // Expected gray value of pixel (r, c) of the frame with sequence `seq` (YUYV pattern).
  static std::uint8_t pattern(std::uint32_t seq, int r, int c) {
    return static_cast<std::uint8_t>((seq * 7 + static_cast<std::uint32_t>(r) * 3 + static_cast<std::uint32_t>(c)) & 0xff);
  }

 private:
  int dqbuf(void* arg);
  void fill(std::size_t index, std::uint32_t seq);
  static constexpr int kFd = 42;
  bool open_ = false;
  bool streaming_ = false;
  std::uint32_t format_ = 0;
  std::size_t buffer_bytes_ = 0;
  std::vector<std::vector<std::uint8_t>> buffers_;
  std::vector<bool> queued_;
  std::deque<std::uint32_t> fifo_;
};

}  // namespace galibr::test
