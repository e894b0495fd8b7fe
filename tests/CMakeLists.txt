# One GoogleTest executable per folder (tests/<folder>/*.cpp), discovered into ctest.
find_package(GTest REQUIRED)
include(GoogleTest)
foreach(suite core drivers rt firmware_host tools e2e)
  file(GLOB SUITE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/*.cpp)
  if(SUITE_SOURCES)
    add_executable(test_${suite} ${SUITE_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/test_support.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_process.cpp
      ${CMAKE_CURRENT_SOURCE_DIR}/alloc_counter_impl.cpp)
    target_link_libraries(test_${suite} PRIVATE galibr_tools opencv_imgcodecs GTest::gtest GTest::gmock GTest::gtest_main)
    target_compile_definitions(test_${suite} PRIVATE
      GALIBR_SHARED_DATA="${GALIBR_SHARED_DATA}"
      GALIBR_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      GALIBR_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
    if(suite STREQUAL "e2e")
      # The HIL test replays at 1x real time and checks sensor liveness: run it alone, not beside
      # CPU-heavy suites that would starve galibrd's threads on a 2-core machine.
      gtest_discover_tests(test_${suite} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
    else()
      gtest_discover_tests(test_${suite} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
    endif()
  endif()
endforeach()
if(GALIBR_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
