// The flags by which parasim-ctl, parasim-monitor, parasim-lockstep and flight_computer find
// their server (--domain, --server, --loopback, --qos-file, --security-dir, --verbose): one set of
// names, help texts and checks, and one way from them to the client library's options.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "parasim/client/parasim_client.h"

namespace parasim::tools {

struct ConnectionFlags {
  int domain = 0;
  std::string server = "local";
  bool loopback = false;
  std::string qos_file;
  std::string security_dir;
  bool verbose = false;
};

/// Declares the flags on `app`, in a group of their own ("Connection" in --help), bound to
/// `*flags` (which must outlive the parse). A --domain outside 0..232 is a usage error that
/// names the flag and the range.
void AddConnectionFlags(CLI::App* app, ConnectionFlags* flags);

/// Fast DDS' own log on stderr: errors only, warnings too with --verbose.
void SetDdsLoggingFor(const ConnectionFlags& flags);

/// The client library's options for these flags: the security files from --security-dir or
/// else $PARASIM_SECURITY_DIR (SecurityFilesForTool), and `client_id`.
client::ClientOptions ClientOptionsFor(const ConnectionFlags& flags, std::string client_id);

}  // namespace parasim::tools
