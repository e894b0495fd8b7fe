#pragma once
// One classical CAN frame, identifier encoded as in SocketCAN's canid_t (flag bits included) so
// that it converts 1:1 to struct can_frame, gs_usb host frames and candump text.
#include <cstdint>
#include <cstring>

namespace galibr::drivers::can {

inline constexpr std::uint32_t kEffFlag = 0x80000000u;  // 29-bit extended identifier
inline constexpr std::uint32_t kRtrFlag = 0x40000000u;  // remote transmission request
inline constexpr std::uint32_t kErrFlag = 0x20000000u;  // error frame (class bits in the id)
inline constexpr std::uint32_t kSffMask = 0x000007FFu;
inline constexpr std::uint32_t kEffMask = 0x1FFFFFFFu;

struct CanFrame {
  std::uint32_t can_id = 0;  // identifier | flags
  std::uint8_t len = 0;      // 0..8
  std::uint8_t data[8] = {};

  std::uint32_t id() const { return can_id & ((can_id & kEffFlag) ? kEffMask : kSffMask); }
  bool extended() const { return (can_id & kEffFlag) != 0; }
  bool remote() const { return (can_id & kRtrFlag) != 0; }
  bool error() const { return (can_id & kErrFlag) != 0; }
};

inline bool operator==(const CanFrame& a, const CanFrame& b) {
  return a.can_id == b.can_id && a.len == b.len && std::memcmp(a.data, b.data, a.len) == 0;
}

}  // namespace galibr::drivers::can
