#pragma once
// The CAN message layout of config/galibr.dbc as a table in code (the test
// tests/firmware_host/test_can_dbc.cpp parses the DBC's BO_/SG_ lines and checks that both agree).
// All signals are Intel (little-endian, start bit = LSB). Generic raw/physical packing helpers.
#include "drivers/can/can_frame.hpp"

#include <cstddef>
#include <cstdint>
#include <span>

namespace galibr::drivers::can {

inline constexpr std::uint32_t kStatusId = 0x500;       // GALIBR_STATUS       1280
inline constexpr std::uint32_t kHealthId = 0x501;       // GALIBR_HEALTH       1281
inline constexpr std::uint32_t kResultTransId = 0x502;  // GALIBR_RESULT_TRANS 1282
inline constexpr std::uint32_t kResultRotId = 0x503;    // GALIBR_RESULT_ROT   1283
inline constexpr std::uint32_t kQualityId = 0x504;      // GALIBR_QUALITY      1284
inline constexpr std::uint32_t kFitId = 0x505;          // GALIBR_FIT          1285
inline constexpr std::uint32_t kCommandId = 0x510;      // GALIBR_COMMAND      1296

struct SignalLayout {
  const char* name;
  std::uint8_t start_bit;  // LSB position (Intel)
  std::uint8_t length;     // bits
  bool is_signed;          // two's complement
  double factor;
  double offset;
  double min;              // physical range as in the DBC
  double max;
  const char* unit;
};

struct MessageLayout {
  std::uint32_t id;        // 11-bit identifier
  const char* name;
  std::uint8_t dlc;
  const char* transmitter;
  std::uint32_t cycle_ms;  // 0 = event-triggered
  std::span<const SignalLayout> signals;
};

std::span<const MessageLayout> message_table();
const MessageLayout* find_message(std::uint32_t id);
const MessageLayout* find_message(const char* name);
const SignalLayout* find_signal(const MessageLayout& message, const char* name);

// Raw bit access (no allocation). read_raw sign-extends signed signals.
std::int64_t read_raw(const std::uint8_t* data, const SignalLayout& signal);
void write_raw(std::uint8_t* data, const SignalLayout& signal, std::int64_t raw);
// Physical <-> raw: round to nearest, clamp to the DBC [min|max] range.
std::int64_t physical_to_raw(const SignalLayout& signal, double physical);
double raw_to_physical(const SignalLayout& signal, std::int64_t raw);
// "Signal not available" raw value: all ones (unsigned), most negative (signed).
std::int64_t sna_raw(const SignalLayout& signal);

}  // namespace galibr::drivers::can
