#include "drivers/can/galibr_messages.hpp"

#include "drivers/can/can_layout.hpp"
#include "drivers/can/crc8.hpp"

#include <cmath>

namespace galibr::drivers::can {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

const SignalLayout& sig(std::uint32_t id, const char* name) {
  // The table is static and the names are compile-time literals checked by the unit tests;
  // a miss would be a programming error, fall back to the CRC signal (harmless) rather than crash.
  const MessageLayout* m = find_message(id);
  const SignalLayout* s = find_signal(*m, name);
  return s ? *s : m->signals[0];
}

void put(CanFrame* f, const char* name, double physical) {
  const SignalLayout& s = sig(f->id(), name);
  write_raw(f->data, s, physical_to_raw(s, physical));
}
void put_bool(CanFrame* f, const char* name, bool value) { put(f, name, value ? 1.0 : 0.0); }
void put_sna(CanFrame* f, const char* name) {
  const SignalLayout& s = sig(f->id(), name);
  write_raw(f->data, s, sna_raw(s));
}
double get(const CanFrame& f, const char* name) {
  const SignalLayout& s = sig(f.id(), name);
  return raw_to_physical(s, read_raw(f.data, s));
}
bool is_sna(const CanFrame& f, const char* name) {
  const SignalLayout& s = sig(f.id(), name);
  return read_raw(f.data, s) == sna_raw(s);
}

CanFrame blank(std::uint32_t id) {
  CanFrame f;
  f.can_id = id;
  f.len = 8;
  return f;
}

bool valid_frame(const CanFrame& f, std::uint32_t id) {
  return f.id() == id && !f.extended() && !f.error() && !f.remote() && check(f) == CheckResult::kOk;
}

}  // namespace

const char* to_string(Command command) {
  switch (command) {
    case Command::kNone: return "none";
    case Command::kStart: return "start";
    case Command::kReset: return "reset";
    case Command::kFreeze: return "freeze";
    case Command::kClear: return "clear";
  }
  return "unknown";
}

std::uint8_t message_crc(const CanFrame& frame) {
  const std::uint32_t id = frame.id();
  const std::uint8_t data_id[2] = {static_cast<std::uint8_t>(id & 0xFF), static_cast<std::uint8_t>((id >> 8) & 0xFF)};
  std::uint8_t crc = crc8_update(kCrc8Init, data_id, 2);
  if (frame.len > 1) crc = crc8_update(crc, frame.data + 1, static_cast<std::size_t>(frame.len - 1));
  return crc8_finish(crc);
}

void protect(CanFrame* frame, std::uint8_t alive) {
  frame->data[1] = static_cast<std::uint8_t>((frame->data[1] & 0xF0) | (alive & 0x0F));
  frame->data[0] = message_crc(*frame);
}

CheckResult check(const CanFrame& frame) {
  const MessageLayout* m = find_message(frame.id());
  if (!m) return CheckResult::kUnknownId;
  if (frame.len != m->dlc) return CheckResult::kWrongLength;
  if (frame.data[0] != message_crc(frame)) return CheckResult::kBadCrc;
  return CheckResult::kOk;
}

std::uint8_t alive_counter(const CanFrame& frame) { return frame.data[1] & 0x0F; }

CanFrame encode_status(const StatusSignals& s, std::uint8_t alive) {
  CanFrame f = blank(kStatusId);
  put(&f, "State", static_cast<double>(s.state));
  put(&f, "Progress", s.progress_pct);
  put(&f, "ReasonCode", s.reason_code);
  put_bool(&f, "LidarAlive", s.lidar_alive);
  put_bool(&f, "CameraAlive", s.camera_alive);
  put_bool(&f, "LidarDropping", s.lidar_dropping);
  put_bool(&f, "CameraDropping", s.camera_dropping);
  put_bool(&f, "ClockOffsetBad", s.clock_offset_bad);
  put_bool(&f, "StoredCalibValid", s.stored_calib_valid);
  put_bool(&f, "PersistError", s.persist_error);
  put_bool(&f, "CanBusErrors", s.can_bus_errors);
  put_bool(&f, "RtDegraded", s.rt_degraded);
  put(&f, "ResultCounter", s.result_counter);
  put(&f, "LastCommand", s.last_command & 0x0F);
  put(&f, "CommandCounter", s.command_counter & 0x0F);
  protect(&f, alive);
  return f;
}

CanFrame encode_health(const HealthSignals& s, std::uint8_t alive) {
  CanFrame f = blank(kHealthId);
  put(&f, "LidarRate", s.lidar_rate_hz);
  put(&f, "CameraRate", s.camera_rate_hz);
  put(&f, "LidarDropped", static_cast<double>(s.lidar_dropped));
  put(&f, "CameraDropped", static_cast<double>(s.camera_dropped));
  if (s.clock_offset_known) put(&f, "ClockOffset", s.clock_offset_ms);
  else put_sna(&f, "ClockOffset");
  protect(&f, alive);
  return f;
}

CanFrame encode_result_trans(const ResultSignals& s, std::uint8_t alive) {
  CanFrame f = blank(kResultTransId);
  put_bool(&f, "Valid", s.valid);
  put_bool(&f, "FromStore", s.from_store);
  const char* names[3] = {"TransX", "TransY", "TransZ"};
  for (int i = 0; i < 3; ++i) {
    if (s.valid) put(&f, names[i], s.translation_m[i]);
    else put_sna(&f, names[i]);
  }
  protect(&f, alive);
  return f;
}

CanFrame encode_result_rot(const ResultSignals& s, std::uint8_t alive) {
  CanFrame f = blank(kResultRotId);
  put_bool(&f, "Valid", s.valid);
  put_bool(&f, "FromStore", s.from_store);
  const char* names[3] = {"Roll", "Pitch", "Yaw"};
  for (int i = 0; i < 3; ++i) {
    if (s.valid) put(&f, names[i], s.rpy_deg[i]);
    else put_sna(&f, names[i]);
  }
  protect(&f, alive);
  return f;
}

CanFrame encode_quality(const QualitySignals& s, std::uint8_t alive) {
  CanFrame f = blank(kQualityId);
  put_bool(&f, "Valid", s.valid);
  const char* t[3] = {"SigmaX", "SigmaY", "SigmaZ"};
  const char* r[3] = {"SigmaRoll", "SigmaPitch", "SigmaYaw"};
  for (int i = 0; i < 3; ++i) {
    // Negative sigma = unknown; too large saturates at the maximum below the SNA value.
    if (s.valid && s.sigma_m[i] >= 0) put(&f, t[i], s.sigma_m[i]);
    else put_sna(&f, t[i]);
    if (s.valid && s.sigma_deg[i] >= 0) put(&f, r[i], s.sigma_deg[i]);
    else put_sna(&f, r[i]);
  }
  protect(&f, alive);
  return f;
}

CanFrame encode_fit(const FitSignals& s, std::uint8_t alive) {
  CanFrame f = blank(kFitId);
  put_bool(&f, "Valid", s.valid);
  if (s.valid && s.residual_px >= 0) put(&f, "Residual", s.residual_px);
  else put_sna(&f, "Residual");
  if (s.valid && s.inlier_pct >= 0) put(&f, "InlierRatio", s.inlier_pct);
  else put_sna(&f, "InlierRatio");
  put(&f, "LidarFrames", s.lidar_frames < 0 ? 0 : (s.lidar_frames > 4094 ? 4094 : s.lidar_frames));
  put(&f, "CameraFrames", s.camera_frames < 0 ? 0 : (s.camera_frames > 4094 ? 4094 : s.camera_frames));
  protect(&f, alive);
  return f;
}

CanFrame encode_command(Command command, std::uint8_t alive) {
  CanFrame f = blank(kCommandId);
  put(&f, "Command", static_cast<double>(command));
  protect(&f, alive);
  return f;
}

bool decode_status(const CanFrame& f, StatusSignals* out) {
  if (!valid_frame(f, kStatusId)) return false;
  out->state = static_cast<WireState>(static_cast<int>(get(f, "State")));
  out->progress_pct = get(f, "Progress");
  out->reason_code = static_cast<std::uint8_t>(get(f, "ReasonCode"));
  out->lidar_alive = get(f, "LidarAlive") != 0;
  out->camera_alive = get(f, "CameraAlive") != 0;
  out->lidar_dropping = get(f, "LidarDropping") != 0;
  out->camera_dropping = get(f, "CameraDropping") != 0;
  out->clock_offset_bad = get(f, "ClockOffsetBad") != 0;
  out->stored_calib_valid = get(f, "StoredCalibValid") != 0;
  out->persist_error = get(f, "PersistError") != 0;
  out->can_bus_errors = get(f, "CanBusErrors") != 0;
  out->rt_degraded = get(f, "RtDegraded") != 0;
  out->result_counter = static_cast<std::uint8_t>(get(f, "ResultCounter"));
  out->last_command = static_cast<std::uint8_t>(get(f, "LastCommand"));
  out->command_counter = static_cast<std::uint8_t>(get(f, "CommandCounter"));
  return true;
}

bool decode_health(const CanFrame& f, HealthSignals* out) {
  if (!valid_frame(f, kHealthId)) return false;
  out->lidar_rate_hz = get(f, "LidarRate");
  out->camera_rate_hz = get(f, "CameraRate");
  out->lidar_dropped = static_cast<std::uint32_t>(get(f, "LidarDropped"));
  out->camera_dropped = static_cast<std::uint32_t>(get(f, "CameraDropped"));
  out->clock_offset_known = !is_sna(f, "ClockOffset");
  out->clock_offset_ms = out->clock_offset_known ? get(f, "ClockOffset") : 0;
  return true;
}

bool decode_result(const CanFrame& trans, const CanFrame& rot, ResultSignals* out) {
  if (!valid_frame(trans, kResultTransId) || !valid_frame(rot, kResultRotId)) return false;
  out->valid = get(trans, "Valid") != 0 && get(rot, "Valid") != 0;
  out->from_store = get(trans, "FromStore") != 0;
  const char* t[3] = {"TransX", "TransY", "TransZ"};
  const char* r[3] = {"Roll", "Pitch", "Yaw"};
  for (int i = 0; i < 3; ++i) {
    out->translation_m[i] = out->valid ? get(trans, t[i]) : 0;
    out->rpy_deg[i] = out->valid ? get(rot, r[i]) : 0;
  }
  return true;
}

bool decode_quality(const CanFrame& f, QualitySignals* out) {
  if (!valid_frame(f, kQualityId)) return false;
  out->valid = get(f, "Valid") != 0;
  const char* t[3] = {"SigmaX", "SigmaY", "SigmaZ"};
  const char* r[3] = {"SigmaRoll", "SigmaPitch", "SigmaYaw"};
  for (int i = 0; i < 3; ++i) {
    out->sigma_m[i] = is_sna(f, t[i]) ? -1 : get(f, t[i]);
    out->sigma_deg[i] = is_sna(f, r[i]) ? -1 : get(f, r[i]);
  }
  return true;
}

bool decode_fit(const CanFrame& f, FitSignals* out) {
  if (!valid_frame(f, kFitId)) return false;
  out->valid = get(f, "Valid") != 0;
  out->residual_px = is_sna(f, "Residual") ? -1 : get(f, "Residual");
  out->inlier_pct = is_sna(f, "InlierRatio") ? -1 : get(f, "InlierRatio");
  out->lidar_frames = static_cast<int>(get(f, "LidarFrames"));
  out->camera_frames = static_cast<int>(get(f, "CameraFrames"));
  return true;
}

bool decode_command(const CanFrame& f, Command* out) {
  if (!valid_frame(f, kCommandId)) return false;
  const int c = static_cast<int>(get(f, "Command"));
  if (c < 0 || c > static_cast<int>(Command::kClear)) return false;
  *out = static_cast<Command>(c);
  return true;
}

void rpy_deg_from_rotation(const double R[9], double rpy_deg[3]) {
  // R = Rx(r) Ry(p) Rz(y):  R02 = sin p,  R12 = -sin r cos p,  R22 = cos r cos p,
  //                         R01 = -cos p sin y,  R00 = cos p cos y.
  double s = R[2];
  if (s > 1) s = 1;
  if (s < -1) s = -1;
  const double pitch = std::asin(s);
  double roll, yaw;
  if (std::fabs(s) < 0.999999) {
    roll = std::atan2(-R[5], R[8]);
    yaw = std::atan2(-R[1], R[0]);
  } else {  // gimbal lock: put everything into roll
    yaw = 0;
    roll = std::atan2(R[7], R[4]);
  }
  rpy_deg[0] = roll * kDeg;
  rpy_deg[1] = pitch * kDeg;
  rpy_deg[2] = yaw * kDeg;
}

void rotation_from_rpy_deg(const double rpy_deg[3], double R[9]) {
  const double cr = std::cos(rpy_deg[0] / kDeg), sr = std::sin(rpy_deg[0] / kDeg);
  const double cp = std::cos(rpy_deg[1] / kDeg), sp = std::sin(rpy_deg[1] / kDeg);
  const double cy = std::cos(rpy_deg[2] / kDeg), sy = std::sin(rpy_deg[2] / kDeg);
  R[0] = cp * cy;                 R[1] = -cp * sy;                R[2] = sp;
  R[3] = cr * sy + sr * sp * cy;  R[4] = cr * cy - sr * sp * sy;  R[5] = -sr * cp;
  R[6] = sr * sy - cr * sp * cy;  R[7] = sr * cy + cr * sp * sy;  R[8] = cr * cp;
}

}  // namespace galibr::drivers::can
