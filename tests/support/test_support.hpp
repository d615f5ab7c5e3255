#pragma once
// Test support shared by every test: a fixture that fails a test on any error-level log,
// temporary folders, and inline files (scenarios, manifests) written from strings.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

namespace shoal::test {

// Fails the running test when anything logs at error level or above through spdlog.
// Tests that expect an error log say so with expect_error_logs().
class ShoalTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  void expect_error_logs() { error_logs_expected_ = true; }

 private:
  std::shared_ptr<void> sink_;
  bool error_logs_expected_ = false;
};

// A fresh folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  // Writes text to path()/name and returns the full path.
  std::filesystem::path write(const std::string& name, const std::string& text) const;

 private:
  std::filesystem::path path_;
};

std::string read_file(const std::filesystem::path& path);

// Paths of the source tree, the build tree and the loopback DDS config.
std::filesystem::path source_dir();
std::filesystem::path binary_dir();
std::filesystem::path dds_config();

}  // namespace shoal::test
