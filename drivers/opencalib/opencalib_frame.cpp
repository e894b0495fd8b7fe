#include "drivers/opencalib/opencalib_frame.hpp"

#include "drivers/io/image_file.hpp"
#include "drivers/io/input_error.hpp"
#include "drivers/io/text_file.hpp"

#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <sstream>
#include <vector>

namespace galibr::drivers {

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> files_matching(const fs::path& dir, const std::vector<std::string>& tails) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    for (const auto& t : tails)
      if (name.ends_with(t)) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

fs::path exactly_one(const fs::path& dir, const std::vector<fs::path>& found, const std::string& what) {
  if (found.size() == 1) return found[0];
  if (found.empty()) throw InputError(dir.string(), "no " + what + " found");
  std::string names;
  for (const auto& f : found) names += " " + f.filename().string();
  throw InputError(dir.string(), "more than one " + what + ":" + names);
}

void set_intrinsics(const std::string& where, const std::vector<double>& K, const std::vector<double>& D,
                    CameraIntrinsics* out) {
  if (K.size() != 9) throw InputError(where, "camera matrix K has " + std::to_string(K.size()) + " values, expected 9");
  if (!(K[0] > 0 && K[4] > 0) || K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1)
    throw InputError(where, "camera matrix K is not [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  if (D.size() != 4 && D.size() != 5 && !D.empty())
    throw InputError(where, "distortion has " + std::to_string(D.size()) + " values, expected k1 k2 p1 p2 [k3]");
  out->fx = K[0];
  out->fy = K[4];
  out->cx = K[2];
  out->cy = K[5];
  out->distortion_model = "plumb_bob";
  out->distortion = D;
}

Isometry3 isometry_from_rows(const std::string& where, const std::vector<double>& m) {
  if (m.size() != 12 && m.size() != 16)
    throw InputError(where, "extrinsic has " + std::to_string(m.size()) + " values, expected 3x4 or 4x4");
  Mat3 R;
  Vec3 t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = m[static_cast<std::size_t>(r * 4 + c)];
    t(r) = m[static_cast<std::size_t>(r * 4 + 3)];
  }
  if (!R.allFinite() || !t.allFinite()) throw InputError(where, "extrinsic has non-finite values");
  if ((R * R.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0)
    throw InputError(where, "extrinsic rotation is not orthonormal with determinant +1 (|R R^T - I| > 1e-3)");
  // Re-orthonormalise (the files keep 6 digits).
  Eigen::JacobiSVD<Mat3> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Isometry3 T = Isometry3::Identity();
  T.linear() = svd.matrixU() * svd.matrixV().transpose();
  T.translation() = t;
  return T;
}

// The "data" of an OpenCV-style {rows, cols, data} matrix in the OpenCalib JSON, flattened row-major.
std::vector<double> json_matrix(const std::string& where, const nlohmann::json& j, const std::string& key) {
  if (!j.contains(key)) throw InputError(where, "missing '" + key + "'");
  const auto& m = j.at(key);
  if (!m.contains("data") || !m.at("data").is_array()) throw InputError(where, "'" + key + "' has no data array");
  std::vector<double> out;
  for (const auto& row : m.at("data")) {
    if (row.is_array()) {
      for (const auto& v : row) {
        if (!v.is_number()) throw InputError(where, "'" + key + "' holds a value that is not a number");
        out.push_back(v.get<double>());
      }
    } else if (row.is_number()) {
      out.push_back(row.get<double>());
    } else {
      throw InputError(where, "'" + key + "' holds a value that is not a number");
    }
  }
  return out;
}

// The single top-level object's "param" (OpenCalib wraps each file in {"<name>": {..., "param": {...}}}).
const nlohmann::json& json_param(const std::string& where, const nlohmann::json& j) {
  if (!j.is_object() || j.size() != 1) throw InputError(where, "expected one top-level object");
  const auto& inner = j.begin().value();
  if (!inner.contains("param")) throw InputError(where, "missing 'param'");
  return inner.at("param");
}

nlohmann::json parse_json(const fs::path& path) {
  try {
    return nlohmann::json::parse(read_text_file(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string(), std::string("not valid JSON: ") + e.what());
  }
}

void read_json_layout(const fs::path& dir, OpenCalibFrame* f) {
  const fs::path intr = exactly_one(dir, files_matching(dir, {"-intrinsic.json"}), "*-intrinsic.json");
  const fs::path extr = exactly_one(dir, files_matching(dir, {"-extrinsic.json"}), "*-extrinsic.json");
  const auto ij = parse_json(intr);
  const auto& ip = json_param(intr.string(), ij);
  set_intrinsics(intr.string(), json_matrix(intr.string(), ip, "cam_K"),
                 ip.contains("cam_dist") ? json_matrix(intr.string(), ip, "cam_dist") : std::vector<double>{}, &f->intrinsics);
  if (!ip.contains("img_dist_w") || !ip.contains("img_dist_h") || !ip.at("img_dist_w").is_number_integer() ||
      !ip.at("img_dist_h").is_number_integer())
    throw InputError(intr.string(), "missing integer img_dist_w / img_dist_h (the image size the intrinsics are for)");
  f->intrinsics.width = ip.at("img_dist_w").get<int>();
  f->intrinsics.height = ip.at("img_dist_h").get<int>();
  const auto ej = parse_json(extr);
  f->T_camera_lidar_reference = isometry_from_rows(extr.string(), json_matrix(extr.string(), json_param(extr.string(), ej), "sensor_calib"));
  std::vector<fs::path> images;
  for (const auto& p : files_matching(dir, {".png", ".jpg", ".jpeg"}))
    if (p.stem() != "mask") images.push_back(p);
  f->image_path = exactly_one(dir, images, "image (*.png / *.jpg other than mask.*)");
  f->cloud_path = exactly_one(dir, files_matching(dir, {".pcd"}), "*.pcd cloud");
}

std::vector<double> numbers_after(const std::string& where, const std::string& line, std::size_t from) {
  std::istringstream in(line.substr(from));
  std::vector<double> out;
  for (std::string w; in >> w;) {
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0') throw InputError(where, "value '" + w + "' is not a number");
    out.push_back(v);
  }
  return out;
}

void read_txt_layout(const fs::path& dir, OpenCalibFrame* f) {
  const fs::path txt = dir / "calib.txt";
  std::vector<double> K, D, T;
  bool have_k = false, have_t = false;
  for_each_text_line(txt, [&](const std::string& line, int number) {
    const std::string where = txt.string() + " line " + std::to_string(number);
    const auto colon = line.find(':');
    if (colon == std::string::npos) throw InputError(where, "expected 'K:', 'D:' or 'T:' followed by numbers");
    const std::string key = line.substr(0, colon);
    const auto values = numbers_after(where, line, colon + 1);
    if (key == "K") K = values, have_k = true;
    else if (key == "D") D = values;
    else if (key == "T") T = values, have_t = true;
    else throw InputError(where, "unknown key '" + key + "' (expected K, D or T)");
  });
  if (!have_k) throw InputError(txt.string(), "no 'K:' line (camera matrix, 9 values)");
  if (!have_t) throw InputError(txt.string(), "no 'T:' line (LiDAR -> camera, 12 values)");
  set_intrinsics(txt.string(), K, D, &f->intrinsics);
  f->T_camera_lidar_reference = isometry_from_rows(txt.string(), T);
  f->image_path = exactly_one(dir, files_matching(dir, {"calib.jpg", "calib.png"}), "calib.jpg / calib.png");
  f->cloud_path = dir / "calib.pcd";
  if (!fs::exists(f->cloud_path)) throw InputError(f->cloud_path.string(), "missing (the frame's LiDAR cloud)");
}

}  // namespace

OpenCalibFrame read_opencalib_frame(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir.string(), "not a directory");
  OpenCalibFrame f;
  if (fs::exists(dir / "calib.txt")) {
    f.layout = "calib.txt";
    read_txt_layout(dir, &f);
  } else {
    f.layout = "json";
    read_json_layout(dir, &f);
  }
  f.image = read_image_file(f.image_path);
  if (f.intrinsics.width == 0) {  // calib.txt carries no size: the image's
    f.intrinsics.width = f.image.cols;
    f.intrinsics.height = f.image.rows;
  } else if (f.intrinsics.width != f.image.cols || f.intrinsics.height != f.image.rows) {
    throw InputError(f.image_path.string(), "image is " + std::to_string(f.image.cols) + "x" + std::to_string(f.image.rows) +
                                                " but the intrinsics are for " + std::to_string(f.intrinsics.width) + "x" +
                                                std::to_string(f.intrinsics.height));
  }
  f.cloud = read_pcd(f.cloud_path);
  if (f.cloud.points.empty()) throw InputError(f.cloud_path.string(), "holds no finite points");
  return f;
}

}  // namespace galibr::drivers
