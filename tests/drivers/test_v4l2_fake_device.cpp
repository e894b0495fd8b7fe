#include "tests/drivers/test_v4l2_fake_device.hpp"

#include <linux/videodev2.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace galibr::test {

FakeV4l2Device::FakeV4l2Device() : formats{V4L2_PIX_FMT_YUYV} {}

std::size_t FakeV4l2Device::queued_count() const { return fifo_.size(); }

int FakeV4l2Device::open(const char* p, int) {
  if (path != p) {
    errno = ENOENT;
    return -1;
  }
  if (unplugged) {
    if (failing_reopens > 0) {
      --failing_reopens;
      errno = ENOENT;
      return -1;
    }
    unplugged = false;
  }
  if (open_) {
    errno = EBUSY;
    return -1;
  }
  ++opens;
  open_ = true;
  return kFd;
}

int FakeV4l2Device::close(int fd) {
  if (fd != kFd || !open_) {
    errno = EBADF;
    return -1;
  }
  ++closes;
  open_ = false;
  streaming_ = false;
  buffers_.clear();
  queued_.clear();
  fifo_.clear();
  return 0;
}

void* FakeV4l2Device::mmap(void*, std::size_t length, int, int, int fd, off_t offset) {
  const std::size_t index = static_cast<std::size_t>(offset) / (buffer_bytes_ ? buffer_bytes_ : 1);
  if (fd != kFd || unplugged || index >= buffers_.size() || length != buffer_bytes_) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  ++maps;
  return buffers_[index].data();
}

int FakeV4l2Device::munmap(void*, std::size_t) {
  ++unmaps;
  return 0;
}

int FakeV4l2Device::poll(pollfd* fds, nfds_t nfds, int) {
  if (nfds != 1 || fds[0].fd != kFd) {
    errno = EINVAL;
    return -1;
  }
  fds[0].revents = 0;
  if (unplugged || !streaming_) {
    fds[0].revents = POLLERR;
    return 1;
  }
  if (!script.empty() && script.front() == Step::Timeout) {
    script.pop_front();
    return 0;
  }
  if (fifo_.empty()) return 0;  // nothing queued: the driver cannot fill anything
  fds[0].revents = POLLIN;
  return 1;
}

void FakeV4l2Device::fill(std::size_t index, std::uint32_t seq) {
  std::vector<std::uint8_t>& b = buffers_[index];
  if (format_ == V4L2_PIX_FMT_MJPEG) {
    std::memset(b.data(), 0, b.size());
    std::memcpy(b.data(), mjpeg_payload.data(), std::min(b.size(), mjpeg_payload.size()));
    return;
  }
  const int bpl = 2 * width + row_padding;
  for (int r = 0; r < height; ++r) {
    std::uint8_t* row = b.data() + static_cast<std::size_t>(r) * bpl;
    for (int c = 0; c < width; ++c) {
      row[2 * c] = pattern(seq, r, c);
      row[2 * c + 1] = 128;
    }
    for (int k = 2 * width; k < bpl; ++k) row[k] = 0xEE;  // padding must be ignored
  }
}

int FakeV4l2Device::dqbuf(void* arg) {
  auto* buf = static_cast<v4l2_buffer*>(arg);
  if (!streaming_) {
    errno = EINVAL;
    return -1;
  }
  Step step = Step::Frame;
  if (!script.empty()) {
    step = script.front();
    script.pop_front();
  }
  if (step == Step::Again || fifo_.empty()) {
    errno = EAGAIN;
    return -1;
  }
  if (step == Step::Nodev) {
    unplugged = true;
    errno = ENODEV;
    return -1;
  }
  const std::uint32_t index = fifo_.front();
  fifo_.pop_front();
  queued_[index] = false;
  buf->index = index;
  if (step == Step::Eio) {  // the buffer is dequeued but the call fails (allowed by the API)
    errno = EIO;
    return -1;
  }
  if (step == Step::SkipSequence) next_sequence += static_cast<std::uint32_t>(skip_by);
  const std::uint32_t seq = next_sequence++;
  fill(index, seq);
  const std::int64_t stamp = first_stamp_ns + static_cast<std::int64_t>(seq) * period_ns;
  last_stamp_ns = stamp;
  buf->sequence = seq;
  buf->timestamp.tv_sec = stamp / 1'000'000'000LL;
  buf->timestamp.tv_usec = (stamp % 1'000'000'000LL) / 1000;
  buf->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
  if (step == Step::NoTimestamp) buf->flags = V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN;
  if (step == Step::ErrorFlag) buf->flags |= V4L2_BUF_FLAG_ERROR;
  buf->bytesused = static_cast<std::uint32_t>(buffer_bytes_);
  if (format_ == V4L2_PIX_FMT_MJPEG) buf->bytesused = static_cast<std::uint32_t>(mjpeg_payload.size());
  if (step == Step::Short) buf->bytesused = static_cast<std::uint32_t>(buffer_bytes_ / 2);
  buf->length = static_cast<std::uint32_t>(buffer_bytes_);
  return 0;
}

int FakeV4l2Device::ioctl(int fd, unsigned long request, void* arg) {
  if (fd != kFd || !open_) {
    errno = EBADF;
    return -1;
  }
  if (unplugged) {
    errno = ENODEV;
    return -1;
  }
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* cap = static_cast<v4l2_capability*>(arg);
      std::memset(cap, 0, sizeof *cap);
      std::strncpy(reinterpret_cast<char*>(cap->driver), "fake_uvc", sizeof cap->driver - 1);
      cap->device_caps = device_caps;
      cap->capabilities = device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_S_FMT: {
      auto* f = static_cast<v4l2_format*>(arg);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) {
        errno = EINVAL;
        return -1;
      }
      bool offered = false;
      for (std::uint32_t x : formats) offered |= (x == f->fmt.pix.pixelformat);
      format_ = offered ? f->fmt.pix.pixelformat : formats.front();  // drivers adjust, not fail
      f->fmt.pix.pixelformat = format_;
      f->fmt.pix.width = static_cast<std::uint32_t>(width);
      f->fmt.pix.height = static_cast<std::uint32_t>(height);
      if (format_ == V4L2_PIX_FMT_MJPEG) {
        f->fmt.pix.bytesperline = 0;
        f->fmt.pix.sizeimage = static_cast<std::uint32_t>(width * height);
      } else {
        f->fmt.pix.bytesperline = static_cast<std::uint32_t>(2 * width + row_padding);
        f->fmt.pix.sizeimage = f->fmt.pix.bytesperline * static_cast<std::uint32_t>(height);
      }
      buffer_bytes_ = f->fmt.pix.sizeimage;
      return 0;
    }
    case VIDIOC_S_PARM: {
      auto* p = static_cast<v4l2_streamparm*>(arg);
      p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* r = static_cast<v4l2_requestbuffers*>(arg);
      if (r->memory != V4L2_MEMORY_MMAP || streaming_) {
        errno = EINVAL;
        return -1;
      }
      if (r->count > 0 && grant_buffers > 0) r->count = static_cast<std::uint32_t>(grant_buffers);
      buffers_.assign(r->count, std::vector<std::uint8_t>(buffer_bytes_));
      queued_.assign(r->count, false);
      fifo_.clear();
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= buffers_.size()) {
        errno = EINVAL;
        return -1;
      }
      b->length = static_cast<std::uint32_t>(buffer_bytes_);
      b->m.offset = static_cast<std::uint32_t>(b->index * buffer_bytes_);
      return 0;
    }
    case VIDIOC_QBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= buffers_.size() || queued_[b->index]) {
        errno = EINVAL;
        return -1;
      }
      queued_[b->index] = true;
      fifo_.push_back(b->index);
      ++qbufs;
      return 0;
    }
    case VIDIOC_DQBUF: return dqbuf(arg);
    case VIDIOC_STREAMON:
      ++streamons;
      streaming_ = true;
      return 0;
    case VIDIOC_STREAMOFF:
      ++streamoffs;
      streaming_ = false;
      for (std::size_t i = 0; i < queued_.size(); ++i) queued_[i] = false;
      fifo_.clear();
      return 0;
    default: errno = ENOTTY; return -1;
  }
}

}  // namespace galibr::test
