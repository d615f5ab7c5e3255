// The domain-id allocator: distinct ids for concurrent holders, released on destruction and
// when the holding process dies.
#include "shoal/common/domain_allocator.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <set>
#include <vector>

#include "test_support.hpp"

namespace shoal {
namespace {

class DomainAllocatorTest : public test::ShoalTest {
 protected:
  test::TempDir dir_;
};

TEST_F(DomainAllocatorTest, ConcurrentLeasesGetDistinctIdsInRange) {
  std::vector<DomainLease> leases;
  std::set<uint32_t> ids;
  for (int i = 0; i < 10; ++i) {
    leases.push_back(allocate_domain(dir_.path()));
    ids.insert(leases.back().id());
  }
  EXPECT_EQ(ids.size(), 10u);
  EXPECT_EQ(*ids.begin(), kFirstDomainId);
  EXPECT_LE(*ids.rbegin(), kLastDomainId);
}

TEST_F(DomainAllocatorTest, ReleasedOnDestruction) {
  uint32_t first;
  {
    auto lease = allocate_domain(dir_.path());
    first = lease.id();
    EXPECT_THROW(lease_domain(first, dir_.path()), std::runtime_error);
  }
  EXPECT_EQ(allocate_domain(dir_.path()).id(), first);
}

TEST_F(DomainAllocatorTest, ReleasedWhenTheHolderDies) {
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto lease = lease_domain(7, dir_.path());
    char c = 'x';
    [[maybe_unused]] auto n = write(ready[1], &c, 1);
    pause();  // killed by the parent
    _exit(0);
  }
  char c;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  EXPECT_THROW(lease_domain(7, dir_.path()), std::runtime_error);
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  EXPECT_EQ(lease_domain(7, dir_.path()).id(), 7u);
}

TEST_F(DomainAllocatorTest, AllTakenIsAClearError) {
  std::vector<DomainLease> leases;
  for (uint32_t id = kFirstDomainId; id <= kLastDomainId; ++id) leases.push_back(lease_domain(id, dir_.path()));
  try {
    allocate_domain(dir_.path());
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("1 to 232"), std::string::npos) << e.what();
  }
  EXPECT_THROW(lease_domain(0, dir_.path()), std::runtime_error);
  EXPECT_THROW(lease_domain(233, dir_.path()), std::runtime_error);
}

}  // namespace
}  // namespace shoal
