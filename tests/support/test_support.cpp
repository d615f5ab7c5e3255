#include "test_support.hpp"

#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <thread>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <random>
#include <sstream>

namespace shoal::test {
namespace {

// Counts error-level messages and keeps the first for the failure message.
class ErrorCountingSink : public spdlog::sinks::base_sink<std::mutex> {
 public:
  int count() const { return count_.load(); }
  std::string first() {
    std::lock_guard<std::mutex> lock(first_mutex_);
    return first_;
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    if (msg.level < spdlog::level::err) return;
    if (count_++ == 0) {
      std::lock_guard<std::mutex> lock(first_mutex_);
      first_.assign(msg.payload.data(), msg.payload.size());
    }
  }
  void flush_() override {}

 private:
  std::atomic<int> count_{0};
  std::mutex first_mutex_;
  std::string first_;
};

}  // namespace

void ShoalTest::SetUp() {
  auto sink = std::make_shared<ErrorCountingSink>();
  spdlog::default_logger()->sinks().push_back(sink);
  sink_ = sink;
}

void ShoalTest::TearDown() {
  auto sink = std::static_pointer_cast<ErrorCountingSink>(sink_);
  auto& sinks = spdlog::default_logger()->sinks();
  std::erase(sinks, std::static_pointer_cast<spdlog::sinks::sink>(sink));
  if (!error_logs_expected_) {
    EXPECT_EQ(sink->count(), 0) << "an error was logged: " << sink->first();
  }
}

TempDir::TempDir() {
  std::random_device device;
  std::mt19937_64 rng(device());
  for (;;) {
    auto candidate = std::filesystem::temp_directory_path() /
                     ("shoal-test-" + std::to_string(rng() % 100000000));
    if (std::filesystem::create_directory(candidate)) {
      path_ = candidate;
      return;
    }
  }
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

std::filesystem::path TempDir::write(const std::string& name, const std::string& text) const {
  auto file = path_ / name;
  std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file);
  out << text;
  return file;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Child::Child(const std::vector<std::string>& argv, const std::filesystem::path& output) {
  int pipe_fds[2] = {-1, -1};
  if (output.empty() && ::pipe2(pipe_fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed");
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    ::setpgid(0, 0);
    const int out = output.empty() ? pipe_fds[1] : ::open(output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, STDOUT_FILENO);
    ::dup2(out, STDERR_FILENO);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::setpgid(pid_, pid_);
  if (output.empty()) {
    ::close(pipe_fds[1]);
    out_fd_ = pipe_fds[0];
  }
}

Child::~Child() {
  if (!reaped_) {
    // SIGTERM first: a launcher tears down the process groups of its services on it.
    ::kill(-pid_, SIGTERM);
    if (!wait(std::chrono::seconds(15))) {
      ::kill(-pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  if (out_fd_ >= 0) ::close(out_fd_);
}

std::optional<std::string> Child::read_line(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (const auto nl = buffer_.find('\n'); nl != std::string::npos) {
      std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      return line;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (out_fd_ < 0 || left.count() <= 0) return std::nullopt;
    pollfd p{out_fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
    char chunk[4096];
    const ssize_t n = ::read(out_fd_, chunk, sizeof chunk);
    if (n <= 0) return std::nullopt;
    buffer_.append(chunk, static_cast<size_t>(n));
  }
}

std::optional<int> Child::wait(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      reaped_ = true;
      return status;
    }
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void Child::signal(int signo) const { ::kill(pid_, signo); }

char process_state(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  std::getline(stat, text);
  const auto close = text.rfind(')');
  return close == std::string::npos || close + 2 >= text.size() ? 0 : text[close + 2];
}

bool process_alive(pid_t pid) {
  if (::kill(pid, 0) != 0) return false;
  // A zombie (exited, not yet reaped by its parent) is gone for our purposes.
  const char state = process_state(pid);
  return state != 0 && state != 'Z';
}

std::filesystem::path source_dir() { return SHOAL_SOURCE_DIR; }
std::filesystem::path binary_dir() { return SHOAL_BINARY_DIR; }
std::filesystem::path dds_config() { return SHOAL_DDS_CONFIG; }

}  // namespace shoal::test
