# tools/galibr/: the `galibr` command line. Each cmd_*.cpp registers one subcommand (see command.hpp).
# Shared command helpers live in tools/galibr/lib/ and build into galibr_tools so tests can use them.
file(GLOB GALIBR_TOOL_CMDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/galibr/cmd_*.cpp)
file(GLOB_RECURSE GALIBR_TOOL_LIB CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/galibr/lib/*.cpp)
add_library(galibr_tools STATIC ${CMAKE_CURRENT_SOURCE_DIR}/galibr/command.cpp ${GALIBR_TOOL_LIB})
target_include_directories(galibr_tools PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(galibr_tools PUBLIC galibr_firmware galibr_drivers galibr_core galibr_rt CLI11::CLI11)
add_executable(galibr ${CMAKE_CURRENT_SOURCE_DIR}/galibr/main.cpp ${GALIBR_TOOL_CMDS})
target_link_libraries(galibr PRIVATE galibr_tools)
