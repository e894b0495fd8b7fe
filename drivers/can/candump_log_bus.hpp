#pragma once
// CAN "bus" that appends every sent frame to a candump-format log file (one write() per line,
// CLOCK_REALTIME stamps, interface name "can0" by default). Receives nothing. The log can be
// replayed on a real bus with `canplayer -I FILE` and decoded with `galibr candump FILE`.
#include "drivers/can/can_bus.hpp"

#include <string>

namespace galibr::drivers::can {

class CandumpLogBus : public CanBus {
 public:
  // Creates/truncates `path`; throws std::runtime_error naming the file on failure.
  explicit CandumpLogBus(const std::string& path, const std::string& iface = "can0");
  ~CandumpLogBus() override;
  CandumpLogBus(const CandumpLogBus&) = delete;
  CandumpLogBus& operator=(const CandumpLogBus&) = delete;

  const std::string& describe() const override { return description_; }
  bool send(const CanFrame& frame) override;
  int receive(CanFrame* out, int max) override;
  CanBusStats stats() const override { return stats_; }

 private:
  int fd_ = -1;
  char iface_[17] = {};
  std::string description_;
  CanBusStats stats_;
};

}  // namespace galibr::drivers::can
