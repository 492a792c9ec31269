// What the tests that drive a real parasim-server through the client library share: the options
// of a loopback client of a test's server, such a client once it has seen the server, and a
// command that must succeed.
#pragma once

#include <unistd.h>

#include <chrono>
#include <memory>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "parasim/client/parasim_client.h"

namespace parasim::testing {

/// The options of a loopback client of server `server_id` on `domain`, its client id
/// "<name>-<pid>" (unique among the test processes that run at once).
inline client::ClientOptions LoopbackClientOptions(int domain, const std::string& server_id,
                                                   const std::string& name) {
  client::ClientOptions o;
  o.domain_id = domain;
  o.server_id = server_id;
  o.loopback_only = true;
  o.client_id = name + "-" + std::to_string(getpid());
  return o;
}

/// Such a client, once it has seen its server; not seeing it within `timeout` fails the test
/// (the client is returned all the same, for the test's own checks to fail clearly).
inline std::unique_ptr<client::Client> ConnectedClient(
    int domain, const std::string& server_id, const std::string& name,
    std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  auto c = std::make_unique<client::Client>(LoopbackClientOptions(domain, server_id, name));
  const Status seen = c->WaitForServer(timeout);
  EXPECT_TRUE(seen.ok()) << seen.ToString();
  return c;
}

/// The reply to a command that must succeed: a failed call or an error reply fails the test
/// (not fatally) and gives an empty reply.
inline client::ReplyResult Must(StatusOr<client::ReplyResult> r) {
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  if (!r.ok()) return {};
  EXPECT_TRUE(r->ok()) << StatusCodeName(r->code) << ": " << r->message;
  return std::move(r).value();
}

}  // namespace parasim::testing
