#include "firmware_host/lidar_frontend_stage.hpp"

#include "rt/monotonic_time.hpp"

#include <algorithm>

namespace galibr::firmware {

void reserve_sample(const CalibratorPipelineConfig& pipeline, SampleSlot* slot) {
  slot->sample.ground.reserve(static_cast<std::size_t>(std::max(0, pipeline.lidar_ground_points)));
  slot->sample.non_ground.reserve(static_cast<std::size_t>(std::max(0, pipeline.refine_points_per_scan)));
}

LidarFrontendStage::LidarFrontendStage(rt::PoolChannel<ScanSlot>& scans, rt::PoolChannel<SampleSlot>& samples,
                                       const gpinit::LidarFrontendConfig& frontend,
                                       const CalibratorPipelineConfig& pipeline, FrontendCounters& counters)
    : scans_(scans),
      samples_(samples),
      pipeline_(pipeline),
      counters_(counters),
      frontend_(frontend),
      held_(samples.acquire()) {}

bool LidarFrontendStage::iterate() {
  std::uint32_t idx;
  if (!scans_.try_receive(&idx)) return false;
  const std::uint32_t wanted = requested_.load(std::memory_order_acquire);
  if (wanted != generation_) {
    frontend_.reset();
    generation_ = wanted;
    counters_.resets.add();
  }
  const ScanSlot& in = scans_[idx];
  const std::int64_t t0 = rt::monotonic_ns();
  const gpinit::LidarFrameResult& r = frontend_.process(in.scan);
  if (held_ == rt::ObjectPool<SampleSlot>::kNone) held_ = samples_.acquire();
  if (held_ != rt::ObjectPool<SampleSlot>::kNone) {
    SampleSlot& out = samples_[held_];
    fill_lidar_sample(frontend_, r, pipeline_, &out.sample);
    out.scan_stamp_ns = in.scan.stamp_ns;
    out.host_ns = in.host_ns;
    out.generation = generation_;
    samples_.publish(held_);
    held_ = samples_.acquire();
  } else {
    samples_.count_drop();  // the odometry has still seen the scan: only its sample is lost
    counters_.dropped.add();
  }
  scans_.release(idx);
  const std::int64_t dt = rt::monotonic_ns() - t0;
  counters_.scans.add();
  counters_.busy_ns.add(static_cast<std::uint64_t>(dt));
  if (static_cast<std::uint64_t>(dt) > counters_.max_scan_ns.get()) counters_.max_scan_ns.set(static_cast<std::uint64_t>(dt));
  return true;
}

}  // namespace galibr::firmware
