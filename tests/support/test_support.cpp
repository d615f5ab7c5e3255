#include "test_support.hpp"

#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include <atomic>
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

std::filesystem::path source_dir() { return SHOAL_SOURCE_DIR; }
std::filesystem::path binary_dir() { return SHOAL_BINARY_DIR; }
std::filesystem::path dds_config() { return SHOAL_DDS_CONFIG; }

}  // namespace shoal::test
