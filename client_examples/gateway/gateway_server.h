// parasim-gateway's network side: HTTP and WebSocket with Boost.Beast over Boost.Asio, one
// io_context thread for every connection, and a small pool for the slow work (reading
// recordings, commands). docs/gateway.md describes the JSON protocol.
//
// Flow control, so that a slow browser never backs up the gateway or the server: a connection
// holds no queue of samples. Each subscription remembers the version of the newest values it sent;
// when it is due (its rate) and its connection has no write in flight, it takes the newest values
// from the Hub and sends one message. A browser that does not keep up gets fewer, newer samples.
// Replies to requests (history, dictionary, errors) are queued, up to max_queue_bytes; a
// connection over that does not read its messages and is closed (1008, with the reason).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "gateway/dictionary.h"
#include "gateway/hub.h"

namespace parasim::client {
class Client;
}

namespace parasim::gateway {

struct GatewayOptions {
  std::string listen_address = "127.0.0.1";
  unsigned short port = 8080;       // 0: any free port (Gateway::port() tells which)
  std::string www_dir;              // static files (the Open MCT app); empty: none
  std::string data_dir;             // the recordings of `server_id`; empty: none
  std::string server_id = "local";  // whose recordings data_dir holds; commands go there
  bool allow_commands = false;
  std::size_t max_connections = 256;          // WebSocket connections at once
  std::size_t max_message_bytes = 64 * 1024;  // a larger request: an error reply
  std::size_t max_frame_bytes = 16u << 20;    // a larger message closes the connection (1009)
  std::size_t max_queue_bytes = 16u << 20;    // replies waiting for a client that does not read
  std::size_t max_subscriptions = 64;         // per connection
  std::size_t max_history_rows = 20000;       // per history reply
  std::size_t max_history_in_flight = 4;      // per connection
  double max_rate_hz = 100;                   // of a subscription
  double idle_timeout_s = 30;  // no frame (not even a pong) for this long: the connection is closed
};

struct GatewayStats {
  std::atomic<std::uint64_t> http_requests{0};
  std::atomic<std::uint64_t> ws_accepted{0};
  std::atomic<std::uint64_t> ws_refused{0};  // over max_connections
  std::atomic<std::uint64_t> ws_open{0};
  std::atomic<std::uint64_t> requests{0};
  std::atomic<std::uint64_t> bad_requests{0};  // answered with an error
  std::atomic<std::uint64_t> data_messages{0};
  std::atomic<std::uint64_t> data_deferred{0};  // a subscription due while a write was in flight
  std::atomic<std::uint64_t> closed_slow{0};    // closed: queue over max_queue_bytes
};

class Gateway {
 public:
  /// `client` may be null (no commands). Binds at once: throws std::runtime_error if it cannot.
  Gateway(GatewayOptions options, std::shared_ptr<const Dictionary> dictionary,
          std::shared_ptr<Hub> hub, client::Client* client);
  ~Gateway();
  Gateway(const Gateway&) = delete;
  Gateway& operator=(const Gateway&) = delete;

  unsigned short port() const;
  /// Serves until Stop() (from any thread, e.g. a signal watcher).
  void Run();
  void Stop();
  const GatewayStats& stats() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

/// The process's resident memory in bytes (/proc/self/statm), 0 if unknown.
std::uint64_t ResidentBytes();

}  // namespace parasim::gateway
