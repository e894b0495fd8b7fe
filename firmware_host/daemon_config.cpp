#include "firmware_host/daemon_config.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <sstream>

namespace galibr::firmware {
namespace {

class Reader {
 public:
  explicit Reader(std::string where) : where_(std::move(where)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ConfigError(where_ + ": " + key + ": " + what);
  }

  YAML::Node map(const YAML::Node& parent, const std::string& key, const std::string& path, bool required) const {
    const YAML::Node n = parent[key];
    if (!n) {
      if (required) fail(path, "missing (expected a mapping)");
      return n;
    }
    if (!n.IsMap()) fail(path, "expected a mapping");
    return n;
  }

  template <typename T>
  void get(const YAML::Node& parent, const std::string& key, const std::string& path, T* out,
           const char* expected) const {
    const YAML::Node n = parent[key];
    if (!n) return;  // keep default
    if (!n.IsScalar()) fail(path, std::string("expected ") + expected);
    try {
      *out = n.as<T>();
    } catch (const YAML::Exception&) {
      fail(path, std::string("expected ") + expected + ", got '" + n.Scalar() + "'");
    }
  }

  int get_int(const YAML::Node& parent, const std::string& key, const std::string& path, int def, int lo,
              int hi) const {
    int v = def;
    get(parent, key, path, &v, "an integer");
    if (v < lo || v > hi)
      fail(path, "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
                     std::to_string(v));
    return v;
  }

  double get_double(const YAML::Node& parent, const std::string& key, const std::string& path, double def,
                    double lo, double hi) const {
    double v = def;
    get(parent, key, path, &v, "a number");
    if (!(v >= lo && v <= hi)) {
      std::ostringstream os;
      os << "expected a number in " << lo << ".." << hi << ", got " << v;
      fail(path, os.str());
    }
    return v;
  }

  ThreadSettings thread(const YAML::Node& threads, const std::string& name, ThreadSettings def) const {
    const std::string path = "daemon.threads." + name;
    const YAML::Node n = map(threads, name, path, false);
    if (!n) return def;
    std::string policy = def.policy == rt::SchedPolicy::kFifo ? "fifo" : "other";
    get(n, "policy", path + ".policy", &policy, "fifo or other");
    if (policy == "fifo") def.policy = rt::SchedPolicy::kFifo;
    else if (policy == "other") def.policy = rt::SchedPolicy::kOther;
    else fail(path + ".policy", "expected fifo or other, got '" + policy + "'");
    if (def.policy == rt::SchedPolicy::kFifo)
      def.priority = get_int(n, "priority", path + ".priority", def.priority == 0 ? 50 : def.priority, 1, 99);
    def.nice = get_int(n, "nice", path + ".nice", def.nice, -20, 19);
    def.cpu = get_int(n, "cpu", path + ".cpu", def.cpu, -1, 1023);
    return def;
  }

 private:
  std::string where_;
};

}  // namespace

DaemonConfig parse_daemon_config(const std::string& text, const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(where + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw ConfigError(where + ": expected a mapping at the top level");
  const Reader r(where);
  DaemonConfig c;
  r.get(root, "rig", "rig", &c.rig, "a string");

  if (const YAML::Node lidar = r.map(root, "lidar", "lidar", false)) {
    r.get(lidar, "source", "lidar.source", &c.lidar_source, "a source spec string");
    r.get(lidar, "metadata", "lidar.metadata", &c.lidar_metadata, "a file path");
    c.lidar_rate_hz = r.get_double(lidar, "rate_hz", "lidar.rate_hz", c.lidar_rate_hz, 1, 100);
    c.max_points = static_cast<std::size_t>(
        r.get_int(lidar, "max_points", "lidar.max_points", static_cast<int>(c.max_points), 1, 4 * 1024 * 1024));
  }
  if (const YAML::Node cam = r.map(root, "camera", "camera", false)) {
    r.get(cam, "source", "camera.source", &c.camera_source, "a source spec string");
    c.camera_width = r.get_int(cam, "width", "camera.width", c.camera_width, 0, 16384);
    c.camera_height = r.get_int(cam, "height", "camera.height", c.camera_height, 0, 16384);
    c.camera_fps = r.get_double(cam, "fps", "camera.fps", c.camera_fps, 0.1, 1000);
    r.get(cam, "gray", "camera.gray", &c.camera_gray, "true or false");
    if (const YAML::Node in = r.map(cam, "intrinsics", "camera.intrinsics", false)) {
      c.intrinsics.width = c.camera_width;
      c.intrinsics.height = c.camera_height;
      c.intrinsics.fx = r.get_double(in, "fx", "camera.intrinsics.fx", 0, 1e-6, 1e6);
      c.intrinsics.fy = r.get_double(in, "fy", "camera.intrinsics.fy", 0, 1e-6, 1e6);
      c.intrinsics.cx = r.get_double(in, "cx", "camera.intrinsics.cx", 0, -1e6, 1e6);
      c.intrinsics.cy = r.get_double(in, "cy", "camera.intrinsics.cy", 0, -1e6, 1e6);
      r.get(in, "distortion_model", "camera.intrinsics.distortion_model", &c.intrinsics.distortion_model,
            "a string");
      if (const YAML::Node d = in["distortion"]) {
        if (!d.IsSequence()) r.fail("camera.intrinsics.distortion", "expected a list of numbers");
        for (std::size_t i = 0; i < d.size(); ++i) {
          try {
            c.intrinsics.distortion.push_back(d[i].as<double>());
          } catch (const YAML::Exception&) {
            r.fail("camera.intrinsics.distortion[" + std::to_string(i) + "]", "expected a number");
          }
        }
      }
    }
  }
  const YAML::Node d = r.map(root, "daemon", "daemon", true);
  r.get(d, "state_dir", "daemon.state_dir", &c.state_dir, "a directory path");
  r.get(d, "auto_start", "daemon.auto_start", &c.auto_start, "true or false");
  if (const YAML::Node can = r.map(d, "can", "daemon.can", false)) {
    r.get(can, "backend", "daemon.can.backend", &c.can_backend, "a backend spec string");
    c.can_bitrate = static_cast<std::uint32_t>(
        r.get_int(can, "bitrate", "daemon.can.bitrate", static_cast<int>(c.can_bitrate), 10000, 1000000));
    c.can_period_ms = r.get_int(can, "period_ms", "daemon.can.period_ms", c.can_period_ms, 10, 10000);
  }
  if (const YAML::Node t = r.map(d, "threads", "daemon.threads", false)) {
    c.can_thread = r.thread(t, "can", c.can_thread);
    c.lidar_thread = r.thread(t, "lidar", c.lidar_thread);
    c.camera_thread = r.thread(t, "camera", c.camera_thread);
    c.lidar_frontend_thread = r.thread(t, "lidar_frontend", c.lidar_frontend_thread);
    c.calibration_thread = r.thread(t, "calibration", c.calibration_thread);
  }
  if (const YAML::Node m = r.map(d, "memory", "daemon.memory", false))
    r.get(m, "lock", "daemon.memory.lock", &c.lock_memory, "true or false");
  if (const YAML::Node rings = r.map(d, "rings", "daemon.rings", false)) {
    c.scan_slots = r.get_int(rings, "scan_slots", "daemon.rings.scan_slots", c.scan_slots, 2, 256);
    c.frame_slots = r.get_int(rings, "frame_slots", "daemon.rings.frame_slots", c.frame_slots, 2, 256);
    c.sample_slots = r.get_int(rings, "sample_slots", "daemon.rings.sample_slots", c.sample_slots, 2, 256);
    c.command_slots = r.get_int(rings, "command_slots", "daemon.rings.command_slots", c.command_slots, 2, 1024);
  }
  if (const YAML::Node h = r.map(d, "health", "daemon.health", false)) {
    c.lidar_timeout_ms = r.get_int(h, "lidar_timeout_ms", "daemon.health.lidar_timeout_ms", c.lidar_timeout_ms, 1, 60000);
    c.camera_timeout_ms =
        r.get_int(h, "camera_timeout_ms", "daemon.health.camera_timeout_ms", c.camera_timeout_ms, 1, 60000);
  }
  if (const YAML::Node ts = r.map(d, "time_sync", "daemon.time_sync", false)) {
    std::string mode = c.estimate_clock_offset ? "estimate" : "none";
    r.get(ts, "mode", "daemon.time_sync.mode", &mode, "estimate or none");
    if (mode == "estimate") c.estimate_clock_offset = true;
    else if (mode == "none") c.estimate_clock_offset = false;
    else r.fail("daemon.time_sync.mode", "expected estimate or none, got '" + mode + "'");
    c.max_offset_jitter_ms =
        r.get_double(ts, "max_offset_jitter_ms", "daemon.time_sync.max_offset_jitter_ms", c.max_offset_jitter_ms, 0, 1e6);
    c.max_abs_offset_ms =
        r.get_double(ts, "max_abs_offset_ms", "daemon.time_sync.max_abs_offset_ms", c.max_abs_offset_ms, 0, 1e9);
  }
  if (!c.camera_source.empty() && (c.camera_width <= 0 || c.camera_height <= 0))
    r.fail("camera.width", "camera.width and camera.height are required when a camera source is configured");
  return c;
}

DaemonConfig load_daemon_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_daemon_config(ss.str(), path);
}

}  // namespace galibr::firmware
