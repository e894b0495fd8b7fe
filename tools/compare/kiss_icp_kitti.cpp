// Side-by-side reference for the LiDAR odometry benchmark (issue 3): runs KISS-ICP's C++ pipeline,
// built from its public source outside this project, on KITTI velodyne .bin files with the settings
// of ../shared/data's reference trajectory (one thread, deskew off, voxel = max_range / 100, the
// rest its defaults). Prints the median CPU time per scan and writes the poses (KITTI format), so
// the build can be checked against reference_poses_kiss_icp.txt.
//   kiss_icp_kitti VELODYNE_DIR SCANS POSES_OUT [RUNS [DESKEW [MAX_RANGE]]]
// DESKEW 1 turns on KISS-ICP's constant-velocity deskew with per-point times from the azimuth (the
// sweep starts straight back and turns clockwise seen from above: time = 0.5 - atan2(y, x) / 2 pi of a
// sweep, as drivers/kitti does); its poses then refer to the sweep end. MAX_RANGE (m, default 100)
// also sets the voxel (max_range / 100), as KISS-ICP's own defaults do. Used on simulated KITTI
// layouts (tools/eval_kiss_icp_sim.sh) to tell our odometry's defects from the data's difficulty.
#include <kiss_icp/pipeline/KissICP.hpp>

#include <algorithm>
#include <cmath>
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

std::vector<double> azimuth_times(const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> t;
  t.reserve(points.size());
  for (const auto& p : points) t.push_back(0.5 - std::atan2(p.y(), p.x()) / (2.0 * M_PI));
  return t;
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
  const bool deskew = argc > 5 && std::atoi(argv[5]) != 0;
  const double max_range = argc > 6 ? std::atof(argv[6]) : 100.0;
  if (!(max_range > 0)) {
    std::fprintf(stderr, "kiss_icp_kitti: MAX_RANGE must be > 0 m (got %s)\n", argv[6]);
    return 2;
  }
  std::vector<std::vector<Eigen::Vector3d>> scans;
  std::vector<std::vector<double>> times;
  for (int i = 0; i < scans_wanted; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/%010d.bin", i);  // KITTI raw; KITTI odometry (and galibr sim): %06d
    if (!std::ifstream(dir + name)) std::snprintf(name, sizeof name, "/%06d.bin", i);
    scans.push_back(read_bin(dir + name));
    if (scans.back().empty()) {
      std::fprintf(stderr, "kiss_icp_kitti: %s%s: no points (expected float32 x y z r records)\n", dir.c_str(), name);
      return 1;
    }
    times.push_back(deskew ? azimuth_times(scans.back()) : std::vector<double>{});
  }
  std::vector<double> ms;
  std::vector<Eigen::Matrix4d> poses;
  for (int r = 0; r < runs; ++r) {
    kiss_icp::pipeline::KISSConfig config;
    config.deskew = deskew;
    config.max_num_threads = 1;
    config.max_range = max_range;
    config.voxel_size = config.max_range / 100.0;
    kiss_icp::pipeline::KissICP odometry(config);
    poses.clear();
    for (std::size_t i = 0; i < scans.size(); ++i) {
      const double t0 = thread_cpu_s();
      odometry.RegisterFrame(scans[i], times[i]);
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
