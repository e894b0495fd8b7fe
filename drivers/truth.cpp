#include "drivers/truth.hpp"

#include "drivers/io/text_file.hpp"
#include "drivers/io/yaml_matrix.hpp"
#include "drivers/kitti/kitti_calib.hpp"
#include "drivers/kitti/kitti_extrinsic.hpp"
#include "drivers/kitti/kitti_sequence.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace galibr::drivers {
namespace fs = std::filesystem;
namespace {

// Ground truth CSV: a header line naming the columns (at least scan,height_m,nx,ny,nz; the simulator
// adds stamp_ns and roll/pitch), read by name so extra columns are allowed. Without a header the
// first five columns are taken as scan,height_m,nx,ny,nz.
std::vector<GroundTruthSample> read_ground_csv(const fs::path& path) {
  std::istringstream lines(read_text_file(path));
  std::vector<GroundTruthSample> out;
  std::string line;
  int number = 0;
  const std::vector<std::string> required = {"scan", "height_m", "nx", "ny", "nz"};
  std::vector<int> column = {0, 1, 2, 3, 4};
  std::size_t min_fields = 5;
  auto split = [](const std::string& text) {
    std::vector<std::string> parts;
    std::istringstream fields(text);
    std::string f;
    while (std::getline(fields, f, ',')) {
      const auto b = f.find_first_not_of(" \t\r");
      const auto e = f.find_last_not_of(" \t\r");
      parts.push_back(b == std::string::npos ? std::string() : f.substr(b, e - b + 1));
    }
    return parts;
  };
  while (std::getline(lines, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> parts = split(line);
    if (number == 1 && line.find("scan") != std::string::npos) {  // header: map names to columns
      min_fields = 0;
      for (std::size_t k = 0; k < required.size(); ++k) {
        const auto it = std::find(parts.begin(), parts.end(), required[k]);
        if (it == parts.end())
          throw InputError(path.string(), "header lacks column '" + required[k] + "' (need scan,height_m,nx,ny,nz)");
        column[k] = static_cast<int>(it - parts.begin());
        min_fields = std::max(min_fields, static_cast<std::size_t>(column[k]) + 1);
      }
      continue;
    }
    if (parts.size() < min_fields)
      throw InputError(path.string(), "line " + std::to_string(number) + ": expected at least " +
                                          std::to_string(min_fields) + " fields (scan,height_m,nx,ny,nz)");
    double v[5];
    for (int k = 0; k < 5; ++k) {
      const std::string& f = parts[static_cast<std::size_t>(column[k])];
      char* end = nullptr;
      const double x = std::strtod(f.c_str(), &end);
      if (f.empty() || end == f.c_str() || *end != '\0' || !std::isfinite(x))
        throw InputError(path.string(), "line " + std::to_string(number) + ": field '" + required[k] +
                                            "' is not a number: '" + f + "'");
      v[k] = x;
    }
    GroundTruthSample s;
    s.scan = static_cast<int>(v[0]);
    s.height_m = v[1];
    s.normal_lidar = Vec3(v[2], v[3], v[4]);
    out.push_back(s);
  }
  return out;
}

Truth load_sim_truth(const fs::path& file) {
  const std::string where = file.string();
  const YAML::Node root =
      load_yaml_mapping(read_text_file(file), where, "expected a truth mapping with T_camera_lidar");
  Truth t;
  t.source = where;
  t.T_camera_lidar = yaml_to_isometry(root["T_camera_lidar"], "T_camera_lidar", where);
  try {
    if (root["preset"]) t.preset = root["preset"].as<std::string>();
    if (root["seed"]) t.seed = root["seed"].as<std::int64_t>();
  } catch (const YAML::Exception&) {
    throw InputError(where, "'preset' must be text and 'seed' an integer");
  }
  const auto side_file = [&](const char* key) -> fs::path {
    const YAML::Node n = root[key];
    if (!n || n.IsNull()) return {};
    std::string name;
    try {
      name = n.as<std::string>();
    } catch (const YAML::Exception&) {
      throw InputError(where, std::string("'") + key + "' must be a file name");
    }
    const fs::path p = fs::path(name).is_absolute() ? fs::path(name) : file.parent_path() / name;
    if (!fs::exists(p)) throw InputError(where, std::string("'") + key + "' names a missing file " + p.string());
    return p;
  };
  if (const auto p = side_file("lidar_poses"); !p.empty()) t.lidar_poses = read_kitti_poses(p);
  if (const auto p = side_file("camera_poses"); !p.empty()) t.camera_poses = read_kitti_poses(p);
  if (const auto p = side_file("ground"); !p.empty()) t.ground = read_ground_csv(p);
  if (const auto p = side_file("lidar_poses_mid"); !p.empty()) t.lidar_poses_mid = read_kitti_poses(p);
  if (const auto p = side_file("ground_mid"); !p.empty()) t.ground_mid = read_ground_csv(p);
  return t;
}

int auto_camera(const fs::path& dir, int requested, bool raw) {
  if (requested >= 0) return requested;
  if (raw) {
    if (const auto drive = find_kitti_raw_drive(dir)) {
      if (fs::is_directory(*drive / "image_02")) return 2;
      if (fs::is_directory(*drive / "image_00")) return 0;
    }
    return 2;
  }
  if (fs::is_directory(dir / "image_2") || !fs::is_directory(dir / "image_0")) return 2;
  return 0;
}

}  // namespace

std::vector<Isometry3> read_kitti_poses(const fs::path& path) {
  std::istringstream lines(read_text_file(path));
  std::vector<Isometry3> out;
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream values(line);
    double v[12];
    int n = 0;
    std::string tok;
    while (values >> tok) {
      char* end = nullptr;
      const double x = std::strtod(tok.c_str(), &end);
      if (n >= 12 || end == tok.c_str() || *end != '\0' || !std::isfinite(x)) { n = -1; break; }
      v[n++] = x;
    }
    if (n != 12)
      throw InputError(path.string(), "line " + std::to_string(number) + ": expected 12 numbers (3x4 row-major pose)");
    Isometry3 T = Isometry3::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) T.matrix()(r, c) = v[4 * r + c];
      T.matrix()(r, 3) = v[4 * r + 3];
    }
    const Mat3 R = T.linear();
    if ((R * R.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-4)
      throw InputError(path.string(), "line " + std::to_string(number) + ": rotation part is not a rotation");
    out.push_back(T);
  }
  return out;
}

std::string format_kitti_poses(const std::vector<Isometry3>& poses) {
  std::ostringstream o;
  o << std::setprecision(9);
  for (const auto& T : poses) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) o << (r || c ? " " : "") << T.matrix()(r, c);
    o << "\n";
  }
  return o.str();
}

Truth load_truth(const fs::path& path, const TruthOptions& options) {
  if (!fs::exists(path)) throw InputError(path.string(), "truth not found");
  if (fs::is_regular_file(path)) {
    const std::string name = path.filename().string();
    if (name == "calib.txt") {
      const int cam = auto_camera(path.parent_path(), options.camera, false);
      Truth t;
      t.T_camera_lidar = kitti_odometry_T_camera_lidar(KittiCalibFile::load(path), cam);
      t.source = path.string() + " (Tr, P" + std::to_string(cam) + ")";
      return t;
    }
    if (name == "calib_velo_to_cam.txt" || name == "calib_cam_to_cam.txt")
      return load_truth(path.parent_path(), options);
    return load_sim_truth(path);
  }
  if (fs::is_regular_file(path / "truth.yaml")) return load_sim_truth(path / "truth.yaml");
  if (fs::is_regular_file(path / "calib.txt")) {
    const KittiCalibFile calib = KittiCalibFile::load(path / "calib.txt");
    if (!calib.has("Tr") && fs::is_regular_file(path.parent_path() / "truth.yaml"))
      return load_sim_truth(path.parent_path() / "truth.yaml");  // simulator output: OUT/kitti + OUT/truth.yaml
    if (!calib.has("Tr"))
      throw InputError((path / "calib.txt").string(),
                       "has no 'Tr' (LiDAR->camera ground truth); pass the simulator's truth.yaml instead");
    const int cam = auto_camera(path, options.camera, false);
    Truth t;
    t.T_camera_lidar = kitti_odometry_T_camera_lidar(calib, cam);
    t.source = (path / "calib.txt").string() + " (Tr, P" + std::to_string(cam) + ")";
    return t;
  }
  // KITTI raw: the calibration is in the folder, a parent (drive folder given), or a child
  // (dataset root given: the drive's parent holds it).
  fs::path calib_dir = find_kitti_raw_calib_dir(path);
  if (calib_dir.empty())
    if (const auto drive = find_kitti_raw_drive(path)) calib_dir = find_kitti_raw_calib_dir(*drive);
  if (calib_dir.empty())
    throw InputError(path.string(), "no ground truth found: expected truth.yaml, calib.txt with Tr, or "
                                    "calib_cam_to_cam.txt + calib_velo_to_cam.txt (KITTI raw)");
  const int cam = auto_camera(path, options.camera, true);
  Truth t;
  t.T_camera_lidar = kitti_raw_T_camera_lidar(KittiCalibFile::load(calib_dir / "calib_cam_to_cam.txt"),
                                              KittiCalibFile::load(calib_dir / "calib_velo_to_cam.txt"), cam);
  t.source = (calib_dir / "calib_velo_to_cam.txt").string() + " + calib_cam_to_cam.txt (R_rect_00, P_rect_0" +
             std::to_string(cam) + ")";
  return t;
}

void save_truth(const fs::path& path, const Truth& truth) {
  std::ostringstream o;
  o << "# Galibr simulator ground truth (drivers/truth.hpp)\n";
  o << isometry_to_yaml("T_camera_lidar", truth.T_camera_lidar);
  if (!truth.preset.empty()) o << "preset: " << truth.preset << "\n";
  if (truth.seed >= 0) o << "seed: " << truth.seed << "\n";
  const fs::path dir = path.parent_path();
  if (!truth.lidar_poses.empty()) {
    write_file_atomic(dir / "lidar_poses.txt", format_kitti_poses(truth.lidar_poses));
    o << "lidar_poses: lidar_poses.txt\n";
  }
  if (!truth.camera_poses.empty()) {
    write_file_atomic(dir / "camera_poses.txt", format_kitti_poses(truth.camera_poses));
    o << "camera_poses: camera_poses.txt\n";
  }
  if (!truth.ground.empty()) {
    std::ostringstream g;
    g << std::setprecision(9) << "scan,height_m,nx,ny,nz\n";
    for (const auto& s : truth.ground)
      g << s.scan << "," << s.height_m << "," << s.normal_lidar.x() << "," << s.normal_lidar.y() << ","
        << s.normal_lidar.z() << "\n";
    write_file_atomic(dir / "ground.csv", g.str());
    o << "ground: ground.csv\n";
  }
  write_file_atomic(path, o.str());
}

}  // namespace galibr::drivers
