#include "drivers/can/candump_log_bus.hpp"

#include "drivers/can/candump_format.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace galibr::drivers::can {

CandumpLogBus::CandumpLogBus(const std::string& path, const std::string& iface)
    : description_("log:" + path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_APPEND, 0644);
  if (fd_ < 0)
    throw std::runtime_error("can log " + path + ": cannot create (" + std::strerror(errno) + ")");
  std::snprintf(iface_, sizeof iface_, "%s", iface.c_str());
}

CandumpLogBus::~CandumpLogBus() {
  if (fd_ >= 0) {
    ::fsync(fd_);
    ::close(fd_);
  }
}

bool CandumpLogBus::send(const CanFrame& frame) {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  const std::int64_t us = static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
  char line[96];
  const std::size_t n = format_candump_line(line, sizeof line, us, iface_, frame);
  if (n == 0 || ::write(fd_, line, n) != static_cast<ssize_t>(n)) {
    ++stats_.tx_dropped;
    return false;
  }
  ++stats_.tx_frames;
  return true;
}

int CandumpLogBus::receive(CanFrame*, int) { return 0; }

}  // namespace galibr::drivers::can
