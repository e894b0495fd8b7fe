#include "core/gpinit/keyframe_chords.hpp"

#include <algorithm>

namespace galibr::gpinit {

std::vector<KeyframeChord> keyframe_chords(const std::vector<ChordKeyframe>& kfs, double chord_s) {
  std::vector<KeyframeChord> out;
  const int n = static_cast<int>(kfs.size());
  const auto chord_ns = static_cast<std::int64_t>(std::max(chord_s, 0.0) * 1e9);
  for (int k = 0; k + 1 < n; ++k) {
    int j = k + 1;
    const bool usable = kfs[j].segment == kfs[k].segment && kfs[j].step_ok;
    if (!usable) continue;
    while (kfs[j].stamp_ns - kfs[k].stamp_ns < chord_ns && j + 1 < n && kfs[j + 1].segment == kfs[k].segment &&
           kfs[j + 1].step_ok)
      ++j;
    const bool run_start = k == 0 || kfs[k].segment != kfs[k - 1].segment || !kfs[k].step_ok;
    const bool short_chord = kfs[j].stamp_ns - kfs[k].stamp_ns < chord_ns;
    if (short_chord && !run_start) continue;
    out.push_back(KeyframeChord{k, j, short_chord});
  }
  return out;
}

}  // namespace galibr::gpinit
