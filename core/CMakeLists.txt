# core/: the method. Pure algorithms on plain data: no I/O, no threads, no clocks.
file(GLOB_RECURSE GALIBR_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(galibr_core STATIC ${GALIBR_CORE_SOURCES})
target_include_directories(galibr_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(galibr_core PUBLIC Eigen3::Eigen ${GALIBR_OPENCV_LIBS})
target_include_directories(galibr_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
