#include "shoal/common/logging.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>

namespace shoal {
namespace {

// Whether file descriptor `fd` writes to the file at `path` (the same device and inode).
bool writes_to(int fd, const std::filesystem::path& path) {
  struct stat of_fd {};
  struct stat of_path {};
  return ::fstat(fd, &of_fd) == 0 && ::stat(path.c_str(), &of_path) == 0 && of_fd.st_dev == of_path.st_dev &&
         of_fd.st_ino == of_path.st_ino;
}

}  // namespace

void init_logging(const std::string& process, const std::optional<std::filesystem::path>& run_dir) {
  std::vector<spdlog::sink_ptr> sinks{std::make_shared<spdlog::sinks::stderr_color_sink_mt>()};
  if (run_dir) {
    const std::filesystem::path log = *run_dir / "logs" / (process + ".log");
    std::filesystem::create_directories(log.parent_path());
    // The launcher points a child's stderr at this very file (supervisor.cpp, spawn): a file
    // sink there would write every line a second time.
    if (!writes_to(STDERR_FILENO, log)) {
      sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(log.string()));
    }
  }
  auto logger = std::make_shared<spdlog::logger>(process, sinks.begin(), sinks.end());
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ [%n] %v");
  const char* level = std::getenv("SHOAL_LOG_LEVEL");
  logger->set_level(level != nullptr ? spdlog::level::from_str(level) : spdlog::level::info);
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(logger);
}

}  // namespace shoal
