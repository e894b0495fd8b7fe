#include "drivers/dataset_util.hpp"

#include "drivers/io/input_error.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>

namespace galibr::drivers {

double median_period_s(const std::vector<std::int64_t>& stamps_ns, double fallback) {
  if (stamps_ns.size() < 2) return fallback;
  std::vector<std::int64_t> d;
  d.reserve(stamps_ns.size() - 1);
  for (std::size_t i = 1; i < stamps_ns.size(); ++i) d.push_back(stamps_ns[i] - stamps_ns[i - 1]);
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  const double p = static_cast<double>(d[d.size() / 2]) * 1e-9;
  return p > 0 ? p : fallback;
}

void check_monotonic(const std::vector<std::int64_t>& stamps_ns, const std::string& where) {
  for (std::size_t i = 1; i < stamps_ns.size(); ++i)
    if (stamps_ns[i] <= stamps_ns[i - 1])
      throw InputError(where, "timestamps not strictly increasing at index " + std::to_string(i));
}

std::string format_rate(double hz) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", hz);
  return buf;
}

void emit_warnings(const SequenceInfo& info, const OpenOptions& options) {
  if (options.quiet) return;
  for (const auto& w : info.warnings) std::cerr << "galibr: warning: " << w << "\n";
}

}  // namespace galibr::drivers
