#pragma once
// The LiDAR front-end stage: the daemon's second LiDAR thread. It takes assembled scans from the
// LiDAR receive thread's channel, runs core's LiDAR front end (deskew, IESKF odometry, TRAVEL
// ground, plane, ground window) and hands one LidarGroundSample per scan to the calibration thread.
// Running it here, beside the receive thread and the calibration thread (camera tracking,
// GP-init, refinement), is what lets the daemon keep up with 10 Hz scans on a two-core PC.
//
// All memory is taken at construction (front end, sample slots with point capacity); iterate()
// allocates nothing after the front end's warm-up. A reset requested from another thread
// (RESET command) starts a new odometry at the next scan; samples carry the generation of the
// odometry that produced them so the consumer can ignore stale ones.
#include "core/gpinit/lidar_frontend.hpp"
#include "core/pipeline/calibrator.hpp"
#include "firmware_host/sensor_stages.hpp"

#include <atomic>
#include <cstdint>

namespace galibr::firmware {

struct SampleSlot {
  LidarGroundSample sample;
  std::int64_t scan_stamp_ns = 0;  // the scan's stamp (LiDAR clock)
  std::int64_t host_ns = 0;        // when the scan was complete on the host
  std::uint32_t generation = 0;    // odometry generation (see request_reset)
};

// Prepares a sample slot's point vectors to the pipeline's caps (no allocation when filled later).
void reserve_sample(const CalibratorPipelineConfig& pipeline, SampleSlot* slot);

struct FrontendCounters {
  rt::Counter scans;           // scans processed
  rt::Counter dropped;         // samples dropped: the calibration thread held every slot
  rt::Counter resets;          // odometry restarts on request
  rt::Counter busy_ns;         // total processing time
  rt::Counter max_scan_ns;     // slowest scan so far
};

class LidarFrontendStage {
 public:
  LidarFrontendStage(rt::PoolChannel<ScanSlot>& scans, rt::PoolChannel<SampleSlot>& samples,
                     const gpinit::LidarFrontendConfig& frontend, const CalibratorPipelineConfig& pipeline,
                     FrontendCounters& counters);

  // Processes one waiting scan (true) or returns false at once when none is waiting.
  bool iterate();
  // Thread-safe: the scans after this call go to a new odometry tagged `generation`.
  void request_reset(std::uint32_t generation) { requested_.store(generation, std::memory_order_release); }
  std::uint32_t generation() const { return generation_; }
  const gpinit::LidarFrontend& frontend() const { return frontend_; }

 private:
  rt::PoolChannel<ScanSlot>& scans_;
  rt::PoolChannel<SampleSlot>& samples_;
  CalibratorPipelineConfig pipeline_;
  FrontendCounters& counters_;
  gpinit::LidarFrontend frontend_;
  std::atomic<std::uint32_t> requested_{0};
  std::uint32_t generation_ = 0;
  std::uint32_t held_;
};

}  // namespace galibr::firmware
