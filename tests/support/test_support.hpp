#pragma once
// Test support shared by every test: a fixture that fails a test on any error-level log,
// temporary folders, and inline files (scenarios, manifests) written from strings.
#include <gtest/gtest.h>

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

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

// A child process started by a test; ended (SIGTERM to its process group, SIGKILL after 15 s)
// if still running when the object dies, so a failing test leaves nothing behind.
class Child {
 public:
  // Runs argv[0] (a path) with argv in its own process group; stdout and stderr go to a pipe
  // that read_line() reads, unless output is given (then both go to that file).
  explicit Child(const std::vector<std::string>& argv, const std::filesystem::path& output = {});
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  pid_t pid() const { return pid_; }
  // The next line of output, or nothing when none came within timeout (or at end of file).
  std::optional<std::string> read_line(std::chrono::milliseconds timeout);
  // The exit status as waitpid gives it, or nothing when still running after timeout.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  void signal(int signo) const;

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::string buffer_;
  bool reaped_ = false;
};

// The state letter of /proc/<pid>/stat ('R', 'S', 'T', 'Z', ...), or 0 when there is none.
char process_state(pid_t pid);

// Whether a process with this pid exists (zombies count as gone).
bool process_alive(pid_t pid);

// Polls `done` every 10 ms until it holds (true) or `timeout` passes (false).
template <class Done>
bool eventually(Done done, std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// Paths of the source tree, the build tree and the loopback DDS config.
std::filesystem::path source_dir();
std::filesystem::path binary_dir();
std::filesystem::path dds_config();

}  // namespace shoal::test
