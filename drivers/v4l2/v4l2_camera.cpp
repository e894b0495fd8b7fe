#include "drivers/v4l2/v4l2_camera.hpp"

#include "drivers/io/input_error.hpp"
#include "drivers/v4l2/v4l2_convert.hpp"
#include "rt/monotonic_time.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

namespace galibr::drivers::v4l2 {

namespace {

constexpr std::uint64_t kRelaxedOne = 1;

std::string fourcc_text(std::uint32_t f) {
  char s[5] = {static_cast<char>(f & 0xff), static_cast<char>((f >> 8) & 0xff),
               static_cast<char>((f >> 16) & 0xff), static_cast<char>((f >> 24) & 0xff), 0};
  return s;
}

std::string hex(std::uint32_t v) {
  char s[16];
  std::snprintf(s, sizeof s, "0x%08x", v);
  return s;
}

void bump(std::atomic<std::uint64_t>& c) { c.fetch_add(kRelaxedOne, std::memory_order_relaxed); }

}  // namespace

const char* to_string(GrabStatus status) {
  switch (status) {
    case GrabStatus::Frame: return "frame";
    case GrabStatus::Timeout: return "timeout";
    case GrabStatus::Again: return "again";
    case GrabStatus::Dropped: return "dropped";
    case GrabStatus::Disconnected: return "disconnected";
  }
  return "?";
}

V4l2Camera::V4l2Camera(V4l2CameraConfig config, V4l2Syscalls& sys)
    : config_(std::move(config)), sys_(sys), backoff_ms_(config_.reopen_backoff_ms) {}

V4l2Camera::~V4l2Camera() { close(); }

void V4l2Camera::close() { teardown(); }

void V4l2Camera::teardown() {
  if (fd_ >= 0) {
    if (streaming_) {
      int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      sys_.ioctl(fd_, VIDIOC_STREAMOFF, &type);
    }
    for (Buffer& b : buffers_)
      if (b.data) sys_.munmap(b.data, b.length);
    if (!buffers_.empty()) {
      v4l2_requestbuffers req{};
      req.count = 0;
      req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      req.memory = V4L2_MEMORY_MMAP;
      sys_.ioctl(fd_, VIDIOC_REQBUFS, &req);
    }
    sys_.close(fd_);
  }
  buffers_.clear();
  fd_ = -1;
  streaming_ = false;
}

void V4l2Camera::open() {
  teardown();
  const std::string& dev = config_.device;
  auto fail = [&](const std::string& what) {
    const std::string msg = what;
    teardown();
    throw InputError(dev, msg);
  };
  fd_ = sys_.open(dev.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    fd_ = -1;
    throw InputError(dev, std::string("cannot open V4L2 device: ") + std::strerror(errno));
  }

  v4l2_capability cap{};
  if (sys_.ioctl(fd_, VIDIOC_QUERYCAP, &cap) < 0)
    fail(std::string("VIDIOC_QUERYCAP failed (not a V4L2 device?): ") + std::strerror(errno));
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING))
    fail("not a video capture node with streaming I/O (device caps " + hex(caps) +
         "); pick the colour node (v4l2-ctl --list-devices)");

  const std::uint32_t want = config_.format == PixelFormat::Yuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_MJPEG;
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(config_.width);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(config_.height);
  fmt.fmt.pix.pixelformat = want;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (sys_.ioctl(fd_, VIDIOC_S_FMT, &fmt) < 0)
    fail(std::string("VIDIOC_S_FMT failed: ") + std::strerror(errno));
  if (fmt.fmt.pix.pixelformat != want)
    fail("driver does not offer " + fourcc_text(want) + " (it proposed " +
         fourcc_text(fmt.fmt.pix.pixelformat) + ")");
  if (static_cast<int>(fmt.fmt.pix.width) != config_.width ||
      static_cast<int>(fmt.fmt.pix.height) != config_.height)
    fail("asked " + std::to_string(config_.width) + "x" + std::to_string(config_.height) +
         ", driver gave " + std::to_string(fmt.fmt.pix.width) + "x" + std::to_string(fmt.fmt.pix.height));
  width_ = static_cast<int>(fmt.fmt.pix.width);
  height_ = static_cast<int>(fmt.fmt.pix.height);
  bytes_per_line_ = fmt.fmt.pix.bytesperline ? static_cast<int>(fmt.fmt.pix.bytesperline) : 2 * width_;
  size_image_ = fmt.fmt.pix.sizeimage ? fmt.fmt.pix.sizeimage
                                      : static_cast<std::uint32_t>(bytes_per_line_ * height_);
  if (config_.format == PixelFormat::Yuyv && bytes_per_line_ < 2 * width_)
    fail("bytesperline " + std::to_string(bytes_per_line_) + " < 2*width for YUYV");

  fps_ = config_.fps;
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  parm.parm.capture.timeperframe.numerator = 1;
  parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(config_.fps);
  if (sys_.ioctl(fd_, VIDIOC_S_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator > 0)
    fps_ = static_cast<double>(parm.parm.capture.timeperframe.denominator) /
           parm.parm.capture.timeperframe.numerator;

  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(config_.buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (sys_.ioctl(fd_, VIDIOC_REQBUFS, &req) < 0)
    fail(std::string("VIDIOC_REQBUFS (mmap) failed: ") + std::strerror(errno));
  if (req.count < 2) fail("driver granted only " + std::to_string(req.count) + " buffer(s); need >= 2");
  buffers_.assign(req.count, Buffer{});
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = i;
    if (sys_.ioctl(fd_, VIDIOC_QUERYBUF, &buf) < 0)
      fail("VIDIOC_QUERYBUF " + std::to_string(i) + " failed: " + std::strerror(errno));
    void* p = sys_.mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
    if (p == MAP_FAILED) fail("mmap of buffer " + std::to_string(i) + " failed: " + std::strerror(errno));
    buffers_[i].data = p;
    buffers_[i].length = buf.length;
  }
  for (std::uint32_t i = 0; i < req.count; ++i)
    if (!requeue(i)) fail("VIDIOC_QBUF " + std::to_string(i) + " failed: " + std::strerror(errno));
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (sys_.ioctl(fd_, VIDIOC_STREAMON, &type) < 0)
    fail(std::string("VIDIOC_STREAMON failed: ") + std::strerror(errno));
  streaming_ = true;
  ever_opened_ = true;
  have_sequence_ = false;
  consecutive_eio_ = 0;
}

bool V4l2Camera::requeue(std::uint32_t index) {
  if (index >= buffers_.size()) return false;
  if (buffers_[index].queued) return true;
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  buf.index = index;
  if (sys_.ioctl(fd_, VIDIOC_QBUF, &buf) < 0) return false;
  buffers_[index].queued = true;
  return true;
}

void V4l2Camera::lose_device() {
  bump(counters_.disconnects);
  teardown();
  backoff_ms_ = config_.reopen_backoff_ms;
}

int V4l2Camera::poll_timeout() const {
  if (config_.poll_timeout_ms > 0) return config_.poll_timeout_ms;
  return std::max(10, static_cast<int>(2000.0 / std::max(1.0, fps_)));
}

GrabStatus V4l2Camera::grab(cv::Mat& gray, std::int64_t& stamp_ns, std::uint32_t& sequence, int timeout_ms) {
  if (!streaming_) {
    if (!ever_opened_) open();  // first open: errors go to the caller
    else {
      sys_.sleep_ms(backoff_ms_);
      try {
        open();
        bump(counters_.reopens);
        backoff_ms_ = config_.reopen_backoff_ms;
      } catch (const InputError&) {
        bump(counters_.reopen_failures);
        backoff_ms_ = std::min(config_.reopen_backoff_max_ms, backoff_ms_ * 2);
        return GrabStatus::Disconnected;
      }
    }
  }

  pollfd pfd{fd_, POLLIN | POLLPRI, 0};
  const int pr = sys_.poll(&pfd, 1, timeout_ms >= 0 ? timeout_ms : poll_timeout());
  if (pr == 0) {
    bump(counters_.timeouts);
    return GrabStatus::Timeout;
  }
  if (pr < 0) {
    if (errno == EINTR) return GrabStatus::Again;
    lose_device();
    return GrabStatus::Disconnected;
  }
  if (pfd.revents & (POLLERR | POLLHUP | POLLNVAL)) {
    lose_device();
    return GrabStatus::Disconnected;
  }

  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  buf.index = ~0u;
  if (sys_.ioctl(fd_, VIDIOC_DQBUF, &buf) < 0) {
    const int err = errno;
    if (err == EAGAIN) {
      bump(counters_.eagain);
      return GrabStatus::Again;
    }
    if (err == ENODEV) {
      lose_device();
      return GrabStatus::Disconnected;
    }
    // EIO (or anything unexpected): the driver may have dequeued the buffer it names.
    bump(counters_.eio);
    if (buf.index < buffers_.size()) {
      buffers_[buf.index].queued = false;
      if (requeue(buf.index)) bump(counters_.eio_requeued);
    }
    if (++consecutive_eio_ > config_.max_consecutive_eio) {
      lose_device();
      return GrabStatus::Disconnected;
    }
    return GrabStatus::Dropped;
  }
  consecutive_eio_ = 0;
  if (buf.index >= buffers_.size()) {
    bump(counters_.eio);
    return GrabStatus::Dropped;
  }
  buffers_[buf.index].queued = false;

  if (have_sequence_ && buf.sequence > last_sequence_ + 1)
    counters_.dropped_by_driver.fetch_add(buf.sequence - last_sequence_ - 1, std::memory_order_relaxed);
  have_sequence_ = true;
  last_sequence_ = buf.sequence;

  auto give_back = [&](GrabStatus status) {
    if (!requeue(buf.index) && errno == ENODEV) {
      lose_device();
      return status == GrabStatus::Frame ? status : GrabStatus::Disconnected;
    }
    return status;
  };

  if (buf.flags & V4L2_BUF_FLAG_ERROR) {
    bump(counters_.error_flag);
    return give_back(GrabStatus::Dropped);
  }
  const auto* data = static_cast<const std::uint8_t*>(buffers_[buf.index].data);
  if (config_.format == PixelFormat::Yuyv) {
    if (buf.bytesused < size_image_ || buffers_[buf.index].length < size_image_) {
      bump(counters_.short_frames);
      return give_back(GrabStatus::Dropped);
    }
    yuyv_to_gray(data, width_, height_, bytes_per_line_, gray);
  } else {
    const std::size_t used = std::min<std::size_t>(buf.bytesused, buffers_[buf.index].length);
    if (!mjpeg_to_gray(data, used, width_, height_, gray)) {
      bump(counters_.decode_errors);
      return give_back(GrabStatus::Dropped);
    }
  }
  if ((buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
    stamp_ns = static_cast<std::int64_t>(buf.timestamp.tv_sec) * 1'000'000'000LL +
               static_cast<std::int64_t>(buf.timestamp.tv_usec) * 1000LL;
  } else {
    stamp_ns = rt::monotonic_ns();
    bump(counters_.host_stamped);
  }
  sequence = buf.sequence;
  bump(counters_.frames);
  return give_back(GrabStatus::Frame);
}

V4l2Stats V4l2Camera::stats() const {
  auto r = [](const std::atomic<std::uint64_t>& a) { return a.load(std::memory_order_relaxed); };
  V4l2Stats s;
  s.frames = r(counters_.frames);
  s.dropped_by_driver = r(counters_.dropped_by_driver);
  s.timeouts = r(counters_.timeouts);
  s.eagain = r(counters_.eagain);
  s.eio = r(counters_.eio);
  s.eio_requeued = r(counters_.eio_requeued);
  s.error_flag = r(counters_.error_flag);
  s.short_frames = r(counters_.short_frames);
  s.decode_errors = r(counters_.decode_errors);
  s.host_stamped = r(counters_.host_stamped);
  s.disconnects = r(counters_.disconnects);
  s.reopen_failures = r(counters_.reopen_failures);
  s.reopens = r(counters_.reopens);
  return s;
}

}  // namespace galibr::drivers::v4l2
