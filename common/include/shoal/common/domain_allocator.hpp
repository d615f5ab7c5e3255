#pragma once
// One DDS domain id per run (DESIGN.md, "DDS rules"): ids 1 to 232 (Cyclone's port mapping
// ends at 232), a lock file each, so concurrent runs, sweeps and tests never hear each other.
// The lock is an flock on an O_CLOEXEC descriptor: it is released when the lease is destroyed
// or the process dies, however it dies — and, once shared with children, only when the last of
// them has gone too (an flock belongs to the open file, which every inherited copy holds).
#include <cstdint>
#include <filesystem>

namespace shoal {

inline constexpr uint32_t kFirstDomainId = 1;
inline constexpr uint32_t kLastDomainId = 232;

class DomainLease {
 public:
  DomainLease(DomainLease&& other) noexcept;
  DomainLease& operator=(DomainLease&&) = delete;
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;
  ~DomainLease();
  uint32_t id() const { return id_; }
  // While on, every process this one starts inherits the lock's descriptor, so the domain stays
  // taken until the last of them has exited, even when this process dies first (issue 15: a
  // launcher killed with SIGKILL left its swarm running on a domain the next run could take).
  void share_with_children(bool share);

 private:
  friend DomainLease allocate_domain(const std::filesystem::path&);
  friend DomainLease lease_domain(uint32_t, const std::filesystem::path&);
  DomainLease(uint32_t id, int fd) : id_(id), fd_(fd) {}
  uint32_t id_;
  int fd_;
};

// Where the lock files live: $SHOAL_DOMAIN_LOCK_DIR, else /tmp/shoal-domains.
std::filesystem::path default_domain_lock_dir();

// Takes the lowest free id; throws std::runtime_error when all 232 are taken.
DomainLease allocate_domain(const std::filesystem::path& lock_dir = default_domain_lock_dir());

// Takes a given id (a user's --domain); throws std::runtime_error when it is in use or out of range.
DomainLease lease_domain(uint32_t id, const std::filesystem::path& lock_dir = default_domain_lock_dir());

}  // namespace shoal
