# Stand-alone build of the KISS-ICP side-by-side driver (not part of the Galibr build).
# KISS-ICP is built from its public source, given as KISS_ICP_SRC (a checkout of
# github.com/PRBonn/kiss-icp); Sophus must be findable (CMAKE_PREFIX_PATH). See
# tools/compare_kiss_icp.sh, which does all of this outside the project tree.
cmake_minimum_required(VERSION 3.16)
project(galibr_kiss_icp_compare CXX)
set(CMAKE_BUILD_TYPE Release)
set(CMAKE_CXX_STANDARD 17)
if(NOT KISS_ICP_SRC)
  message(FATAL_ERROR "set -DKISS_ICP_SRC=<checkout of github.com/PRBonn/kiss-icp>")
endif()
add_subdirectory(${KISS_ICP_SRC}/cpp/kiss_icp ${CMAKE_BINARY_DIR}/kiss_icp)
add_executable(kiss_icp_kitti kiss_icp_kitti.cpp)
target_link_libraries(kiss_icp_kitti PRIVATE kiss_icp_pipeline)
