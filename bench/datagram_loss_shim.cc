// A lossy network for benchmarks on loopback: preloaded into a process (LD_PRELOAD), it drops
// the fraction $PARASIM_DATAGRAM_LOSS (0 to 1) of the UDP datagrams the process sends, chosen
// at random, and tells the caller they were sent, as a congested link or a full receive buffer
// would. Only datagram sockets are touched; TCP, pipes and files pass. Used by
// parasim_ctl_latency_bench --loss (bench/README.md).
#include <dlfcn.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <ctime>

namespace {

double LossFraction() {
  static const double fraction = [] {
    const char* text = std::getenv("PARASIM_DATAGRAM_LOSS");
    return text == nullptr ? 0.0 : std::atof(text);
  }();
  return fraction;
}

// A per-process xorshift generator: the draws need no lock and no quality beyond uniformity.
bool Draw() {
  static std::atomic<uint64_t> state{static_cast<uint64_t>(getpid()) * 0x9E3779B97F4A7C15ull ^
                                     static_cast<uint64_t>(std::time(nullptr))};
  uint64_t x = state.load(std::memory_order_relaxed);
  uint64_t next = 0;
  do {
    next = x ^ (x << 13);
    next ^= next >> 7;
    next ^= next << 17;
  } while (!state.compare_exchange_weak(x, next, std::memory_order_relaxed));
  return static_cast<double>(next >> 11) * 0x1.0p-53 < LossFraction();
}

bool DropThisDatagram(int fd) {
  if (LossFraction() <= 0) return false;
  int type = 0;
  socklen_t length = sizeof type;
  if (getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &length) != 0 || type != SOCK_DGRAM) {
    return false;
  }
  return Draw();
}

template <typename Function>
Function Next(const char* name) {
  return reinterpret_cast<Function>(dlsym(RTLD_NEXT, name));
}

}  // namespace

extern "C" ssize_t sendto(int fd, const void* buffer, size_t size, int flags,
                          const struct sockaddr* address, socklen_t address_size) {
  using SendTo = ssize_t (*)(int, const void*, size_t, int, const struct sockaddr*, socklen_t);
  static const SendTo real = Next<SendTo>("sendto");
  if (DropThisDatagram(fd)) return static_cast<ssize_t>(size);
  return real(fd, buffer, size, flags, address, address_size);
}

extern "C" ssize_t sendmsg(int fd, const struct msghdr* message, int flags) {
  using SendMsg = ssize_t (*)(int, const struct msghdr*, int);
  static const SendMsg real = Next<SendMsg>("sendmsg");
  if (DropThisDatagram(fd)) {
    size_t size = 0;
    for (size_t i = 0; i < message->msg_iovlen; ++i) size += message->msg_iov[i].iov_len;
    return static_cast<ssize_t>(size);
  }
  return real(fd, message, flags);
}
