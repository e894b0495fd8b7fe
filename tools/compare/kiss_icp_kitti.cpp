// Side-by-side reference for the LiDAR odometry benchmark (issue 3): runs KISS-ICP's C++ pipeline,
// built from its public source outside this project, on KITTI velodyne .bin files with the settings
// of ../shared/data's reference trajectory (one thread, deskew off, voxel = max_range / 100, the
// rest its defaults). Prints the median CPU time per scan and writes the poses (KITTI format), so
// the build can be checked against reference_poses_kiss_icp.txt.
//   kiss_icp_kitti VELODYNE_DIR SCANS POSES_OUT [RUNS]
#include <kiss_icp/pipeline/KissICP.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

namespace {

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::vector<Eigen::Vector3d> read_bin(const std::string& path) {
  std::vector<Eigen::Vector3d> points;
  std::ifstream in(path, std::ios::binary);
  float v[4];
  while (in.read(reinterpret_cast<char*>(v), sizeof v)) points.emplace_back(v[0], v[1], v[2]);
  return points;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: kiss_icp_kitti VELODYNE_DIR SCANS POSES_OUT [RUNS]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const int scans_wanted = std::atoi(argv[2]);
  const int runs = argc > 4 ? std::max(1, std::atoi(argv[4])) : 1;
  std::vector<std::vector<Eigen::Vector3d>> scans;
  for (int i = 0; i < scans_wanted; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/%010d.bin", i);
    scans.push_back(read_bin(dir + name));
    if (scans.back().empty()) {
      std::fprintf(stderr, "kiss_icp_kitti: %s%s: no points (expected float32 x y z r records)\n", dir.c_str(), name);
      return 1;
    }
  }
  std::vector<double> ms;
  std::vector<Eigen::Matrix4d> poses;
  for (int r = 0; r < runs; ++r) {
    kiss_icp::pipeline::KISSConfig config;
    config.deskew = false;
    config.max_num_threads = 1;
    config.voxel_size = config.max_range / 100.0;
    kiss_icp::pipeline::KissICP odometry(config);
    poses.clear();
    for (const auto& scan : scans) {
      const double t0 = thread_cpu_s();
      odometry.RegisterFrame(scan, {});
      ms.push_back(1e3 * (thread_cpu_s() - t0));
      poses.push_back(odometry.pose().matrix());
    }
  }
  std::ofstream out(argv[3]);
  char line[512];
  for (const auto& T : poses) {
    std::snprintf(line, sizeof line, "%.12g %.12g %.12g %.12g %.12g %.12g %.12g %.12g %.12g %.12g %.12g %.12g\n", T(0, 0),
                  T(0, 1), T(0, 2), T(0, 3), T(1, 0), T(1, 1), T(1, 2), T(1, 3), T(2, 0), T(2, 1), T(2, 2), T(2, 3));
    out << line;
  }
  double sum = 0;
  for (const double v : ms) sum += v;
  std::sort(ms.begin(), ms.end());
  std::printf("kiss-icp: %zu scans x %d runs, CPU per scan mean %.2f ms, median %.2f ms (p10 %.2f, p90 %.2f)\n",
              scans.size(), runs, sum / static_cast<double>(ms.size()), ms[ms.size() / 2], ms[ms.size() / 10],
              ms[ms.size() * 9 / 10]);
  return 0;
}
