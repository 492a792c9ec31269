// parasim client library: drive parasim servers and read their streams over DDS without seeing DDS.
//
// This header is plain C++17: no Fast DDS header, no generated IDL type. The structs below mirror
// the types of idl/parasim.idl field by field (same names, same SI-unit suffixes, same enumerator
// order); client_examples/client/idl_conversions.cc is the one place that converts between them.
//
// Addressing follows docs/transport.md: Zenoh-style key expressions over
//   parasim/<server_id>/<session_id>/{state,events,info}   parasim/<server_id>/server
// with Zenoh's semantics exactly ('*' one level, '**' any number of levels, zero included):
// readers are created in the servers' DDS partitions ReaderPartitions(pattern) gives (which may
// accept more, Fast DDS matches partitions with fnmatch), read through a key-expression content
// filter that the servers' writers evaluate when the pattern wants only some sessions, and every
// sample is checked with Matches() against the key rebuilt from its own key fields before it is
// delivered.
//
// Commands follow docs/protocol.md: a Command with a fresh request_id "<client_id>-<n>", written
// only once the client's reply reader is matched with a reply writer of the server, and exactly
// one Reply with the same request_id.
//
// Threads (the contract; docs/clients.md has the picture). A Client owns three threads and no
// more, however many subscriptions it has:
//   - its own WaitSet thread: replies, matches, the ServerInfo watch, CallAsync deadlines;
//   - the intake thread: one WaitSet over the readers of every Subscription; it takes each sample
//     as it arrives, filters it and puts it in its pull handler or its subscription's callback
//     queue. It never runs application code, so a slow callback does not hold DDS up;
//   - the dispatch thread: every callback of the Client runs there, one at a time, in arrival
//     order per subscription: SubscriptionCallbacks of all subscriptions, CallAsync's on_done and
//     OnServerLost's callbacks. Nothing runs in a Fast DDS listener.
// Client methods may be called from any thread, callbacks included: a callback may Call (it then
// holds the other callbacks up for the round trip; CallAsync does not), CallAsync, Subscribe, Get,
// and Stop or destroy any Subscription, its own included. Stop from another thread waits for a
// callback of that subscription that is running to return; after Stop no callback of it starts.
// A busy callback does not make its queue grow: each key (server, session, stream) holds at most
// the reader's history depth (state: SubscribeOptions::state_history_depth, events 32, info 1),
// the oldest is dropped and counted (SubscriptionStats::dropped). An exception thrown by a
// callback is reported on stderr and the dispatch thread goes on. Destroying the Client stops the
// three threads: callbacks not yet started are dropped, except CallAsync's, which all run (those
// still waiting with CANCELLED) before the destructor returns; it must not be called from a
// callback (that aborts with a message). Pull handlers are polled from any thread.
//
// Errors: Subscribe, Get and Call return INVALID_ARGUMENT for a bad key expression or request
// (the message says what is wrong), UNAVAILABLE when no server answered discovery in time and
// DEADLINE_EXCEEDED when a server was found but did not reply in time. A reply with an error code
// is not an error of Call: Call succeeds and ReplyResult::code says what the server answered.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/protocol.h"
#include "common/security_files.h"
#include "common/status.h"

namespace parasim::client {

// ---------------------------------------------------------------------------------------------
// Enumerations: the protocol's (common/protocol.h), the same types the server uses, each with the
// enumerators of idl/parasim.idl in its order.

using protocol::ClockMode;
using protocol::CommandKind;
using protocol::EventKind;
using protocol::ParachuteStatus;
using protocol::SessionStatus;
using protocol::UntilKind;

/// The streams a Subscription or Get reads (the last level of a key expression).
enum class Stream { kState, kEvents, kInfo, kServerInfo };

/// The IDL enumerator names: "OPEN", "LOCKSTEP", "RUNNING", "PARACHUTE_DEPLOYED", "RUN_UNTIL",
/// "UNTIL_ALTITUDE"; for Stream the key level: "state", "events", "info", "server".
const char* ToString(ParachuteStatus value);
const char* ToString(ClockMode value);
const char* ToString(SessionStatus value);
const char* ToString(EventKind value);
const char* ToString(CommandKind value);
const char* ToString(UntilKind value);
const char* ToString(Stream value);

/// "realtime" / "real_time" / "REAL_TIME", "afap" / "as_fast_as_possible", "lockstep" (any case).
std::optional<ClockMode> ParseClockMode(std::string_view text);

// ---------------------------------------------------------------------------------------------
// Samples (idl/parasim.idl has the meaning, unit and frame of every field).

struct ParachuteState {
  std::string name;  // parachute name from the mission file
  int stage = -1;    // reefing stage, 0 = first; -1 before deployment
  ParachuteStatus status = ParachuteStatus::kStowed;
  double drag_area_m2 = 0;   // current C_D * S
  double drag_N = 0;         // aerodynamic drag on the canopy
  double riser_force_N = 0;  // riser tension at the vehicle attachment
  // The canopy's own attitude: SM2 sessions only, 0 in SM1 sessions and while STOWED.
  // Canopy frame C: x axis from the apex to the confluence point of the suspension lines.
  double canopy_alpha_deg = 0;  // total angle of attack of the canopy, [0, 180]
  double canopy_roll_deg = 0;   // 3-2-1 Euler angles, NED -> canopy frame C
  double canopy_pitch_deg = 0;
  double canopy_yaw_deg = 0;
  double bridle_force_N = 0;  // sum of the bridle tensions
};

/// parasim/<server_id>/<session_id>/state
struct StateSample {
  std::string server_id;
  std::string session_id;
  std::uint32_t run = 0;  // the session's run: higher after a RESET, or a DELETE and CREATE
  std::uint64_t seq = 0;  // per-session, from 1 at CREATE; (run, seq) orders the samples
  double sim_time_s = 0;
  std::int64_t wall_time_ns = 0;  // when the server produced it, ns since the Unix epoch
  double north_m = 0;             // NED position of the mission origin...
  double east_m = 0;
  double altitude_m = 0;  // ...except altitude, positive up, above mean sea level
  double v_north_m_s = 0;
  double v_east_m_s = 0;
  double v_down_m_s = 0;
  double airspeed_m_s = 0;
  double e0 = 1, e1 = 0, e2 = 0, e3 = 0;  // unit quaternion NED -> body, scalar first
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
  double p_deg_s = 0, q_deg_s = 0, r_deg_s = 0;  // body rates
  double alpha_deg = 0;
  double beta_deg = 0;
  double flight_path_deg = 0;
  double load_factor_g = 0;
  std::vector<ParachuteState> parachutes;  // at most 8

  /// "parasim/<server_id>/<session_id>/state"
  std::string key_expr() const;
};

/// parasim/<server_id>/<session_id>/events
struct EventSample {
  std::string server_id;
  std::string session_id;
  std::uint32_t run = 0;
  std::uint64_t seq = 0;
  double sim_time_s = 0;
  std::int64_t wall_time_ns = 0;
  std::string name;  // e.g. "drogue_deploy"
  EventKind kind = EventKind::kTimelineEvent;
  std::string parachute_name;  // empty if none
  double altitude_m = 0;
  double airspeed_m_s = 0;
  double load_factor_g = 0;
  double riser_force_N = 0;
  std::string message;

  std::string key_expr() const;
};

/// parasim/<server_id>/<session_id>/info
struct SessionInfoSample {
  std::string server_id;
  std::string session_id;
  std::uint32_t run = 0;
  std::uint64_t seq = 0;
  double sim_time_s = 0;
  std::int64_t wall_time_ns = 0;
  std::string mission_name;
  std::string model;
  ClockMode clock_mode = ClockMode::kRealTime;
  double time_scale = 1;
  SessionStatus status = SessionStatus::kCreated;
  std::string fault_reason;  // empty unless kFaulted
  double stream_rate_hz = 0;
  std::int64_t created_wall_time_ns = 0;
  std::string key_expr_prefix;  // "parasim/<server_id>/<session_id>"

  std::string key_expr() const;
};

/// parasim/<server_id>/server
struct ServerInfoSample {
  std::string server_id;
  std::uint64_t seq = 0;
  std::int64_t wall_time_ns = 0;
  std::string version;
  std::int64_t start_wall_time_ns = 0;
  std::uint32_t session_count = 0;
  std::uint32_t max_sessions = 0;
  double max_stream_rate_hz = 0;
  double max_time_scale = 0;
  std::uint32_t max_mission_yaml_bytes = 0;
  std::string key_expr_prefix;  // "parasim/<server_id>"

  std::string key_expr() const;
};

// ---------------------------------------------------------------------------------------------
// Commands and replies (docs/protocol.md). request_id, client_id, server_id and wall_time_ns of
// the wire Command are filled in by Client::Call.

struct CommandRequest {
  CommandKind kind = CommandKind::kList;
  std::string session_id;  // empty for CREATE (the server chooses) and LIST
  // CREATE
  std::string mission_name;  // a mission of the server, or the name of mission_yaml
  std::string mission_yaml;  // a whole mission file; empty to use mission_name
  std::string model;         // "sm1"; empty = sm1
  ClockMode clock_mode = ClockMode::kRealTime;
  double time_scale = 0;      // 0.1..100, 0 = 1
  double stream_rate_hz = 0;  // 0 = server default
  // STEP
  std::uint32_t step_samples = 0;  // output samples, or 0 to use step_duration_s
  double step_duration_s = 0;
  // RUN_UNTIL
  UntilKind until_kind = UntilKind::kSimTime;
  double until_sim_time_s = 0;
  double until_altitude_m = 0;
  std::string until_event;
  // DEPLOY, DISREEF, RELEASE, CUT_BRIDLE
  std::string parachute_name;
  std::uint16_t bridle_count = 0;
  // SET
  std::string set_key;
  std::string set_value;
  // RESTORE (with session_id, and optionally mission_name or mission_yaml)
  std::uint32_t restore_run = 0;  // the run whose latest checkpoint to restore; 0: the run an
                                  // OFFERED session_id offers
  // FIRE
  std::string pyro_channel;  // a channel of the session's mission (`pyros`)
  // CREATE of a campaign session (docs/campaign.md, "In the server")
  std::string campaign_yaml;  // a whole campaign file; its paths relative to the server's
                              // missions folder
};

/// The server's answer to one command.
struct ReplyResult {
  std::string request_id;
  std::string client_id;
  std::string server_id;
  std::string session_id;  // the session concerned (the new one for CREATE)
  std::int64_t wall_time_ns = 0;
  StatusCode code = StatusCode::kOk;  // as the server answered it
  std::string message;  // for OK empty or a note (a FIRE repeated), else what failed and the fix
  std::optional<StateSample> result_state;  // STEP, RUN_UNTIL, PAUSE, GET, DEPLOY...
  std::vector<SessionInfoSample> sessions;  // LIST: all; CREATE, GET, START...: the one concerned

  bool ok() const { return code == StatusCode::kOk; }
  /// code and message as a Status.
  Status status() const { return Status(code, message); }
  /// Measured by the client: from writing the command to taking the reply.
  std::chrono::nanoseconds round_trip{0};
};

// ---------------------------------------------------------------------------------------------
// Subscriptions

/// An info instance went away: the session was deleted (disposed == true), or no writer is left
/// for it (the server stopped or its participant lease expired).
struct SessionGone {
  std::string server_id;
  std::string session_id;
  bool disposed = false;
};

/// A writer whose samples this subscription received stopped asserting its liveliness within its
/// lease (a killed or hung server), or recovered (alive == true).
struct WriterLiveliness {
  std::string server_id;   // of the writer's last sample; empty if it never sent one
  std::string session_id;  // empty for a ServerInfo writer
  Stream stream = Stream::kState;
  bool alive = false;
};

/// Each callback is optional; a stream is read only if its callback is set (or it is pulled, see
/// PullStreams) and the key expression can match a key of that stream (TopicMayMatch). Called on
/// the Client's dispatch thread.
struct SubscriptionCallbacks {
  std::function<void(const StateSample&)> on_state;
  std::function<void(const EventSample&)> on_event;
  std::function<void(const SessionInfoSample&)> on_info;
  std::function<void(const ServerInfoSample&)> on_server_info;
  /// Only with the info stream read (on_info set or info pulled): a session's info instance was
  /// disposed or lost its writers.
  std::function<void(const SessionGone&)> on_session_gone;
  std::function<void(const WriterLiveliness&)> on_liveliness;
};

/// How a pulled stream holds its samples until the application takes them.
struct PullOptions {
  enum class Mode {
    /// The newest sample of each key (server, session, stream) and nothing else: a new sample
    /// replaces the one before it, taken or not, so the handler never backs up however rarely
    /// it is polled. TryPop gives each key's newest sample once per update; Latest peeks. A
    /// display's mode.
    kLatest,
    /// The last `capacity` samples of all keys together, oldest first; a sample arriving when it
    /// is full pushes the oldest out, which is counted (dropped()). For a consumer that must see
    /// every sample (a logger, a rig) and wants to know when it could not.
    kFifo,
  };
  Mode mode = Mode::kLatest;
  std::size_t capacity = 256;  // kFifo only; at least 1

  static PullOptions Latest() { return PullOptions{}; }
  static PullOptions Fifo(std::size_t capacity) { return PullOptions{Mode::kFifo, capacity}; }
};

/// The streams a subscription pulls instead of calling back, each optional. A stream may be
/// pulled or called back, not both.
struct PullStreams {
  std::optional<PullOptions> state;
  std::optional<PullOptions> events;
  std::optional<PullOptions> info;
  std::optional<PullOptions> server_info;

  /// One stream pulled: Subscribe(key, PullStreams::State()), ...::Events(PullOptions::Fifo(64)).
  static PullStreams State(PullOptions o = {}) { return With(&PullStreams::state, o); }
  static PullStreams Events(PullOptions o = {}) { return With(&PullStreams::events, o); }
  static PullStreams Info(PullOptions o = {}) { return With(&PullStreams::info, o); }
  static PullStreams ServerInfo(PullOptions o = {}) { return With(&PullStreams::server_info, o); }

 private:
  static PullStreams With(std::optional<PullOptions> PullStreams::*member, PullOptions o) {
    PullStreams p;
    p.*member = o;
    return p;
  }
};

/// The application's end of a pulled stream (Subscription::states(), events(), infos(),
/// server_infos()). A cheap handle: copies share the same samples, every method is thread-safe
/// and never blocks on DDS. The subscription's intake fills it; the handler keeps what it holds
/// after the subscription stopped (active() false), and a default-constructed one is empty.
/// A key is a sample's key_expr(), e.g. "parasim/local/s1/state". A key whose DDS instance goes
/// away (disposed: a deleted session; or no live writer left: a server gone) leaves Latest at
/// once, until a new sample of it arrives; in kFifo mode the samples of it already held stay.
template <typename Sample>
class PullHandler {
 public:
  PullHandler() = default;

  /// Takes the next sample, if there is one. kFifo: the oldest held. kLatest: the newest sample
  /// of the key whose update has waited longest; a key updated again before it was taken is
  /// given once, with its newest sample.
  std::optional<Sample> TryPop();
  /// TryPop, waiting up to `timeout` for a sample to arrive; nothing after the timeout, or at
  /// once when the subscription has stopped and nothing is held.
  std::optional<Sample> PopFor(std::chrono::milliseconds timeout);
  /// The newest sample received of `key` (taken or not), if its instance is live.
  std::optional<Sample> Latest(std::string_view key) const;
  /// The newest sample of every live key, in key order.
  std::vector<Sample> LatestAll() const;

  /// Samples TryPop would give now (kLatest: keys updated since they were last taken).
  std::size_t size() const;
  /// Samples the subscription put in, and of those the ones that left without being taken:
  /// kFifo pushed out at capacity; kLatest superseded by a newer sample of their key.
  std::uint64_t pushed() const;
  std::uint64_t dropped() const;
  /// True while its subscription fills it.
  bool active() const;
  PullOptions options() const;

  struct Impl;
  explicit PullHandler(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

 private:
  std::shared_ptr<Impl> impl_;
};

extern template class PullHandler<StateSample>;
extern template class PullHandler<EventSample>;
extern template class PullHandler<SessionInfoSample>;
extern template class PullHandler<ServerInfoSample>;

struct SubscribeOptions {
  /// Read the state stream best effort and volatile (live only: no repairs, no latest value on
  /// join; profile parasim.state.reader.best_effort). Default: reliable, transient-local.
  bool best_effort_state = false;
  /// Samples of each session's state held for a callback that has not taken them yet (keep-last
  /// N, in the DDS reader and in the subscription's callback queue). 1, the default, is a
  /// display's "newest value": a busy callback skips samples (counted in stats().dropped). A
  /// consumer that must see every sample at a high stream rate asks for more (e.g. 64), whether
  /// it is called back or pulls with PullOptions::Fifo.
  int state_history_depth = 1;
  /// Per-subscription rate limit of the state stream (Hz of simulated time, per session): a
  /// display that wants 5 Hz of a 50 Hz session gets every 10th sample. 0: every sample. Done in
  /// this client, so that each subscriber chooses its own rate and the session's stream (and
  /// its recording) stay at full rate for the others; on one host the extra samples cost a
  /// shared-memory copy each. Applies to callbacks and pull handlers alike.
  double max_state_rate_hz = 0;
  /// Read the state stream in the servers' frames (idl::StateFrame, docs/transport.md "State
  /// frames"): each server sends the states of all its sessions that one pass of its scheduler
  /// produced as one message, and this client keeps those the key expression matches. For a
  /// display of hundreds of sessions: one message per pass instead of one per sample, which is
  /// what lets one display follow 500 sessions at 50 Hz. Live only, like best_effort_state: no
  /// latest value on join (Client::Get or a second subscription gives it) and no "session gone"
  /// from the state stream (the info stream's on_session_gone still comes). The samples and their
  /// order are those of the state topic; state_history_depth bounds the callback queue per
  /// session. A server without frames (before this option existed) sends this client nothing.
  bool state_frames = false;
};

/// Counters of one subscription (for tests and diagnostics).
struct SubscriptionStats {
  std::uint64_t received = 0;        // valid samples DDS delivered (partition and key filter)
  std::uint64_t delivered = 0;       // of those, the ones Matches() accepted (for a callback or
                                     // a pull handler; before max_state_rate_hz)
  std::uint64_t filtered = 0;        // received - delivered: what the partitions and the
                                     // writers' filter let through and Matches() refused
  std::uint64_t dropped = 0;         // delivered but superseded before a callback or a TryPop
                                     // took them (callback queue bound, pull handlers' dropped())
  std::int32_t matched_writers = 0;  // writers currently matched, over all readers
};

class Client;
class SensorReader;
class CampaignProgressReader;

/// A live subscription. Stops (its readers leave the intake and are deleted, its pull handlers
/// become inactive) when destroyed or on Stop(). Movable; a default-constructed Subscription is
/// inactive.
class Subscription {
 public:
  Subscription();
  ~Subscription();
  Subscription(Subscription&&) noexcept;
  Subscription& operator=(Subscription&&) noexcept;
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;

  /// Stops delivery and deletes the readers. Idempotent. May be called from any callback, this
  /// subscription's own included; from another thread it waits for a running callback of this
  /// subscription to return.
  void Stop();
  bool active() const;
  /// The key expression subscribed to.
  const std::string& key_expr() const;
  /// The streams a reader was created for.
  std::vector<Stream> streams() const;
  /// The DDS partitions the readers were created in (ReaderPartitions of the expression: the
  /// servers' partitions, e.g. "parasim/local").
  std::vector<std::string> partitions() const;
  SubscriptionStats stats() const;

  /// The pull handlers of the pulled streams; an empty, inactive handler for a stream that is not
  /// pulled (or has no reader: see streams()).
  PullHandler<StateSample> states() const;
  PullHandler<EventSample> events() const;
  PullHandler<SessionInfoSample> infos() const;
  PullHandler<ServerInfoSample> server_infos() const;

  struct Impl;

 private:
  friend class Client;
  explicit Subscription(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
};

// ---------------------------------------------------------------------------------------------
// Client

/// "<prefix>-<host>-<pid>", reduced to the key-expression alphabet [A-Za-z0-9_.-] (any other
/// character becomes '-') and to at most kMaxClientIdLength characters.
std::string DefaultClientId(std::string_view prefix = "client");

/// A request id is "<client_id>-<n>" and must fit the IDL's string<64>.
inline constexpr std::size_t kMaxClientIdLength = 44;

/// The largest DDS domain id (UDP port arithmetic caps it); a Client refuses any other.
inline constexpr int kMaxDomainId = 232;

struct ClientOptions {
  int domain_id = 0;                // DDS domain, 0..kMaxDomainId
  std::string server_id = "local";  // the server Call, the wrappers and OnServerLost address
  std::string client_id;            // empty: DefaultClientId()
  /// Use the loopback participant profile (unicast discovery via 127.0.0.1, UDP on 127.0.0.1
  /// only; nothing leaves the host). Default: the network profile (multicast discovery).
  bool loopback_only = false;
  /// Fast DDS XML profiles; empty: $PARASIM_QOS_FILE, else the source tree's
  /// config/qos/parasim_qos.xml.
  std::string qos_file;
  /// Participant name shown in discovery tools; empty: "parasim-client <client_id>".
  std::string participant_name;
  /// The timeout of every call that is not given one (Call, the wrappers, Get, WaitForServer).
  std::chrono::milliseconds default_timeout{5000};
  /// DDS Security (docs/security.md): this client's identity, the CAs and the signed documents
  /// (SecurityFilesInDir(dir) reads a folder of scripts/make-security-demo.sh). All empty (the
  /// default): off. The constructor throws std::invalid_argument if a file is missing, and
  /// transport errors if DDS Security refuses the client's own files (an expired certificate).
  /// A client whose permissions grant no command writer (the monitor role) still subscribes;
  /// its Call, CallAsync and WaitForServer return PERMISSION_DENIED.
  SecurityFiles security;
  /// The receive buffer of the client's UDP sockets in bytes (capped by the kernel's
  /// net.core.rmem_max); 0: the system's default. A display subscribed to hundreds of sessions
  /// wants a few MiB (4 << 20), or its socket overflows whenever it is descheduled for a few
  /// milliseconds; a client that sends commands in floods should keep the default
  /// (docs/transport.md).
  uint32_t receive_buffer_bytes = 0;
};

/// A server that Get asked and that did not answer in time, or answered with an error.
struct UnansweredServer {
  std::string server_id;
  std::string reason;  // the Status message of the failed LIST or GET
};

/// Latest values of every instance matching a key expression (Client::Get).
struct GetResult {
  std::vector<StateSample> states;          // one per live session: the server's GET answer
  std::vector<EventSample> events;          // the events the servers still hold (their last 32
                                            // per session, transient-local), oldest first
  std::vector<SessionInfoSample> sessions;  // one per live session: the server's LIST answer
  std::vector<ServerInfoSample> servers;    // one per server found
  /// True if at least one server was found and every server found answered every command in
  /// time: states and sessions are then exactly the server's live sessions that match.
  bool complete = false;
  /// The servers found that answered no (or an error to a) LIST or GET within the timeout.
  std::vector<UnansweredServer> unanswered;
  /// Servers whose keys can match the expression and that were found and asked, in id order.
  std::vector<std::string> servers_asked;
  /// Writers of the ServerInfo and event readers matched, and the time Get took.
  int matched_writers = 0;
  std::chrono::milliseconds elapsed{0};
  bool empty() const {
    return states.empty() && events.empty() && sessions.empty() && servers.empty();
  }
};

/// The server watched by OnServerLost stopped: its ServerInfo writer lost liveliness (no
/// assertion within its lease: killed, hung, cut off) or went away (shut down; participant lease
/// expired).
struct ServerLost {
  std::string server_id;
  std::string reason;
};

/// What CREATE takes (docs/protocol.md).
struct CreateRequest {
  std::string session_id;  // empty: the server chooses s1, s2...
  std::string mission_name;
  std::string mission_yaml;
  std::string model;
  ClockMode clock_mode = ClockMode::kRealTime;
  double time_scale = 0;
  double stream_rate_hz = 0;
  /// A campaign file's text: a campaign session (docs/campaign.md, "In the server"); then model
  /// (empty: the file's) overrides the file's and the mission and clock fields are unused.
  std::string campaign_yaml;
};

/// What RESTORE takes (docs/protocol.md, docs/checkpoints.md).
struct RestoreRequest {
  std::string session_id;         // the new session; or the OFFERED one to take back
  std::uint32_t restore_run = 0;  // the run whose checkpoint; 0: session_id's offer
  std::string mission_name;       // empty: the run's own mission file of the server
  std::string mission_yaml;       // or the whole mission (its fingerprint must be the run's)
};

inline constexpr std::chrono::milliseconds kDefaultTimeout{5000};
/// As a timeout argument: ClientOptions::default_timeout.
inline constexpr std::chrono::milliseconds kOptionsTimeout{-1};

/// Counters of the Client's reply readers (for tests and diagnostics).
struct ClientStats {
  std::uint64_t replies_received = 0;           // every valid Reply sample taken
  std::uint64_t replies_for_other_clients = 0;  // of those, with another client_id (filter: 0)
  std::uint64_t replies_unmatched = 0;          // of those, for no pending request (late, twice)
};

/// The Status of a call, whichever way it failed: the call's own (UNAVAILABLE, DEADLINE_EXCEEDED,
/// INVALID_ARGUMENT...) or, if the call went through, the server's reply code and message.
Status CallStatus(const StatusOr<ReplyResult>& result);

class Client {
 public:
  /// Creates the participant (loopback or network profile), the topics, the command writer, the
  /// reply reader and the ServerInfo reader of options.server_id, and the Client's WaitSet thread.
  /// Throws std::runtime_error (transport::DdsError) if Fast DDS refuses, std::invalid_argument
  /// if server_id or client_id is not a valid key-expression level or domain_id is outside
  /// 0..kMaxDomainId.
  explicit Client(ClientOptions options);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  /// The options in use (client_id filled in).
  const ClientOptions& options() const;

  /// Subscribes to `key_expr`. INVALID_ARGUMENT (KeyExpr::Parse's message) for a bad expression,
  /// if no stream is called back or pulled, if a stream is both, or for a bad option. An
  /// expression that can match no parasim key (e.g. "foo/**", or "*": every parasim key has at
  /// least three levels) gives a valid subscription that reads nothing (streams() empty), as in
  /// Zenoh. Callbacks run on the dispatch thread (see the threading contract above).
  StatusOr<Subscription> Subscribe(std::string_view key_expr, SubscriptionCallbacks callbacks,
                                   SubscribeOptions options = {});
  /// Subscribes with pull handlers (Subscription::states()...) instead of callbacks:
  ///   auto sub = client.Subscribe("parasim/local/*/state", PullStreams::State());
  ///   if (auto s = sub->states().PopFor(100ms)) ...
  StatusOr<Subscription> Subscribe(std::string_view key_expr, PullStreams pull,
                                   SubscribeOptions options = {});
  /// Both: the streams with a callback are called back, the pulled ones pulled.
  StatusOr<Subscription> Subscribe(std::string_view key_expr, SubscriptionCallbacks callbacks,
                                   PullStreams pull, SubscribeOptions options = {});

  /// The latest value of every instance matching `key_expr`, asked of the servers themselves:
  /// the servers whose keys can match (the one the expression names, else every server whose
  /// ServerInfo arrived before discovery went quiet for 150 ms) are sent LIST, and every live
  /// session whose state matches is sent GET. states and sessions are the servers' answers (a
  /// deleted session is in neither; a finished one is, with its last state); servers and events
  /// come from transient-local readers. `complete` says whether every server asked answered in
  /// time, `unanswered` which did not and why. Only a bad expression is an error.
  StatusOr<GetResult> Get(std::string_view key_expr,
                          std::chrono::milliseconds timeout = kOptionsTimeout);

  /// Sends one command to options().server_id and waits for its reply, `timeout` in all:
  /// UNAVAILABLE "no parasim server with id X on domain D" if the reply reader and the command
  /// writer are not both matched with the server in time ("... not yet matched ...", naming the
  /// half found, if one of them is), DEADLINE_EXCEEDED if the reply does not
  /// come in time, INVALID_ARGUMENT for a request that does not fit the wire type (an id that is
  /// not a key-expression level, a string longer than its IDL bound).
  StatusOr<ReplyResult> Call(const CommandRequest& request,
                             std::chrono::milliseconds timeout = kOptionsTimeout);

  /// Call to another server than options().server_id (a Get over several servers uses this).
  StatusOr<ReplyResult> CallServer(const std::string& server_id, const CommandRequest& request,
                                   std::chrono::milliseconds timeout = kOptionsTimeout);

  /// Call without blocking: the future holds what Call would have returned, with the same
  /// errors at the same deadline (UNAVAILABLE if the server was not matched in time,
  /// DEADLINE_EXCEEDED if its reply did not come), or CANCELLED if the Client is destroyed first.
  /// No thread is started: the command is written at once (or as soon as the server is matched),
  /// the Client's own thread hands over the reply or the timeout. Any number may be under way.
  std::future<StatusOr<ReplyResult>> CallAsync(const CommandRequest& request,
                                               std::chrono::milliseconds timeout = kOptionsTimeout);
  /// The same with a completion callback, called exactly once on the dispatch thread (never from
  /// this call, even for a request refused at once).
  void CallAsync(const CommandRequest& request, std::function<void(StatusOr<ReplyResult>)> on_done,
                 std::chrono::milliseconds timeout = kOptionsTimeout);

  /// Counters of the reply readers.
  ClientStats stats() const;

  /// Waits until a server with options().server_id is matched for commands (as Call does before
  /// it writes). UNAVAILABLE after `timeout`.
  Status WaitForServer(std::chrono::milliseconds timeout = kOptionsTimeout);

  // One wrapper per command of docs/protocol.md.
  StatusOr<ReplyResult> Create(const CreateRequest& request,
                               std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> Start(const std::string& session_id,
                              std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> Pause(const std::string& session_id,
                              std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> Resume(const std::string& session_id,
                               std::chrono::milliseconds timeout = kOptionsTimeout);
  /// STEP by `samples` output samples.
  StatusOr<ReplyResult> Step(const std::string& session_id, std::uint32_t samples,
                             std::chrono::milliseconds timeout = kOptionsTimeout);
  /// STEP by `duration_s` of simulated time.
  StatusOr<ReplyResult> StepFor(const std::string& session_id, double duration_s,
                                std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> RunUntilTime(const std::string& session_id, double sim_time_s,
                                     std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> RunUntilAltitude(const std::string& session_id, double altitude_m,
                                         std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> RunUntilEvent(const std::string& session_id, const std::string& event,
                                      std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> Deploy(const std::string& session_id, const std::string& parachute,
                               std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> Disreef(const std::string& session_id, const std::string& parachute,
                                std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> Release(const std::string& session_id, const std::string& parachute,
                                std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> CutBridle(const std::string& session_id, const std::string& parachute,
                                  std::uint16_t count,
                                  std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> Set(const std::string& session_id, const std::string& key,
                            const std::string& value,
                            std::chrono::milliseconds timeout = kOptionsTimeout);
  /// SET with a typed value, checked here against the protocol's ranges before anything is sent
  /// (INVALID_ARGUMENT names the setting and its range; no command is written): a time scale or
  /// stream rate that is not a finite number > 0, a wind whose components are not finite or
  /// whose speed is above 150 m/s (the protocol's bound; the wind holds at every altitude from
  /// now on). The time scale and stream rate ranges are the server's (config/server.yaml limits,
  /// by default 0.1..100 and up to 1000 Hz): outside them it answers INVALID_ARGUMENT naming
  /// them.
  StatusOr<ReplyResult> SetTimeScale(const std::string& session_id, double time_scale,
                                     std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> SetStreamRate(const std::string& session_id, double stream_rate_hz,
                                      std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> SetWind(const std::string& session_id, double north_m_s, double east_m_s,
                                std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> Reset(const std::string& session_id,
                              std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> Delete(const std::string& session_id,
                               std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> List(std::chrono::milliseconds timeout = kOptionsTimeout);
  StatusOr<ReplyResult> GetSession(const std::string& session_id,
                                   std::chrono::milliseconds timeout = kOptionsTimeout);
  /// CHECKPOINT: the session's checkpoint now, next to its recording; the reply's result_state
  /// is the checkpoint's sample, and its run the one RESTORE names (docs/checkpoints.md).
  StatusOr<ReplyResult> Checkpoint(const std::string& session_id,
                                   std::chrono::milliseconds timeout = kOptionsTimeout);
  /// RESTORE: a new session `request.session_id` (empty: the server chooses) from the latest
  /// checkpoint of run `request.restore_run`, or (restore_run 0) the OFFERED session
  /// request.session_id taken back; PAUSED at the checkpoint.
  StatusOr<ReplyResult> Restore(const RestoreRequest& request,
                                std::chrono::milliseconds timeout = kOptionsTimeout);
  /// FIRE: fires the pyro channel `channel` of the session's mission (docs/hil.md); its actions
  /// apply after the channel's delay, from the session's current simulated time. A channel
  /// fires once per run: a FIRE of one already fired is OK and fires nothing (its message says
  /// when it fired), so a FIRE whose reply was lost may be sent again.
  StatusOr<ReplyResult> Fire(const std::string& session_id, const std::string& channel,
                             std::chrono::milliseconds timeout = kOptionsTimeout);

  /// Watches options().server_id: `on_lost` is called once when its ServerInfo writer loses
  /// liveliness (lease 2 s in config/qos/parasim_qos.xml) or goes away, after having been seen
  /// alive; `on_alive` (optional) when a server with that id is (again) alive. Replaces earlier
  /// callbacks. Called on the dispatch thread, except that a server already alive when this is
  /// called is reported to `on_alive` once from this call, before it returns. Two readers watch the
  /// writer: AUTOMATIC (matches any server) and MANUAL_BY_TOPIC (preferred when the server offers
  /// it): with Fast DDS 2.9.1, AUTOMATIC liveliness of a killed server is renewed by any other live
  /// server's liveliness messages (docs/clients.md), MANUAL_BY_TOPIC is not.
  void OnServerLost(std::function<void(const ServerLost&)> on_lost,
                    std::function<void(const std::string& server_id)> on_alive = {});
  /// True while a ServerInfo writer of options().server_id is matched and alive.
  bool ServerAlive() const;

  /// A reader of the sensor streams of session `session_id` of options().server_id. Throws
  /// transport::DdsError if DDS refuses the reader.
  SensorReader OpenSensors(const std::string& session_id);
  /// The progress stream of a campaign session (docs/campaign.md, "In the server").
  CampaignProgressReader OpenCampaignProgress(const std::string& session_id);

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

// ---------------------------------------------------------------------------------------------
// Hardware in the loop: the sensor streams parasim/<server>/<session>/sensors/<sensor>
// (docs/hil.md).

using protocol::SensorKind;

/// One sample of a simulated sensor. Only the fields of `kind` are meaningful.
struct SensorReading {
  std::string server_id;
  std::string session_id;
  std::string sensor_name;
  std::uint32_t run = 0;
  std::uint64_t seq = 0;  // per sensor, from 1 at CREATE
  double sim_time_s = 0;
  std::int64_t wall_time_ns = 0;
  SensorKind kind = SensorKind::kImu;
  // IMU, sensor axes
  double specific_force_m_s2[3] = {0, 0, 0};
  double angular_rate_rad_s[3] = {0, 0, 0};
  bool saturated = false;
  // BAROMETER
  double pressure_Pa = 0;
  double pressure_altitude_m = 0;
  // GNSS
  double fix_time_s = 0;
  double north_m = 0, east_m = 0, altitude_m = 0;
  double v_north_m_s = 0, v_east_m_s = 0, v_down_m_s = 0;
  /// parasim/<server_id>/<session_id>/sensors/<sensor_name>
  std::string key_expr() const;
};

/// Reads the sensor streams of one session of the client's server: a reader of its own
/// (reliable, the last 256 samples per sensor kept until taken), no callback thread. The
/// session's sensor writer appears with its first catalog entry, at CREATE or RESTORE; the
/// reader, transient-local, gets the latest of each sensor when it matches it. A flight computer
/// opens it, creates (or restores) its session, waits for the writer and takes what arrived
/// after every STEP.
class SensorReader {
 public:
  SensorReader();
  ~SensorReader();
  SensorReader(SensorReader&&) noexcept;
  SensorReader& operator=(SensorReader&&) noexcept;

  /// Every sample of the session received since the last Take, in arrival order (per sensor,
  /// in seq order).
  std::vector<SensorReading> Take();
  /// Waits until the reader has matched a sensors writer of the server (a session's).
  Status WaitForWriter(std::chrono::milliseconds timeout);

  struct Impl;

 private:
  friend class Client;
  explicit SensorReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// ---------------------------------------------------------------------------------------------
// Campaign sessions (docs/campaign.md, "In the server"): parasim/<server>/<session>/progress, and
// each run's outcome as a RUN_FINISHED event on .../events.

/// A campaign session's progress; the summaries are over the runs that reached the ground.
struct CampaignProgressSample {
  std::string server_id;
  std::string session_id;
  std::uint32_t run = 0;  // the session's run (its recording folder's)
  std::uint64_t seq = 0;
  std::int64_t wall_time_ns = 0;
  SessionStatus status = SessionStatus::kCreated;
  std::string fault_reason;
  std::string mission_name;
  std::uint32_t runs_total = 0, runs_done = 0, runs_not_ok = 0, runs_on_ground = 0;
  std::int64_t current_run = -1;  // the run in progress, -1 if none
  double ground_north_mean_m = 0, ground_north_sigma_m = 0;
  double ground_east_mean_m = 0, ground_east_sigma_m = 0;
  double touchdown_airspeed_mean_m_s = 0, touchdown_airspeed_sigma_m_s = 0;
  double touchdown_v_down_mean_m_s = 0, touchdown_v_down_sigma_m_s = 0;
  double ellipse_semi_major_m = 0, ellipse_semi_minor_m = 0, ellipse_orientation_deg = 0;
  double elapsed_wall_s = 0;
  /// parasim/<server_id>/<session_id>/progress
  std::string key_expr() const;
};

/// One run's outcome, read from its RUN_FINISHED event (EventSample::message holds it as
/// key=value pairs; sim_time_s is ground_time_s, airspeed_m_s the touchdown airspeed,
/// load_factor_g the peak load factor). NaN where the run did not give the value.
struct RunFinished {
  long run = -1;
  double ground_time_s = 0, ground_north_m = 0, ground_east_m = 0;
  double touchdown_airspeed_m_s = 0, touchdown_v_down_m_s = 0, peak_load_factor_g = 0;
  int anomalies = 0;
  std::string status;  // "ok", "anomaly: ...", "failed: ..." (cut at the event's bound)
};
/// The outcome of a RUN_FINISHED event; nothing for another kind or a message not of that form.
std::optional<RunFinished> ParseRunFinished(const EventSample& event);

/// Reads the progress of one campaign session of the client's server: a reader of its own
/// (reliable, transient-local: the latest progress at once when it matches), no callback thread.
class CampaignProgressReader {
 public:
  CampaignProgressReader();
  ~CampaignProgressReader();
  CampaignProgressReader(CampaignProgressReader&&) noexcept;
  CampaignProgressReader& operator=(CampaignProgressReader&&) noexcept;

  /// The samples of the session received since the last Take, in arrival order.
  std::vector<CampaignProgressSample> Take();
  /// Waits until the reader has matched the server's progress writer.
  Status WaitForWriter(std::chrono::milliseconds timeout);

  struct Impl;

 private:
  friend class Client;
  explicit CampaignProgressReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Fast DDS prints its own warnings (in colour, on stdout) from its logging thread. Programs
/// call this once to keep them off stdout: kSilent drops them, kErrors and kWarnings write plain
/// "fastdds <level> [<category>] <message>" lines to stderr. Process-wide; the last call wins.
enum class DdsLogging { kSilent, kErrors, kWarnings };
void SetDdsLogging(DdsLogging level);

}  // namespace parasim::client
