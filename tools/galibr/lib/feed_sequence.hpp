#pragma once
// Feeds a recorded sequence to a Calibrator in time order (a scan before a frame at the same
// stamp), stepping after every input, as `galibr vo` and `galibr gpdiag` do. Stops at the first scan
// after the last frame used. `galibr calibrate` has its own loop (timings, progress, --online).
#include "core/pipeline/calibrator.hpp"
#include "drivers/dataset.hpp"

#include <cstddef>

namespace galibr::tools {

// max_frames 0 = all frames.
void feed_sequence(drivers::Sequence& seq, Calibrator& cal, std::size_t max_frames = 0);

}  // namespace galibr::tools
