#include "shoal/common/domain_allocator.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace shoal {
namespace {

// Returns the locked descriptor of id's lock file, or nothing when another process holds it.
std::optional<int> try_lock(uint32_t id, const std::filesystem::path& lock_dir) {
  std::filesystem::create_directories(lock_dir);
  const auto path = lock_dir / ("domain-" + std::to_string(id) + ".lock");
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) throw std::runtime_error("cannot open " + path.string() + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd);
    if (error == EWOULDBLOCK) return std::nullopt;
    throw std::runtime_error("cannot lock " + path.string() + ": " + std::strerror(error));
  }
  // Record the holder for people looking at the folder; the lock itself is the flock.
  const std::string holder = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) == 0) {
    [[maybe_unused]] auto written = ::write(fd, holder.data(), holder.size());
  }
  return fd;
}

}  // namespace

DomainLease::DomainLease(DomainLease&& other) noexcept : id_(other.id_), fd_(std::exchange(other.fd_, -1)) {}

DomainLease::~DomainLease() {
  if (fd_ >= 0) ::close(fd_);  // closing the descriptor releases the flock
}

void DomainLease::share_with_children(bool share) {
  if (fd_ < 0) return;
  const int flags = ::fcntl(fd_, F_GETFD);
  if (flags < 0 || ::fcntl(fd_, F_SETFD, share ? flags & ~FD_CLOEXEC : flags | FD_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("cannot change the domain lock's descriptor flags: ") + std::strerror(errno));
  }
}

std::filesystem::path default_domain_lock_dir() {
  if (const char* dir = std::getenv("SHOAL_DOMAIN_LOCK_DIR"); dir != nullptr && *dir != '\0') return dir;
  return std::filesystem::temp_directory_path() / "shoal-domains";
}

DomainLease allocate_domain(const std::filesystem::path& lock_dir) {
  for (uint32_t id = kFirstDomainId; id <= kLastDomainId; ++id) {
    if (auto fd = try_lock(id, lock_dir)) return DomainLease(id, *fd);
  }
  throw std::runtime_error("every DDS domain id from 1 to 232 is in use (lock files in " + lock_dir.string() + ")");
}

DomainLease lease_domain(uint32_t id, const std::filesystem::path& lock_dir) {
  if (id < kFirstDomainId || id > kLastDomainId) {
    throw std::runtime_error("DDS domain id " + std::to_string(id) + " is out of range; allowed: 1 to 232");
  }
  if (auto fd = try_lock(id, lock_dir)) return DomainLease(id, *fd);
  throw std::runtime_error("DDS domain id " + std::to_string(id) + " is in use by another run");
}

}  // namespace shoal
