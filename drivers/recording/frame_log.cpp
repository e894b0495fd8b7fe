#include "drivers/recording/frame_log.hpp"

#include "drivers/dataset_util.hpp"
#include "drivers/io/text_file.hpp"
#include "drivers/kitti/kitti_sequence.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace galibr::drivers {

std::vector<std::int64_t> read_ns_stamps(const std::filesystem::path& path) {
  std::vector<std::int64_t> out;
  for_each_text_line(path, [&](const std::string& t, int number) {
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (end == t.c_str() || *end != '\0' || errno == ERANGE)
      throw InputError(path.string(), "line " + std::to_string(number) +
                                          ": expected one integer nanosecond stamp, got '" + t + "'");
    out.push_back(v);
  });
  return out;
}

FrameLog read_frame_log(const std::filesystem::path& frames_dir) {
  if (!std::filesystem::is_directory(frames_dir))
    throw InputError(frames_dir.string(), "frames folder not found");
  FrameLog log;
  log.images = list_files(frames_dir, {".png", ".jpg", ".jpeg"});
  if (log.images.empty()) throw InputError(frames_dir.string(), "no .png/.jpg frames found");
  const auto ts = frames_dir / "timestamps.txt";
  log.stamps_ns = read_ns_stamps(ts);
  if (log.stamps_ns.size() != log.images.size())
    throw InputError(ts.string(), "has " + std::to_string(log.stamps_ns.size()) + " stamps but " +
                                      frames_dir.string() + " holds " + std::to_string(log.images.size()) +
                                      " images (counts must be equal)");
  check_monotonic(log.stamps_ns, ts.string());
  return log;
}

std::string frame_file_name(std::size_t index, const std::string& ext) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu.", index);
  return buf + ext;
}

std::string format_ns_stamps(const std::vector<std::int64_t>& stamps_ns) {
  std::string out;
  for (const auto t : stamps_ns) out += std::to_string(t) + "\n";
  return out;
}

}  // namespace galibr::drivers
