#include "drivers/recording/frame_release.hpp"

namespace galibr::drivers {

LidarClockFeed& lidar_clock_feed() {
  static LidarClockFeed feed;
  return feed;
}

}  // namespace galibr::drivers
