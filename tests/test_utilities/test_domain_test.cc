#include "test_utilities/test_domain.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <string>

namespace parasim::testing {
namespace {

std::string LockPath(int domain) {
  return "/tmp/parasim-test-domain-" + std::to_string(domain) + ".lock";
}

// True if another open file description can take the domain's lock now (it is free).
bool LockIsFree(int domain) {
  const int fd = ::open(LockPath(domain).c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
  if (fd < 0) return false;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);
  return free;
}

TEST(TestDomainTest, ClaimsAreHeldStableAndDistinctPerKey) {
  if (std::getenv("PARASIM_TEST_DOMAIN") != nullptr) GTEST_SKIP() << "domain given by the env";
  const int a = ClaimTestDomain(0);
  const int b = ClaimTestDomain(1);
  EXPECT_EQ(ClaimTestDomain(0), a);  // the same id for the same key
  EXPECT_NE(a, b);
  EXPECT_GE(a, 1);
  EXPECT_LE(a, 200);
  // Held: no other open file description, hence no other process, can lock it.
  EXPECT_FALSE(LockIsFree(a));
  EXPECT_FALSE(LockIsFree(b));
}

TEST(TestDomainTest, AnotherProcessGetsAnotherDomain) {
  if (std::getenv("PARASIM_TEST_DOMAIN") != nullptr) GTEST_SKIP() << "domain given by the env";
  const int mine = ClaimTestDomain(0);
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // The child tries every id the way ClaimTestDomain does; the parent's must be taken.
    int got = 0;
    for (int domain = 1; domain <= 200 && got == 0; ++domain) {
      const int fd = ::open(LockPath(domain).c_str(), O_CREAT | O_RDWR, 0666);
      if (fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) == 0) got = domain;
      if (domain == mine && got == mine) got = -1;  // would be a double claim
    }
    ssize_t written = ::write(pipe_fds[1], &got, sizeof got);
    ::_exit(written == sizeof got ? 0 : 1);
  }
  ::close(pipe_fds[1]);
  int child_domain = 0;
  ASSERT_EQ(::read(pipe_fds[0], &child_domain, sizeof child_domain),
            static_cast<ssize_t>(sizeof child_domain));
  ::close(pipe_fds[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_GT(child_domain, 0) << "the child could lock the parent's domain, or none";
  EXPECT_NE(child_domain, mine);
}

}  // namespace
}  // namespace parasim::testing
