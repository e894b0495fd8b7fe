cmake_minimum_required(VERSION 3.20)
project(galibr_onboard LANGUAGES CXX C VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(GALIBR_BUILD_TESTS "Build GoogleTest suites" ON)
option(GALIBR_BUILD_BENCHMARKS "Build Google Benchmark programs" ON)
option(GALIBR_TSAN "Build with ThreadSanitizer" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(GALIBR_TSAN)
  add_compile_options(-fsanitize=thread)
  add_link_options(-fsanitize=thread)
endif()

# --- dependencies: all Debian packages (see README "Dependencies") ---------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# The product links core, imgproc, video and calib3d only (GALIBR_OPENCV_LIBS). imgcodecs is for the
# tests and benchmarks (they read and write images through OpenCV to check our own PNG/JPEG code):
# it pulls 139 shared libraries into a process, 0.12 s CPU at every start (drivers/io/jpeg_decoder.hpp).
find_package(OpenCV REQUIRED COMPONENTS core imgproc video calib3d imgcodecs)
set(GALIBR_OPENCV_LIBS opencv_core opencv_imgproc opencv_video opencv_calib3d)
find_package(JPEG REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)

# Where the shared real data lives (tests skip with a message when it is absent).
set(GALIBR_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Shared real data folder")

add_subdirectory(rt)
add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(firmware_host)
add_subdirectory(tools)
if(GALIBR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
