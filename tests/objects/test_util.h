// Helpers shared by the kpam2_objects tests.
#pragma once

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

namespace kpam2::objects::testing {

// A fresh, empty directory for the running test (removed and recreated on each run).
inline std::string FreshTestDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "kpam2_objects_test" /
                                    (std::string(info->test_suite_name()) + "." + info->name() + "." +
                                     std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace kpam2::objects::testing
