#include "core/gpinit/metric_scale.hpp"

#include <algorithm>

namespace galibr::gpinit {

std::map<int, double> segment_scales(const std::vector<ScaleKeyframe>& kfs, const MetricScaleConfig& cfg) {
  std::vector<ChordKeyframe> keys(kfs.size());
  for (std::size_t i = 0; i < kfs.size(); ++i) keys[i] = kfs[i].key;
  std::map<int, std::vector<double>> ratios;
  std::map<int, int> covered;        // keyframe steps covered by the segment's chords
  std::vector<bool> step_used(kfs.size(), false);  // step i = from keyframe i - 1 to i
  for (const KeyframeChord& c : keyframe_chords(keys, cfg.chord_s)) {
    const double sl = (kfs[c.last].p_lidar - kfs[c.first].p_lidar).norm();
    const double sc = (kfs[c.last].p_camera - kfs[c.first].p_camera).norm();
    if (sc <= 1e-9 || sl < cfg.min_chord_m) continue;
    const int seg = kfs[c.first].key.segment;
    ratios[seg].push_back(sl / sc);
    for (int i = c.first + 1; i <= c.last; ++i)
      if (!step_used[i]) {
        step_used[i] = true;
        ++covered[seg];
      }
  }
  std::map<int, double> scale;
  for (auto& [seg, v] : ratios) {
    if (covered[seg] < cfg.min_steps) continue;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    scale[seg] = v[v.size() / 2];
  }
  return scale;
}

}  // namespace galibr::gpinit
