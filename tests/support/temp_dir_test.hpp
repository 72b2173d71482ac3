#pragma once
// A GoogleTest fixture with a folder of its own per test (under the system's temporary folder, named after
// the suite, the test and the process), removed afterwards, and write() to put a file in it. Shared by the
// tests that read files they write (tests/planner/scene_test.cpp, tests/swarm/world_test.cpp); included by
// relative path ("../support/temp_dir_test.hpp").
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace m2r::test {

class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() / ("m2r_" + std::string(info->test_suite_name()) + "_" +
                                                     std::string(info->name()) + "_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  /// Writes `text` to `name` in the folder; its path.
  std::string write(const std::string& name, const std::string& text) {
    const std::filesystem::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::filesystem::path dir_;
};

}  // namespace m2r::test
