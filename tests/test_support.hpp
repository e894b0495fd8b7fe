#pragma once
// Helpers shared by the test suites: where the shared real data is, and a skip when it is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace galibr::test {

// ../shared/data as configured at build time (GALIBR_SHARED_DATA env var overrides).
std::filesystem::path shared_data();
// Path of a `galibr`/`galibrd` binary in <build>/bin.
std::filesystem::path binary(const std::string& name);
// A fresh, empty temporary directory unique to the running test; removed when the test passes,
// kept (and named on stderr) when it fails.
std::filesystem::path temp_dir(const std::string& tag);

}  // namespace galibr::test

// Skips the current test with a message when a shared-data path is missing.
#define GALIBR_REQUIRE_SHARED(relpath)                                                     \
  do {                                                                                     \
    if (!std::filesystem::exists(::galibr::test::shared_data() / (relpath)))               \
      GTEST_SKIP() << "shared data not found: " << (::galibr::test::shared_data() / (relpath)) \
                   << " (tests on real data are skipped without ../shared/data)";           \
  } while (0)
