#include "drivers/can/candump_format.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstring>

namespace galibr::drivers::can {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::size_t format_candump_line(char* buf, std::size_t cap, std::int64_t unix_time_us, const char* iface,
                                const CanFrame& frame) {
  if (unix_time_us < 0) unix_time_us = 0;
  const int head = std::snprintf(buf, cap, "(%010" PRId64 ".%06" PRId64 ") %s ", unix_time_us / 1000000,
                                 unix_time_us % 1000000, iface);
  if (head < 0 || static_cast<std::size_t>(head) + 8 + 1 + 16 + 2 > cap) return 0;
  std::size_t n = static_cast<std::size_t>(head);
  const bool long_id = frame.extended() || frame.error();
  const std::uint32_t id = frame.error() ? (frame.can_id & (kEffMask | kErrFlag))
                                         : (frame.extended() ? (frame.can_id & kEffMask) : (frame.can_id & kSffMask));
  const int digits = long_id ? 8 : 3;
  for (int i = digits - 1; i >= 0; --i) buf[n++] = kHex[(id >> (4 * i)) & 0xF];
  buf[n++] = '#';
  if (frame.remote()) {
    buf[n++] = 'R';
  } else {
    const int len = frame.len > 8 ? 8 : frame.len;
    for (int i = 0; i < len; ++i) {
      buf[n++] = kHex[frame.data[i] >> 4];
      buf[n++] = kHex[frame.data[i] & 0xF];
    }
  }
  buf[n++] = '\n';
  buf[n] = '\0';
  return n;
}

bool parse_candump_line(std::string_view line, CandumpRecord* out) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r' || line.back() == ' ')) line.remove_suffix(1);
  if (line.size() < 4 || line[0] != '(') return false;
  const std::size_t close = line.find(')');
  if (close == std::string_view::npos) return false;
  const std::string_view stamp = line.substr(1, close - 1);
  const std::size_t dot = stamp.find('.');
  if (dot == std::string_view::npos || dot == 0 || stamp.size() - dot - 1 != 6) return false;
  std::int64_t sec = 0, usec = 0;
  for (std::size_t i = 0; i < dot; ++i) {
    if (stamp[i] < '0' || stamp[i] > '9' || i > 12) return false;
    sec = sec * 10 + (stamp[i] - '0');
  }
  for (std::size_t i = dot + 1; i < stamp.size(); ++i) {
    if (stamp[i] < '0' || stamp[i] > '9') return false;
    usec = usec * 10 + (stamp[i] - '0');
  }
  std::string_view rest = line.substr(close + 1);
  if (rest.empty() || rest[0] != ' ') return false;
  rest.remove_prefix(1);
  const std::size_t space = rest.find(' ');
  if (space == std::string_view::npos || space == 0 || space > 16) return false;
  CandumpRecord rec;
  rec.unix_time_us = sec * 1000000 + usec;
  std::memcpy(rec.iface, rest.data(), space);
  rec.iface[space] = '\0';
  std::string_view frame = rest.substr(space + 1);
  const std::size_t tail = frame.find(' ');  // optional " T"/" R" direction flag
  if (tail != std::string_view::npos) {
    const std::string_view flag = frame.substr(tail + 1);
    if (flag != "T" && flag != "R") return false;
    frame = frame.substr(0, tail);
  }
  const std::size_t hash = frame.find('#');
  if (hash != 3 && hash != 8) return false;
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = hex_value(frame[i]);
    if (v < 0) return false;
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  std::string_view data = frame.substr(hash + 1);
  if (!data.empty() && data[0] == '#') return false;  // CAN FD not supported here
  if (hash == 3) {
    if (id > kSffMask) return false;
    rec.frame.can_id = id;
  } else if (id & kErrFlag) {
    rec.frame.can_id = id;
  } else {
    rec.frame.can_id = (id & kEffMask) | kEffFlag;
  }
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    rec.frame.can_id |= kRtrFlag;
    rec.frame.len = 0;
    if (data.size() == 2 && data[1] >= '0' && data[1] <= '8') rec.frame.len = static_cast<std::uint8_t>(data[1] - '0');
    else if (data.size() != 1) return false;
    *out = rec;
    return true;
  }
  std::uint8_t len = 0;
  for (std::size_t i = 0; i < data.size();) {
    if (data[i] == '.') {
      ++i;
      continue;
    }
    if (data[i] == '_') break;  // len8_dlc suffix: ignored
    if (i + 1 >= data.size() || len >= 8) return false;
    const int hi = hex_value(data[i]), lo = hex_value(data[i + 1]);
    if (hi < 0 || lo < 0) return false;
    rec.frame.data[len++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  rec.frame.len = len;
  *out = rec;
  return true;
}

}  // namespace galibr::drivers::can
