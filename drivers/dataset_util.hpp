#pragma once
// Small helpers shared by the sequence readers (drivers/kitti, drivers/recording).
#include "drivers/dataset.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace galibr::drivers {

// Median difference of consecutive stamps in seconds; `fallback` when fewer than 2 stamps.
double median_period_s(const std::vector<std::int64_t>& stamps_ns, double fallback);
// InputError(where) when stamps are not strictly increasing.
void check_monotonic(const std::vector<std::int64_t>& stamps_ns, const std::string& where);
std::string format_rate(double hz);
// Prints info.warnings on stderr ("galibr: warning: ...") unless options.quiet.
void emit_warnings(const SequenceInfo& info, const OpenOptions& options);

}  // namespace galibr::drivers
