// A DDS domain id of the test process's own, which no other test process on this machine holds
// at the same time (ctest runs tests in parallel, each in its own process: ids taken from the
// PID alone could coincide, and two tests then saw each other's servers).
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <map>
#include <mutex>
#include <string>

namespace parasim::testing {

/// One domain id per `key` and process, claimed machine-wide by an exclusive flock(2) on
/// /tmp/parasim-test-domain-<id>.lock, held until the process ends (the kernel releases it
/// even after SIGKILL). $PARASIM_TEST_DOMAIN, if set, gives the id (plus `key`) instead.
/// Ids are 1..200, tried from one that depends on the PID; should all be held, that one.
inline int ClaimTestDomain(int key = 0) {
  static std::mutex mutex;
  static std::map<int, int> claimed;
  std::lock_guard<std::mutex> lock(mutex);
  if (const auto it = claimed.find(key); it != claimed.end()) return it->second;
  if (const char* env = std::getenv("PARASIM_TEST_DOMAIN"); env != nullptr && *env != '\0') {
    return claimed[key] = std::atoi(env) + key;
  }
  const int start = static_cast<int>((getpid() * 7 + key) % 200);
  for (int i = 0; i < 200; ++i) {
    const int domain = 1 + (start + i) % 200;
    const std::string path = "/tmp/parasim-test-domain-" + std::to_string(domain) + ".lock";
    const int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return claimed[key] = domain;  // fd stays open
    ::close(fd);
  }
  return claimed[key] = 1 + start;
}

}  // namespace parasim::testing
