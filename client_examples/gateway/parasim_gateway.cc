// parasim-gateway: parasim's live sessions for browsers. Subscribes with the parasim client
// library to a key expression (default parasim/**), keeps the latest values and a bounded
// recent history, and serves them over WebSocket and HTTP (docs/gateway.md), with the telemetry
// dictionary (docs/dictionary.md) and, optionally, the Open MCT app's files.
//
//   parasim-gateway [--domain D] [--server ID] [--loopback] [--pattern KEYEXPR] [--port P]
//                   [--listen ADDR] [--www DIR] [--data-dir DIR] [--missions-dir DIR]
//                   [--allow-commands] [--export-dictionary FILE]
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include <CLI/CLI.hpp>

#include "common/cli_checks.h"
#include "gateway/dictionary.h"
#include "gateway/gateway_server.h"
#include "gateway/hub.h"
#include "parasim/client/parasim_client.h"
#include "tools/connection.h"
#include "tools/format.h"

namespace {

namespace client = parasim::client;
namespace gateway = parasim::gateway;
namespace tools = parasim::tools;

gateway::Gateway* g_gateway = nullptr;

void OnSignal(int) {
  if (g_gateway != nullptr)
    g_gateway->Stop();  // io_context::stop is signal-safe enough here:
                        // it only sets a flag and wakes the thread
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"parasim-gateway: parasim sessions over WebSocket and HTTP for ground displays"};
  int domain = 0;
  std::string server = "local";
  bool loopback = false;
  std::string pattern = "parasim/**";
  std::string qos_file;
  std::string security_dir;
  std::string missions_dir = PARASIM_DEFAULT_MISSIONS_DIR;
  std::string export_file;
  gateway::GatewayOptions options;
  gateway::HubOptions hub_options;
  int port = 8080;
  bool verbose = false;
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--server", server,
                 "the server whose recordings --data-dir holds and that commands go to");
  app.add_flag("--loopback", loopback, "DDS on this host only (the server's --loopback)");
  app.add_option("--pattern", pattern, "key expression of everything the gateway serves");
  app.add_option("--qos-file", qos_file, "Fast DDS XML profiles");
  app.add_option("--security-dir", security_dir, "DDS Security identity folder (docs/security.md)")
      ->envname("PARASIM_SECURITY_DIR");
  app.add_option("--listen", options.listen_address, "address to listen on");
  app.add_option("--port", port, "HTTP and WebSocket port (0: any free one)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--www", options.www_dir, "folder of static files to serve (the Open MCT app)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--data-dir", options.data_dir,
                 "the server's data directory (its recordings), for history");
  app.add_option("--missions-dir", missions_dir, "mission files for the dictionary");
  app.add_flag("--allow-commands", options.allow_commands,
               "accept commands from displays (off by default)");
  app.add_option("--export-dictionary", export_file,
                 "write the telemetry dictionary to FILE ('-': stdout) and exit");
  // Limits of 0 (or a negative number, which CLI11 would wrap to a huge unsigned one) would
  // serve no one or bound nothing: each must be a finite number greater than 0.
  app.add_option("--max-connections", options.max_connections, "WebSocket connections at most")
      ->check(parasim::cli::kPositive);
  app.add_option("--max-message-bytes", options.max_message_bytes,
                 "largest request answered (larger: an error reply)")
      ->check(parasim::cli::kPositive);
  app.add_option("--max-queue-bytes", options.max_queue_bytes,
                 "replies held for a client that does not read; beyond, it is closed")
      ->check(parasim::cli::kPositive);
  app.add_option("--history-samples", hub_options.history_samples,
                 "recent states kept in memory per session")
      ->check(parasim::cli::kPositive);
  app.add_option("--max-rate", options.max_rate_hz, "highest rate a subscription may ask (Hz)")
      ->check(parasim::cli::kPositive);
  app.add_option("--idle-timeout", options.idle_timeout_s,
                 "seconds without a frame from a client (pings are sent) before it is closed")
      ->check(parasim::cli::kPositive);
  app.add_flag("--verbose", verbose, "Fast DDS warnings on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // The programs' exit codes (docs/clients.md): 2 for bad usage, not CLI11's own numbers.
    return app.exit(e) == 0 ? tools::kExitOk : tools::kExitUsage;
  }
  if (!options.data_dir.empty() && !std::filesystem::is_directory(options.data_dir)) {
    // Not an error: the server makes its data directory when it starts, maybe after this.
    std::fprintf(stderr,
                 "parasim-gateway: warning: --data-dir %s is not a folder (yet): no history "
                 "from recordings until it is\n",
                 options.data_dir.c_str());
  }
  options.server_id = server;
  options.port = static_cast<unsigned short>(port);

  parasim::StatusOr<parasim::gateway::IdlModule> idl = gateway::ParseIdl(gateway::EmbeddedIdl());
  if (!idl.ok()) {
    std::fprintf(stderr, "parasim-gateway: %s\n", idl.status().ToString().c_str());
    return tools::kExitUsage;
  }
  auto missions = gateway::ReadMissionsDir(missions_dir);
  if (!missions.ok()) {
    std::fprintf(stderr, "parasim-gateway: %s\n", missions.status().ToString().c_str());
    return tools::kExitUsage;
  }
  auto dictionary = gateway::BuildDictionary(*idl, *missions);
  if (!dictionary.ok()) {
    std::fprintf(stderr, "parasim-gateway: %s\n", dictionary.status().ToString().c_str());
    return tools::kExitUsage;
  }
  if (!export_file.empty()) {
    const std::string text = gateway::DictionaryJson(*dictionary, 2) + "\n";
    if (export_file == "-") {
      std::fwrite(text.data(), 1, text.size(), stdout);
      return tools::kExitOk;
    }
    std::ofstream out(export_file, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.flush()) {
      std::fprintf(stderr, "parasim-gateway: cannot write %s\n", export_file.c_str());
      return tools::kExitUsage;
    }
    std::printf("parasim-gateway: dictionary of %zu points written to %s\n",
                dictionary->points.size(), export_file.c_str());
    return tools::kExitOk;
  }

  client::SetDdsLogging(verbose ? client::DdsLogging::kWarnings : client::DdsLogging::kErrors);
  auto hub = std::make_shared<gateway::Hub>(hub_options);
  std::unique_ptr<client::Client> dds;
  try {
    // Its flags keep their own names and help (docs/gateway.md); the options are the tools'.
    tools::ConnectionFlags connection;
    connection.domain = domain;
    connection.server = server;
    connection.loopback = loopback;
    connection.qos_file = qos_file;
    connection.security_dir = security_dir;
    dds = std::make_unique<client::Client>(
        tools::ClientOptionsFor(connection, client::DefaultClientId("gateway")));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parasim-gateway: DDS: %s\n", e.what());
    return tools::kExitNoServer;
  }
  // One subscription for everything served: the servers' writers filter by the pattern, the
  // Hub keeps the latest values; browsers' subscriptions are read from the Hub.
  client::SubscriptionCallbacks cb;
  cb.on_state = [hub](const client::StateSample& s) { hub->OnState(s); };
  cb.on_event = [hub](const client::EventSample& e) { hub->OnEvent(e); };
  cb.on_info = [hub](const client::SessionInfoSample& i) { hub->OnInfo(i); };
  cb.on_server_info = [hub](const client::ServerInfoSample& s) { hub->OnServerInfo(s); };
  cb.on_session_gone = [hub](const client::SessionGone& g) { hub->OnSessionGone(g); };
  client::SubscribeOptions so;
  so.state_history_depth = 64;  // the recent history wants every streamed sample
  auto sub = dds->Subscribe(pattern, cb, so);
  if (!sub.ok()) {
    std::fprintf(stderr, "parasim-gateway: %s\n", sub.status().ToString().c_str());
    return tools::ExitCodeFor(sub.status());
  }

  std::unique_ptr<gateway::Gateway> gw;
  try {
    gw = std::make_unique<gateway::Gateway>(
        options, std::make_shared<const gateway::Dictionary>(std::move(*dictionary)), hub,
        dds.get());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parasim-gateway: cannot listen on %s:%d: %s\n",
                 options.listen_address.c_str(), port, e.what());
    return tools::kExitUsage;
  }
  g_gateway = gw.get();
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::printf(
      "parasim-gateway: listening on http://%s:%u/ (WebSocket /ws), pattern %s, domain %d%s\n",
      options.listen_address.c_str(), gw->port(), pattern.c_str(), domain,
      options.allow_commands ? ", commands allowed" : "");
  std::fflush(stdout);
  gw->Run();
  g_gateway = nullptr;
  gw.reset();
  sub.value().Stop();
  std::printf("parasim-gateway: stopped\n");
  return tools::kExitOk;
}
