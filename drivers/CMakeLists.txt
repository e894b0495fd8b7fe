# drivers/: the outside world (sockets, devices, files) -> plain data for core/.
file(GLOB_RECURSE GALIBR_DRIVERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(galibr_drivers STATIC ${GALIBR_DRIVERS_SOURCES})
target_include_directories(galibr_drivers PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(galibr_drivers PUBLIC galibr_core galibr_rt nlohmann_json::nlohmann_json
  yaml-cpp PkgConfig::PCAP PkgConfig::LIBUSB PkgConfig::LIBDEFLATE JPEG::JPEG Threads::Threads)
