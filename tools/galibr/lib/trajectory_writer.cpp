#include "tools/galibr/lib/trajectory_writer.hpp"

#include <cstdio>
#include <stdexcept>

namespace galibr::tools {

namespace {

struct File {
  std::FILE* f = nullptr;
  explicit File(const std::string& path) : f(std::fopen(path.c_str(), "w")) {
    if (!f) throw std::runtime_error("cannot write " + path);
  }
  ~File() {
    if (f) std::fclose(f);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
};

void put_pose(std::FILE* f, const Isometry3& T, const char* end) {
  const auto M = T.matrix();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) std::fprintf(f, "%.9g%s", M(r, c), r == 2 && c == 3 ? end : " ");
}

}  // namespace

void write_camera_trajectory(const std::vector<CameraTrajectoryPose>& trajectory, const std::string& path) {
  File poses(path), stamps(path + ".stamps.txt"), sides(path + ".sides.txt");
  for (const auto& p : trajectory) {
    put_pose(poses.f, p.T_world_camera, "\n");
    std::fprintf(stamps.f, "%u %lld %d %d\n", p.frame_index, static_cast<long long>(p.stamp_ns), p.segment,
                 p.scaled ? 1 : 0);
    std::fprintf(sides.f, "%u %d %.9g ", p.frame_index, p.segment, p.scale);
    put_pose(sides.f, p.T_segment_camera, " ");
    put_pose(sides.f, p.T_world_lidar, "\n");
  }
  for (std::FILE* f : {poses.f, stamps.f, sides.f})
    if (std::ferror(f)) throw std::runtime_error("write error on " + path);
}

}  // namespace galibr::tools
