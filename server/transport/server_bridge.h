// The server's side of DDS: publishes every session's state, events and info and the server's
// ServerInfo, and serves the command topic (docs/protocol.md). It implements the session
// manager's sink; the session layer never sees DDS.
//
// Threads: the manager's scheduler threads call the sink (writes are thread-safe in Fast DDS;
// the session table has its own lock); the command reader's listener, on Fast DDS'
// receive thread, takes each command, checks it and submits it to the manager, whose worker
// writes the reply when the command completes (refusals are answered at once).
//
// This header includes no Fast DDS headers (pimpl), so the server's main stays cheap to build.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common/security_files.h"
#include "session/session_manager.h"
#include "transport/security.h"

namespace parasim::transport {

struct ServerBridgeOptions {
  std::string server_id = "local";
  int domain_id = 0;
  bool loopback_only = false;  ///< the loopback participant profile (tests, one host)
  std::string qos_file;        ///< empty: the default QoS file
  std::string version;
  /// DDS Security (docs/security.md); all empty: off. With it on, each command's sender is known
  /// by its authenticated identity: a client in the hil role commands only the sessions its
  /// identity created, one in the monitor role none (PERMISSION_DENIED).
  SecurityFiles security;
  SecurityLog security_log;  ///< peers authenticated and refused
  /// The discovery probe (discovery_probes_passed): every this many seconds a participant of
  /// the server's own kind is created and the server waits for its discovery of it; 0: none.
  /// With probes, Fast DDS' intraprocess delivery is off in the whole process
  /// (Participant::TurnOffIntraprocessDelivery).
  double discovery_probe_period_s = 0;
};

class ServerBridge : public session::ManagerSink {
 public:
  /// Creates the participant, topics, the server's writers and the command reader. Throws
  /// DdsError (transport/dds_error.h) if DDS cannot be set up.
  explicit ServerBridge(const ServerBridgeOptions& options);
  ~ServerBridge() override;

  /// Serves commands on `manager` until Stop (attaches the command reader's listener).
  void Serve(session::SessionManager* manager);
  /// Detaches the listener (no command is taken after it returns), disposes nothing (sessions
  /// stay as they are), idempotent.
  void Stop();
  /// Republishes ServerInfo (session count changed).
  void PublishServerInfo();
  /// How many discovery probes the server's participant discovered. A probe is a participant
  /// of the server's profile and identity, made for the purpose, that lives until the server
  /// discovered it (or the probe period passed): Fast DDS 2.9 can deadlock the thread that
  /// processes discovery while every other thread goes on (docs/transport.md, "Known faults"),
  /// and then no client discovers the server again; the count then stops. Probes start with
  /// Serve, one at a time.
  uint64_t discovery_probes_passed() const;

  // session::ManagerSink
  void OnState(const std::string& session_id, uint32_t run,
               const std::vector<std::string>& parachutes, const sim::Sample& sample, uint64_t seq,
               int64_t wall_time_ns) override;
  void OnEvent(const session::SessionInfoView& info, const session::SessionEvent& event,
               int64_t wall_time_ns) override;
  void OnInfo(const session::SessionInfoView& info, int64_t wall_time_ns) override;
  void OnDeleted(const std::string& session_id, int64_t wall_time_ns) override;
  /// Writes the pending state frame (idl::StateFrame) unless it can wait for more states: it is
  /// younger than the frames' linger and this thread wakes again within it.
  void OnIdle(int64_t wait_ns) override;
  void OnSensor(const std::string& session_id, const session::SensorSample& sample,
                int64_t wall_time_ns) override;
  void OnCampaignProgress(const session::CampaignProgressView& progress,
                          int64_t wall_time_ns) override;

  /// Passes of the liveliness loop so far (about two a second while the transport works; see
  /// app/wedge_watch.h).
  uint64_t liveliness_passes() const;
  long commands_served() const;
  /// Sessions whose instances the stream writers hold: the live ones and the deleted ones whose
  /// catalog instance is still registered (for a grace of 2 s after the DELETE).
  size_t session_publishers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace parasim::transport
