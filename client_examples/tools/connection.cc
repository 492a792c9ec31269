#include "tools/connection.h"

#include <utility>

#include "tools/format.h"

namespace parasim::tools {

void AddConnectionFlags(CLI::App* app, ConnectionFlags* flags) {
  CLI::Option_group* group = app->add_option_group("Connection", "Which server, and how");
  group->add_option("--domain,-d", flags->domain, "DDS domain id")
      ->capture_default_str()
      ->check(CLI::Range(0, client::kMaxDomainId));
  group->add_option("--server,-s", flags->server, "Server id (keys parasim/<id>/...)")
      ->capture_default_str();
  group->add_flag("--loopback", flags->loopback,
                  "Use the loopback participant profile (this host only; give it to the server "
                  "too)");
  group->add_option("--qos-file", flags->qos_file,
                    "Fast DDS XML profiles (default: $PARASIM_QOS_FILE)");
  group->add_option("--security-dir", flags->security_dir, kSecurityDirHelp);
  group->add_flag("--verbose,-v", flags->verbose, "Show Fast DDS' warnings on stderr");
}

void SetDdsLoggingFor(const ConnectionFlags& flags) {
  client::SetDdsLogging(flags.verbose ? client::DdsLogging::kWarnings
                                      : client::DdsLogging::kErrors);
}

client::ClientOptions ClientOptionsFor(const ConnectionFlags& flags, std::string client_id) {
  client::ClientOptions options;
  options.domain_id = flags.domain;
  options.server_id = flags.server;
  options.loopback_only = flags.loopback;
  options.qos_file = flags.qos_file;
  options.security = SecurityFilesForTool(flags.security_dir);
  options.client_id = std::move(client_id);
  return options;
}

}  // namespace parasim::tools
