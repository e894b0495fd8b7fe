#pragma once
// Pluggable sensor sources of galibrd (contract between G1 = daemon and G2 = live drivers).
//
// The daemon owns the threads, the rings and the pools; a source only fills a slot it is handed.
//   LiDAR thread:  LidarSource::poll(timeout, &scan_slot)   -> scan ring -> calibration thread
//   camera thread: CameraSource::poll(timeout, &frame_slot) -> frame ring -> calibration thread
// Slots come from fixed pools preallocated at start-up (LidarScan::points reserved to
// `max_points`, CameraFrame::image created at the configured size/type) and are reused: a
// source must fill them in place (points.clear() + push_back within capacity, image.create() with
// the same size/type is a no-op) so the real-time threads allocate nothing after start-up.
//
// Chosen on the command line:
//   --lidar udp:HOST:PORT --metadata FILE       -> LidarSourceSpec{scheme "udp", ...}
//   --camera v4l2:/dev/videoN | frames:DIR      -> CameraSourceSpec{scheme "v4l2"|"frames", ...}
// Factory hook (G2): provide, in drivers/, the two headers below, each declaring a function that
// throws std::runtime_error (message naming the source) when the source cannot be created:
//   drivers/ouster/udp_lidar_source.hpp:
//     namespace galibr::drivers {
//     std::unique_ptr<galibr::firmware::LidarSource> make_udp_lidar_source(
//         const galibr::firmware::LidarSourceSpec& spec); }
//   drivers/v4l2/camera_sources.hpp:
//     namespace galibr::drivers {
//     std::unique_ptr<galibr::firmware::CameraSource> make_camera_source(   // v4l2 and frames
//         const galibr::firmware::CameraSourceSpec& spec); }
// firmware_host/source_factory.cpp picks them up with __has_include, so commit each header
// together with its .cpp. Unknown schemes are rejected by the daemon with a clear error.
#include "core/types.hpp"

#include <cstdint>
#include <string>

namespace galibr::firmware {

enum class PollResult {
  kNothing,  // timeout elapsed, slot untouched (or partially filled: the daemon ignores it)
  kData,     // the slot holds one complete scan / frame
  kEnd,      // the source is finished (end of a recording); the daemon stops polling it
  kError,    // a recoverable error (counted); the daemon keeps polling
};

// Counters a source keeps (plain values; read by the thread that owns the source).
struct SourceCounters {
  std::uint64_t packets = 0;          // datagrams / buffers received
  std::uint64_t packets_dropped = 0;  // lost on the wire or by the driver (sequence gaps)
  std::uint64_t bad_packets = 0;      // rejected as malformed
  std::uint64_t items = 0;            // complete scans / frames produced
};

struct LidarSourceSpec {
  std::string scheme;         // "udp"
  std::string host;           // bind / sensor address ("0.0.0.0" for any)
  int port = 7502;            // LiDAR data port
  std::string metadata_path;  // Ouster sensor metadata JSON (--metadata)
  std::size_t max_points = 0; // capacity reserved in every scan slot
};

struct CameraSourceSpec {
  std::string scheme;    // "v4l2" or "frames"
  std::string location;  // /dev/videoN or a recording directory
  int width = 0, height = 0;  // configured image size (slots are preallocated with it)
  double fps = 0;
  bool gray = true;      // slots hold CV_8UC1 when true, else CV_8UC3 (BGR)
};

class LidarSource {
 public:
  virtual ~LidarSource() = default;
  // Human-readable description for logs ("udp 0.0.0.0:7502, OS0-128 1024x10").
  virtual std::string describe() const = 0;
  // Called once on the LiDAR thread before the loop. May allocate. Throws on failure.
  virtual void open() = 0;
  // Waits at most timeout_ns for data. On kData *scan holds one complete sweep:
  // stamp_ns on the LiDAR clock; *host_arrival_ns = CLOCK_MONOTONIC when its last packet arrived
  // (the daemon estimates the LiDAR-camera clock offset from these pairs).
  // Must not allocate after the first few calls (scan->points stays within its capacity).
  virtual PollResult poll(std::int64_t timeout_ns, LidarScan* scan, std::int64_t* host_arrival_ns) = 0;
  virtual void close() = 0;
  virtual SourceCounters counters() const = 0;
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  virtual std::string describe() const = 0;
  virtual void open() = 0;
  // Intrinsics if the source knows them (recording dir); false = use the rig config's.
  virtual bool intrinsics(CameraIntrinsics* out) const { (void)out; return false; }
  // Waits at most timeout_ns. On kData *frame holds one image (written into the preallocated
  // frame->image) with stamp_ns on the camera's clock (V4L2: CLOCK_MONOTONIC start of exposure),
  // *host_arrival_ns = CLOCK_MONOTONIC at dequeue.
  virtual PollResult poll(std::int64_t timeout_ns, CameraFrame* frame, std::int64_t* host_arrival_ns) = 0;
  virtual void close() = 0;
  virtual SourceCounters counters() const = 0;
};

}  // namespace galibr::firmware
