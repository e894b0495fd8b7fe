# Benchmarks (Google Benchmark): one executable per bench_*.cpp; never run by ctest.
find_package(benchmark REQUIRED)
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE galibr_tools opencv_imgcodecs benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE GALIBR_SHARED_DATA="${GALIBR_SHARED_DATA}")
endforeach()
