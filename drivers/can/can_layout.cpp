#include "drivers/can/can_layout.hpp"

#include <cmath>
#include <cstring>

namespace galibr::drivers::can {
namespace {

constexpr const char* kCtrl = "ROBOT_CTRL";

constexpr SignalLayout kStatus[] = {
    {"Crc", 0, 8, false, 1, 0, 0, 255, ""},
    {"AliveCounter", 8, 4, false, 1, 0, 0, 15, ""},
    {"State", 12, 4, false, 1, 0, 0, 15, ""},
    {"Progress", 16, 8, false, 0.5, 0, 0, 100, "%"},
    {"ReasonCode", 24, 8, false, 1, 0, 0, 255, ""},
    {"LidarAlive", 32, 1, false, 1, 0, 0, 1, ""},
    {"CameraAlive", 33, 1, false, 1, 0, 0, 1, ""},
    {"LidarDropping", 34, 1, false, 1, 0, 0, 1, ""},
    {"CameraDropping", 35, 1, false, 1, 0, 0, 1, ""},
    {"ClockOffsetBad", 36, 1, false, 1, 0, 0, 1, ""},
    {"StoredCalibValid", 37, 1, false, 1, 0, 0, 1, ""},
    {"PersistError", 38, 1, false, 1, 0, 0, 1, ""},
    {"CanBusErrors", 39, 1, false, 1, 0, 0, 1, ""},
    {"RtDegraded", 40, 1, false, 1, 0, 0, 1, ""},
    {"ResultCounter", 48, 8, false, 1, 0, 0, 255, ""},
    {"LastCommand", 56, 4, false, 1, 0, 0, 15, ""},
    {"CommandCounter", 60, 4, false, 1, 0, 0, 15, ""},
};

constexpr SignalLayout kHealth[] = {
    {"Crc", 0, 8, false, 1, 0, 0, 255, ""},
    {"AliveCounter", 8, 4, false, 1, 0, 0, 15, ""},
    {"LidarRate", 16, 8, false, 0.1, 0, 0, 25.4, "Hz"},
    {"CameraRate", 24, 8, false, 0.25, 0, 0, 63.5, "Hz"},
    {"LidarDropped", 32, 8, false, 1, 0, 0, 254, ""},
    {"CameraDropped", 40, 8, false, 1, 0, 0, 254, ""},
    {"ClockOffset", 48, 16, true, 0.1, 0, -3276.7, 3276.7, "ms"},
};

constexpr SignalLayout kResultTrans[] = {
    {"Crc", 0, 8, false, 1, 0, 0, 255, ""},
    {"AliveCounter", 8, 4, false, 1, 0, 0, 15, ""},
    {"Valid", 12, 1, false, 1, 0, 0, 1, ""},
    {"FromStore", 13, 1, false, 1, 0, 0, 1, ""},
    {"TransX", 16, 16, true, 0.0001, 0, -3.2767, 3.2767, "m"},
    {"TransY", 32, 16, true, 0.0001, 0, -3.2767, 3.2767, "m"},
    {"TransZ", 48, 16, true, 0.0001, 0, -3.2767, 3.2767, "m"},
};

constexpr SignalLayout kResultRot[] = {
    {"Crc", 0, 8, false, 1, 0, 0, 255, ""},
    {"AliveCounter", 8, 4, false, 1, 0, 0, 15, ""},
    {"Valid", 12, 1, false, 1, 0, 0, 1, ""},
    {"FromStore", 13, 1, false, 1, 0, 0, 1, ""},
    {"Roll", 16, 16, true, 0.01, 0, -180, 180, "deg"},
    {"Pitch", 32, 16, true, 0.01, 0, -180, 180, "deg"},
    {"Yaw", 48, 16, true, 0.01, 0, -180, 180, "deg"},
};

constexpr SignalLayout kQuality[] = {
    {"Crc", 0, 8, false, 1, 0, 0, 255, ""},
    {"AliveCounter", 8, 4, false, 1, 0, 0, 15, ""},
    {"Valid", 12, 1, false, 1, 0, 0, 1, ""},
    {"SigmaX", 16, 8, false, 0.0005, 0, 0, 0.127, "m"},
    {"SigmaY", 24, 8, false, 0.0005, 0, 0, 0.127, "m"},
    {"SigmaZ", 32, 8, false, 0.0005, 0, 0, 0.127, "m"},
    {"SigmaRoll", 40, 8, false, 0.01, 0, 0, 2.54, "deg"},
    {"SigmaPitch", 48, 8, false, 0.01, 0, 0, 2.54, "deg"},
    {"SigmaYaw", 56, 8, false, 0.01, 0, 0, 2.54, "deg"},
};

constexpr SignalLayout kFit[] = {
    {"Crc", 0, 8, false, 1, 0, 0, 255, ""},
    {"AliveCounter", 8, 4, false, 1, 0, 0, 15, ""},
    {"Valid", 12, 1, false, 1, 0, 0, 1, ""},
    {"Residual", 16, 16, false, 0.01, 0, 0, 655.34, "px"},
    {"InlierRatio", 32, 8, false, 0.5, 0, 0, 100, "%"},
    {"LidarFrames", 40, 12, false, 1, 0, 0, 4095, ""},
    {"CameraFrames", 52, 12, false, 1, 0, 0, 4095, ""},
};

constexpr SignalLayout kCommand[] = {
    {"Crc", 0, 8, false, 1, 0, 0, 255, ""},
    {"AliveCounter", 8, 4, false, 1, 0, 0, 15, ""},
    {"Command", 12, 4, false, 1, 0, 0, 15, ""},
};

const MessageLayout kMessages[] = {
    {kStatusId, "GALIBR_STATUS", 8, "GALIBR", 100, kStatus},
    {kHealthId, "GALIBR_HEALTH", 8, "GALIBR", 100, kHealth},
    {kResultTransId, "GALIBR_RESULT_TRANS", 8, "GALIBR", 100, kResultTrans},
    {kResultRotId, "GALIBR_RESULT_ROT", 8, "GALIBR", 100, kResultRot},
    {kQualityId, "GALIBR_QUALITY", 8, "GALIBR", 100, kQuality},
    {kFitId, "GALIBR_FIT", 8, "GALIBR", 100, kFit},
    {kCommandId, "GALIBR_COMMAND", 8, kCtrl, 0, kCommand},
};

}  // namespace

std::span<const MessageLayout> message_table() { return kMessages; }

const MessageLayout* find_message(std::uint32_t id) {
  for (const auto& m : kMessages)
    if (m.id == id) return &m;
  return nullptr;
}

const MessageLayout* find_message(const char* name) {
  for (const auto& m : kMessages)
    if (std::strcmp(m.name, name) == 0) return &m;
  return nullptr;
}

const SignalLayout* find_signal(const MessageLayout& message, const char* name) {
  for (const auto& s : message.signals)
    if (std::strcmp(s.name, name) == 0) return &s;
  return nullptr;
}

std::int64_t read_raw(const std::uint8_t* data, const SignalLayout& signal) {
  std::uint64_t value = 0;
  for (int i = 0; i < signal.length; ++i) {
    const int bit = signal.start_bit + i;
    if (data[bit / 8] & (1u << (bit % 8))) value |= (std::uint64_t{1} << i);
  }
  if (signal.is_signed && signal.length < 64 && (value & (std::uint64_t{1} << (signal.length - 1))))
    value |= ~((std::uint64_t{1} << signal.length) - 1);
  return static_cast<std::int64_t>(value);
}

void write_raw(std::uint8_t* data, const SignalLayout& signal, std::int64_t raw) {
  const std::uint64_t value = static_cast<std::uint64_t>(raw);
  for (int i = 0; i < signal.length; ++i) {
    const int bit = signal.start_bit + i;
    const auto mask = static_cast<std::uint8_t>(1u << (bit % 8));
    if (value & (std::uint64_t{1} << i)) data[bit / 8] |= mask;
    else data[bit / 8] &= static_cast<std::uint8_t>(~mask);
  }
}

std::int64_t physical_to_raw(const SignalLayout& signal, double physical) {
  if (std::isnan(physical)) return sna_raw(signal);
  if (physical < signal.min) physical = signal.min;
  if (physical > signal.max) physical = signal.max;
  double raw = std::nearbyint((physical - signal.offset) / signal.factor);
  // Stay inside the bit width even if min/max were rounded generously.
  const double lo = signal.is_signed ? -std::ldexp(1.0, signal.length - 1) : 0.0;
  const double hi = signal.is_signed ? std::ldexp(1.0, signal.length - 1) - 1 : std::ldexp(1.0, signal.length) - 1;
  if (raw < lo) raw = lo;
  if (raw > hi) raw = hi;
  return static_cast<std::int64_t>(raw);
}

double raw_to_physical(const SignalLayout& signal, std::int64_t raw) {
  return static_cast<double>(raw) * signal.factor + signal.offset;
}

std::int64_t sna_raw(const SignalLayout& signal) {
  if (signal.is_signed) return -(std::int64_t{1} << (signal.length - 1));
  return static_cast<std::int64_t>((std::uint64_t{1} << signal.length) - 1);
}

}  // namespace galibr::drivers::can
