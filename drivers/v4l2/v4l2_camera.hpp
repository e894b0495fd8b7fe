#pragma once
// V4L2 streaming capture (mmap buffers, non-blocking + poll) of one colour node, e.g. the
// RealSense D435i's YUYV stream, into 8-bit gray images stamped on CLOCK_MONOTONIC.
//
// Error policy (see ../shared/reference/v4l2_socketcan_usb.md §a.4):
//   poll timeout      -> Timeout (counted)          EAGAIN on DQBUF -> Again (counted, retry)
//   EIO on DQBUF      -> requeue the buffer the driver named (if it was dequeued), count, Dropped;
//                        more than max_consecutive_eio in a row is treated as a lost device
//   ENODEV / POLLERR  -> close everything; later grab() calls reopen with exponential back-off
//   V4L2_BUF_FLAG_ERROR, short buffer, undecodable MJPEG -> requeue, count, Dropped
//   sequence jumps    -> counted as frames the driver dropped
// YUYV capture allocates nothing per frame once `gray` has the right size.
#include "drivers/v4l2/v4l2_syscalls.hpp"

#include <opencv2/core.hpp>

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace galibr::drivers::v4l2 {

enum class PixelFormat { Yuyv, Mjpeg };

struct V4l2CameraConfig {
  std::string device = "/dev/video0";
  PixelFormat format = PixelFormat::Yuyv;
  int width = 640;
  int height = 480;
  int fps = 30;
  int buffers = 4;                // asked of VIDIOC_REQBUFS (driver may give more/less; >= 2 needed)
  int poll_timeout_ms = 0;        // 0 = two frame periods
  int max_consecutive_eio = 30;   // then the device is treated as lost and reopened
  int reopen_backoff_ms = 100;    // first wait before a reopen attempt; doubles per failure
  int reopen_backoff_max_ms = 3200;
};

// Plain snapshot of the counters.
struct V4l2Stats {
  std::uint64_t frames = 0;           // frames delivered
  std::uint64_t dropped_by_driver = 0;  // from gaps in v4l2_buffer.sequence
  std::uint64_t timeouts = 0;         // poll timeouts (no frame within the timeout)
  std::uint64_t eagain = 0;
  std::uint64_t eio = 0;
  std::uint64_t eio_requeued = 0;     // buffers given back to the driver after EIO
  std::uint64_t error_flag = 0;       // buffers with V4L2_BUF_FLAG_ERROR
  std::uint64_t short_frames = 0;     // bytesused < sizeimage (YUYV)
  std::uint64_t decode_errors = 0;    // MJPEG that did not decode to width x height
  std::uint64_t host_stamped = 0;     // driver gave no monotonic timestamp: stamped at dequeue
  std::uint64_t disconnects = 0;      // ENODEV / POLLERR / persistent EIO
  std::uint64_t reopen_failures = 0;
  std::uint64_t reopens = 0;          // successful reopen after a disconnect
};

enum class GrabStatus { Frame, Timeout, Again, Dropped, Disconnected };
const char* to_string(GrabStatus status);

class V4l2Camera {
 public:
  explicit V4l2Camera(V4l2CameraConfig config, V4l2Syscalls& sys = real_v4l2_syscalls());
  ~V4l2Camera();
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  // Opens, negotiates the format (QUERYCAP, S_FMT, S_PARM), maps the buffers and starts
  // streaming. Throws InputError naming the device and what was wrong.
  void open();
  void close();
  bool streaming() const { return streaming_; }

  // Waits (poll) for one frame. On Frame: `gray` holds it (CV_8UC1, width x height), `stamp_ns` is
  // CLOCK_MONOTONIC (start of exposure as uvcvideo reports it), `sequence` the driver's counter.
  // When the device is lost, each call makes one reopen attempt after the current back-off.
  // timeout_ms < 0: the configured poll timeout.
  GrabStatus grab(cv::Mat& gray, std::int64_t& stamp_ns, std::uint32_t& sequence, int timeout_ms = -1);

  V4l2Stats stats() const;
  int width() const { return width_; }
  int height() const { return height_; }
  int bytes_per_line() const { return bytes_per_line_; }
  int buffer_count() const { return static_cast<int>(buffers_.size()); }
  int current_backoff_ms() const { return backoff_ms_; }
  double negotiated_fps() const { return fps_; }

 private:
  struct Buffer {
    void* data = nullptr;
    std::size_t length = 0;
    bool queued = false;
  };
  void teardown();
  void lose_device();
  bool requeue(std::uint32_t index);
  int poll_timeout() const;

  V4l2CameraConfig config_;
  V4l2Syscalls& sys_;
  int fd_ = -1;
  bool streaming_ = false;
  bool ever_opened_ = false;
  int width_ = 0, height_ = 0, bytes_per_line_ = 0;
  std::uint32_t size_image_ = 0;
  double fps_ = 0;
  std::vector<Buffer> buffers_;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  int consecutive_eio_ = 0;
  int backoff_ms_ = 0;

  struct Counters {
    std::atomic<std::uint64_t> frames{0}, dropped_by_driver{0}, timeouts{0}, eagain{0}, eio{0},
        eio_requeued{0}, error_flag{0}, short_frames{0}, decode_errors{0}, host_stamped{0},
        disconnects{0}, reopen_failures{0}, reopens{0};
  } counters_;
};

}  // namespace galibr::drivers::v4l2
