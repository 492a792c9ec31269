// Linked into every program of a ThreadSanitizer build (CMakeLists.txt).
//
// std::timed_mutex::try_lock_until and std::recursive_timed_mutex::try_lock_until on a
// steady_clock deadline call pthread_mutex_clocklock (glibc 2.30+), and Fast DDS 2.9 takes its
// RTPS reader, writer and participant mutexes that way (fastrtps/utils/TimedMutex.hpp maps its
// TimedMutex onto the std ones). GCC 12's ThreadSanitizer intercepts pthread_mutex_timedlock but
// not pthread_mutex_clocklock: it sees those mutexes unlocked without having seen them locked
// ("unlock of an unlocked mutex") and misses the happens-before their acquisition gives, so every
// sample handed over under them would look like a data race.
//
// This definition takes the place of glibc's (the program's symbols come first in the lookup
// order) and waits through pthread_mutex_timedlock on the equivalent CLOCK_REALTIME deadline,
// which the sanitizer does intercept. Only the deadline's clock differs: a step of the system
// clock during the wait lengthens or shortens it, which no test relies on.
#include <errno.h>
#include <pthread.h>
#include <time.h>

namespace {

constexpr long long kNsPerS = 1'000'000'000;

long long Ns(const timespec& t) { return t.tv_sec * kNsPerS + t.tv_nsec; }

}  // namespace

extern "C" int pthread_mutex_clocklock(pthread_mutex_t* mutex, clockid_t clock_id,
                                       const timespec* abstime) {
  if (clock_id == CLOCK_REALTIME) return pthread_mutex_timedlock(mutex, abstime);
  if (clock_id != CLOCK_MONOTONIC) return EINVAL;  // as glibc answers any other clock
  timespec now_monotonic{};
  timespec now_realtime{};
  clock_gettime(CLOCK_MONOTONIC, &now_monotonic);
  clock_gettime(CLOCK_REALTIME, &now_realtime);
  long long left_ns = Ns(*abstime) - Ns(now_monotonic);
  if (left_ns < 0) left_ns = 0;
  const long long deadline_ns = Ns(now_realtime) + left_ns;
  const timespec deadline{static_cast<time_t>(deadline_ns / kNsPerS),
                          static_cast<long>(deadline_ns % kNsPerS)};
  return pthread_mutex_timedlock(mutex, &deadline);
}
