#pragma once
// can-utils candump log format: "(1700000000.123456) can0 123#DEADBEEF" — 10-digit seconds,
// 6-digit microseconds, interface, compact frame (3 hex digits SFF id, 8 for EFF / error
// frames, data as hex pairs, "R" for remote frames).
#include "drivers/can/can_frame.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace galibr::drivers::can {

// Writes one line (with '\n') into buf; returns its length, or 0 if cap is too small
// (64 bytes always suffice for an interface name up to 15 characters). Never allocates.
std::size_t format_candump_line(char* buf, std::size_t cap, std::int64_t unix_time_us, const char* iface,
                                const CanFrame& frame);

struct CandumpRecord {
  std::int64_t unix_time_us = 0;
  char iface[17] = {};
  CanFrame frame;
};

// Parses one line (trailing newline / " T" / " R" direction flags allowed). False on anything
// else (DROPCOUNT lines, CAN FD "##" frames, garbage).
bool parse_candump_line(std::string_view line, CandumpRecord* out);

}  // namespace galibr::drivers::can
