# firmware_host/: galibrd, the onboard daemon. main.cpp is the entry point; everything else is a
# library so tests can drive it.
file(GLOB_RECURSE GALIBR_FW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER GALIBR_FW_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(galibr_firmware STATIC ${GALIBR_FW_SOURCES})
target_include_directories(galibr_firmware PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(galibr_firmware PUBLIC galibr_drivers galibr_core galibr_rt CLI11::CLI11)
add_executable(galibrd main.cpp)
target_link_libraries(galibrd PRIVATE galibr_firmware)
