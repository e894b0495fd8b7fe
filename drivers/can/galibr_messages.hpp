#pragma once
// Typed encoders/decoders of the Galibr CAN messages (layout: can_layout.hpp = config/galibr.dbc).
// Protection (every message): byte 0 = CRC-8/SAE-J1850 over [id & 0xFF, id >> 8, data[1..7]],
// AliveCounter (bits 8..11) increments modulo 16 per message. Nothing here allocates.
#include "drivers/can/can_frame.hpp"

#include <cstdint>

namespace galibr::drivers::can {

// Values of GALIBR_STATUS.State.
enum class WireState : std::uint8_t {
  kIdle = 0,
  kCollecting = 1,
  kWaitingAlignment = 2,
  kRefining = 3,
  kConverged = 4,
  kNotConverged = 5,
  kFailed = 6,
  kFrozen = 7,
  kSna = 15,
};

// Values of GALIBR_COMMAND.Command.
enum class Command : std::uint8_t { kNone = 0, kStart = 1, kReset = 2, kFreeze = 3, kClear = 4 };
const char* to_string(Command command);

struct StatusSignals {
  WireState state = WireState::kIdle;
  double progress_pct = 0;
  std::uint8_t reason_code = 0;
  bool lidar_alive = false, camera_alive = false;
  bool lidar_dropping = false, camera_dropping = false;
  bool clock_offset_bad = false;
  bool stored_calib_valid = false;
  bool persist_error = false;
  bool can_bus_errors = false;
  bool rt_degraded = false;
  std::uint8_t result_counter = 0;
  std::uint8_t last_command = 0;
  std::uint8_t command_counter = 0;  // modulo 16
};

struct HealthSignals {
  double lidar_rate_hz = 0;
  double camera_rate_hz = 0;
  std::uint32_t lidar_dropped = 0;   // saturates at 254
  std::uint32_t camera_dropped = 0;
  bool clock_offset_known = false;
  double clock_offset_ms = 0;
};

// T_camera_lidar: translation (m) and R = Rx(roll) * Ry(pitch) * Rz(yaw) (degrees).
struct ResultSignals {
  bool valid = false;
  bool from_store = false;
  double translation_m[3] = {0, 0, 0};
  double rpy_deg[3] = {0, 0, 0};
};

struct QualitySignals {
  bool valid = false;
  double sigma_m[3] = {0, 0, 0};
  double sigma_deg[3] = {0, 0, 0};
};

struct FitSignals {
  bool valid = false;
  double residual_px = -1;    // < 0 = not available
  double inlier_pct = -1;     // < 0 = not available
  int lidar_frames = 0;
  int camera_frames = 0;
};

// --- protection ---
std::uint8_t message_crc(const CanFrame& frame);  // over DataID + data[1..7]
void protect(CanFrame* frame, std::uint8_t alive_counter);
enum class CheckResult { kOk, kWrongLength, kBadCrc, kUnknownId };
CheckResult check(const CanFrame& frame);
std::uint8_t alive_counter(const CanFrame& frame);

// --- encoders (the frame gets CRC and counter) ---
CanFrame encode_status(const StatusSignals& s, std::uint8_t alive);
CanFrame encode_health(const HealthSignals& s, std::uint8_t alive);
CanFrame encode_result_trans(const ResultSignals& s, std::uint8_t alive);
CanFrame encode_result_rot(const ResultSignals& s, std::uint8_t alive);
CanFrame encode_quality(const QualitySignals& s, std::uint8_t alive);
CanFrame encode_fit(const FitSignals& s, std::uint8_t alive);
CanFrame encode_command(Command command, std::uint8_t alive);

// --- decoders (return false on wrong id/length/CRC; the signals are left untouched then) ---
bool decode_status(const CanFrame& f, StatusSignals* out);
bool decode_health(const CanFrame& f, HealthSignals* out);
bool decode_result(const CanFrame& trans, const CanFrame& rot, ResultSignals* out);
bool decode_quality(const CanFrame& f, QualitySignals* out);
bool decode_fit(const CanFrame& f, FitSignals* out);
bool decode_command(const CanFrame& f, Command* out);

// Rotation matrix (row-major 3x3) <-> R = Rx(roll) * Ry(pitch) * Rz(yaw), angles in degrees.
void rpy_deg_from_rotation(const double R[9], double rpy_deg[3]);
void rotation_from_rpy_deg(const double rpy_deg[3], double R[9]);

}  // namespace galibr::drivers::can
