#pragma once
// Persistence of the last good calibration in --state-dir:
//   calibration.galibr      current good calibration
//   calibration.galibr.bak  the previous good one (kept when a new one is saved)
// File format (versioned, checksummed; text so that it can be inspected):
//   GALIBR-CALIBRATION 1
//   payload-bytes: <N>
//   payload-crc32: <8 hex digits, CRC-32/IEEE of the payload bytes>
//   ---
//   <payload: N bytes of YAML: status, reason_code, reason, T_camera_lidar (4x4 row-major),
//    sigma [x y z (m) roll pitch yaw (rad)], residual_px, inlier_ratio, frames, rig, saved_unix_s>
// Writes go through drivers/io write_file_atomic (temp file + fsync + rename + directory fsync),
// so a crash leaves either the old or the new file, plus at most a stale ".tmp" that load()
// ignores and removes. Only `converged` results are saved, and a result is written only after its
// own encoding re-parses to the same values: a bad file never replaces a good one. A corrupt
// current file is reported and the backup is used instead; nothing is deleted.
#include "core/pipeline/calibration_result.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace galibr::firmware {

struct StoredCalibration {
  CalibrationResult result;
  std::string rig;
  std::int64_t saved_unix_s = 0;
};

std::string encode_calibration_file(const StoredCalibration& calibration);
// False (with *error saying why) on a wrong magic/version, length, checksum or payload.
bool decode_calibration_file(const std::string& bytes, StoredCalibration* out, std::string* error);

struct StoreLoadReport {
  bool loaded = false;
  bool from_backup = false;
  bool problem = false;                 // something was corrupt or unreadable
  StoredCalibration calibration;
  std::vector<std::string> notes;       // human-readable, one per event
};

class CalibrationStore {
 public:
  explicit CalibrationStore(std::filesystem::path dir);
  const std::filesystem::path& file() const { return file_; }
  const std::filesystem::path& backup() const { return backup_; }

  // Creates the directory if needed. Never throws.
  StoreLoadReport load();
  // Saves a converged result (previous good one -> .bak). Never throws; false + *error on failure.
  bool save(const StoredCalibration& calibration, std::string* error);
  // Forgets the stored calibration: current and backup are renamed to *.cleared (kept for
  // forensics, never loaded). Never throws.
  bool clear(std::string* error);

 private:
  std::filesystem::path dir_, file_, backup_;
};

}  // namespace galibr::firmware
