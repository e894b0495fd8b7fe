# rt/: real-time plumbing (libc only).
file(GLOB_RECURSE GALIBR_RT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(galibr_rt STATIC ${GALIBR_RT_SOURCES})
target_include_directories(galibr_rt PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(galibr_rt PUBLIC Threads::Threads)
