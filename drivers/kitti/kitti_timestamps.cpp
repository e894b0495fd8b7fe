#include "drivers/kitti/kitti_timestamps.hpp"

#include "drivers/io/text_file.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace galibr::drivers {
namespace {

// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's algorithm).
std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

}  // namespace

bool parse_kitti_datetime(const std::string& text, std::int64_t* ns) {
  const std::string s = trim(text);
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, sec = 0, used = 0;
  if (std::sscanf(s.c_str(), "%4d-%2d-%2d %2d:%2d:%2d%n", &y, &mo, &d, &h, &mi, &sec, &used) != 6)
    return false;
  if (mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || sec > 60 || h < 0 || mi < 0 ||
      sec < 0)
    return false;
  std::int64_t frac_ns = 0;
  std::size_t pos = static_cast<std::size_t>(used);
  if (pos < s.size()) {
    if (s[pos] != '.') return false;
    ++pos;
    int digits = 0;
    for (; pos < s.size(); ++pos, ++digits) {
      if (s[pos] < '0' || s[pos] > '9' || digits >= 9) return false;
      frac_ns = frac_ns * 10 + (s[pos] - '0');
    }
    if (digits == 0) return false;
    for (; digits < 9; ++digits) frac_ns *= 10;
  }
  const std::int64_t days =
      days_from_civil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d));
  *ns = ((days * 86400 + h * 3600 + mi * 60 + sec) * 1000000000LL) + frac_ns;
  return true;
}

std::vector<std::int64_t> read_kitti_raw_timestamps(const std::filesystem::path& path) {
  std::vector<std::int64_t> out;
  for_each_text_line(path, [&](const std::string& t, int number) {
    std::int64_t ns = 0;
    if (!parse_kitti_datetime(t, &ns))
      throw InputError(path.string(), "line " + std::to_string(number) +
                                          ": expected 'YYYY-MM-DD HH:MM:SS.nnnnnnnnn', got '" + t + "'");
    out.push_back(ns);
  });
  return out;
}

std::vector<std::int64_t> read_kitti_odometry_times(const std::filesystem::path& path) {
  std::vector<std::int64_t> out;
  for_each_text_line(path, [&](const std::string& t, int number) {
    char* end = nullptr;
    const double s = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0' || !std::isfinite(s))
      throw InputError(path.string(), "line " + std::to_string(number) +
                                          ": expected a time in seconds, got '" + t + "'");
    out.push_back(static_cast<std::int64_t>(std::llround(s * 1e9)));
  });
  return out;
}

}  // namespace galibr::drivers
