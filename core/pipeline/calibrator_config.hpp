#pragma once
// Configuration of the whole calibrator as plain structs, one per stage. Loaded from config/*.yaml
// by drivers/io/config_loader.* ; defaults are sensible for both the quadruped and KITTI rigs.
// Stages own their config struct in their own header and it is aggregated here.
namespace galibr {

struct CalibratorConfig {
  // Which stage to stop after: "gp-init" or "refine".
  const char* stop_after = "refine";
  // Stages add their own members here as they land, e.g.
  //   lidar::OdometryConfig odometry; lidar::TravelConfig travel; gpinit::WindowConfig lidar_window; ...
};

}  // namespace galibr
