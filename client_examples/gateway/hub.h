// What the gateway knows of the servers: the latest sample of every stream instance, a bounded
// recent history of every session's state and events, and the catalog of sessions and servers.
//
// Written by the parasim client library's dispatch thread (On... below), read by the
// connections' thread, under one mutex. Nothing here grows without bound: each session keeps at
// most `history_samples` states and `history_events` events, and the catalog forgets a deleted
// session. Readers poll by version (each change bumps a counter), so a slow reader never makes a
// writer wait or queue: it just finds the newest values when it looks (latest-value semantics).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/key_expr.h"
#include "parasim/client/parasim_client.h"

namespace parasim::gateway {

/// The columns of a state row: the State fields of the dictionary's "state" points (but run,
/// seq, wall_time_ns, which a row holds apart), then each parachute's fields, for one set of
/// parachute names. Shared by every session with those parachutes.
struct RowLayout {
  std::vector<std::string> parachutes;
  std::vector<std::string> keys;               // "altitude_m", ..., "drogue.riser_force_N"
  std::unordered_map<std::string, int> index;  // key -> column
  /// The column of `key`, or -1.
  int Column(const std::string& key) const;
  static std::shared_ptr<const RowLayout> For(const std::vector<std::string>& parachutes);
  /// The top-level State columns, in the order of the row.
  static const std::vector<std::string>& StateKeys();
  /// The per-parachute fields, in the order of the row ("status", "stage", ...).
  static const std::vector<std::string>& ParachuteKeys();
};

/// One state sample as a row of doubles (enumerations as their value, NaN where unknown).
struct StateRow {
  std::uint32_t run = 0;
  std::uint64_t seq = 0;
  std::int64_t wall_time_ns = 0;  // the server's stamp; estimated for recorded rows
  std::vector<double> values;     // layout->keys order
};

StateRow ToRow(const client::StateSample& s, const RowLayout& layout);

struct LatestState {
  std::string key;  // parasim/<server>/<session>/state
  std::string server_id;
  std::string session_id;
  std::shared_ptr<const RowLayout> layout;
  StateRow row;
  std::uint64_t version = 0;  // Hub::version() when it arrived
};

struct HubOptions {
  std::size_t history_samples = 30000;  // states kept per session (10 min at 50 Hz)
  std::size_t history_events = 512;     // events kept per session
  std::size_t event_log = 4096;         // events kept for subscribers, all sessions
  std::size_t max_sessions = 1024;      // sessions tracked at most (more are not kept)
};

struct HubStats {
  std::uint64_t states = 0;
  std::uint64_t events = 0;
  std::uint64_t infos = 0;
  std::uint64_t sessions_refused = 0;  // beyond max_sessions
  std::size_t sessions = 0;
  std::size_t history_rows = 0;
};

class Hub {
 public:
  explicit Hub(HubOptions options = {});

  // Writers (the client library's dispatch thread).
  void OnState(const client::StateSample& s);
  void OnEvent(const client::EventSample& e);
  void OnInfo(const client::SessionInfoSample& i);
  void OnSessionGone(const client::SessionGone& g);
  void OnServerInfo(const client::ServerInfoSample& s);

  // Readers (any thread).
  std::uint64_t version() const;
  /// The latest state of every session whose state key matches `pattern` and that changed after
  /// `after_version`.
  std::vector<LatestState> StatesChanged(const KeyExpr& pattern, std::uint64_t after_version) const;
  /// Events matching `pattern` logged after `*cursor` (at most `max`); advances the cursor.
  /// `*lost` counts those that fell out of the log before the reader came (a reader too slow).
  std::vector<client::EventSample> EventsSince(const KeyExpr& pattern, std::uint64_t* cursor,
                                               std::size_t max, std::uint64_t* lost) const;
  /// The cursor of the newest event logged (a new subscriber starts there).
  std::uint64_t EventCursor() const;
  /// The version of the catalog (sessions and servers); changes with every info or gone.
  std::uint64_t catalog_version() const;
  std::vector<client::SessionInfoSample> Sessions(const KeyExpr& pattern) const;
  std::vector<client::ServerInfoSample> Servers(const KeyExpr& pattern) const;

  /// The recent history of one session's current run (or of `run` if it is that run), rows with
  /// wall time in [from_ns, to_ns]. Empty if the gateway has none.
  struct History {
    std::shared_ptr<const RowLayout> layout;
    std::uint32_t run = 0;
    std::vector<StateRow> rows;
    std::optional<client::SessionInfoSample> info;  // the catalog entry, if known
  };
  History StateHistory(const std::string& server_id, const std::string& session_id,
                       std::int64_t from_ns, std::int64_t to_ns) const;
  std::vector<client::EventSample> EventHistory(const std::string& server_id,
                                                const std::string& session_id) const;
  /// True if the session is in the catalog or has samples.
  bool Knows(const std::string& server_id, const std::string& session_id) const;

  HubStats stats() const;

 private:
  struct SessionData {
    std::optional<client::SessionInfoSample> info;
    std::shared_ptr<const RowLayout> layout;
    std::optional<LatestState> latest;
    std::deque<StateRow> history;
    std::deque<client::EventSample> events;
  };
  using Id = std::pair<std::string, std::string>;  // server, session
  SessionData* Find(const Id& id, bool create);

  HubOptions options_;
  mutable std::mutex mutex_;
  std::uint64_t version_ = 0;
  std::uint64_t catalog_version_ = 0;
  std::map<Id, SessionData> sessions_;
  std::map<std::string, client::ServerInfoSample> servers_;
  std::deque<std::pair<std::uint64_t, client::EventSample>> event_log_;
  std::uint64_t next_event_ = 1;
  HubStats stats_;
};

}  // namespace parasim::gateway
