#include "gateway/gateway_server.h"

#include <unistd.h>

#include <algorithm>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>

#include "common/identifier.h"
#include "gateway/recordings.h"
#include "parasim/client/parasim_client.h"
#include "tools/format.h"

namespace parasim::gateway {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

std::uint64_t ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t size = 0, resident = 0;
  if (!(statm >> size >> resident)) return 0;
  return resident * static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
}

namespace {

double WallMs(std::int64_t ns) { return static_cast<double>(ns) / 1e6; }

json EnumName(const char* name, int value) { return name ? json(name) : json(value); }

json EventJson(const client::EventSample& e) {
  return json{{"key", e.key_expr()},
              {"server", e.server_id},
              {"session", e.session_id},
              {"run", e.run},
              {"seq", e.seq},
              {"utc", WallMs(e.wall_time_ns)},
              {"sim_time_s", e.sim_time_s},
              {"name", e.name},
              {"kind", EnumName(client::ToString(e.kind), static_cast<int>(e.kind))},
              {"parachute_name", e.parachute_name},
              {"altitude_m", e.altitude_m},
              {"airspeed_m_s", e.airspeed_m_s},
              {"load_factor_g", e.load_factor_g},
              {"riser_force_N", e.riser_force_N},
              {"message", e.message}};
}

json InfoJson(const client::SessionInfoSample& i) {
  return json{{"key", i.key_expr()},
              {"server", i.server_id},
              {"session", i.session_id},
              {"run", i.run},
              {"seq", i.seq},
              {"utc", WallMs(i.wall_time_ns)},
              {"sim_time_s", i.sim_time_s},
              {"mission_name", i.mission_name},
              {"model", i.model},
              {"clock_mode", client::ToString(i.clock_mode)},
              {"time_scale", i.time_scale},
              {"status", client::ToString(i.status)},
              {"fault_reason", i.fault_reason},
              {"stream_rate_hz", i.stream_rate_hz},
              {"created_utc", WallMs(i.created_wall_time_ns)}};
}

json ServerJson(const client::ServerInfoSample& s) {
  return json{{"key", s.key_expr()},
              {"server", s.server_id},
              {"version", s.version},
              {"session_count", s.session_count},
              {"max_sessions", s.max_sessions},
              {"max_stream_rate_hz", s.max_stream_rate_hz},
              {"started_utc", WallMs(s.start_wall_time_ns)}};
}

json ErrorJson(const json& id, StatusCode code, const std::string& message) {
  json j{{"op", "error"}, {"code", StatusCodeName(code)}, {"message", message}};
  if (!id.is_null()) j["id"] = id;
  return j;
}

struct Subscription {
  int id = 0;
  KeyExpr pattern{"parasim/**"};
  std::vector<std::string> points;  // empty: every point
  double rate_hz = 10;
  Clock::time_point next_due{};
  std::uint64_t state_version = 0;
  std::uint64_t event_cursor = 0;
  std::uint64_t events_lost = 0;
  std::uint64_t catalog_version = 0;
  bool wants_state = false, wants_events = false, wants_catalog = false, wants_servers = false;
};

// Which streams a pattern can name: the last level of a parasim key (Zenoh semantics: '**'
// reaches every level).
bool PatternMayMatchStream(const KeyExpr& p, const char* stream) {
  const auto& l = p.levels();
  if (l.empty()) return false;
  return l.back() == "**" || l.back() == "*" || l.back() == stream;
}

}  // namespace

struct Gateway::Impl : std::enable_shared_from_this<Gateway::Impl> {
  GatewayOptions options;
  std::shared_ptr<const Dictionary> dictionary;
  std::string dictionary_json;
  std::set<std::string> state_points;
  std::shared_ptr<Hub> hub;
  client::Client* client = nullptr;
  asio::io_context ioc{1};
  asio::thread_pool pool{2};
  tcp::acceptor acceptor{ioc};
  GatewayStats stats;

  void Accept();

  // The last recordings read, by folder, file size and the anchors from memory: a layout opens
  // ten plots of one session at once, and a finished run's file does not change.
  std::mutex cache_mutex;
  struct CachedRun {
    std::string folder;
    std::uintmax_t size = 0;
    std::int64_t anchor_ns = 0;
    std::shared_ptr<const RecordedRun> run;
  };
  std::deque<CachedRun> cache;
  StatusOr<std::shared_ptr<const RecordedRun>> ReadRunCached(
      const RunFolder& f, const std::string& server, const std::string& session,
      const std::vector<WallAnchor>& anchors) {
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(f.path + "/state.csv", ec);
    const std::int64_t anchor_ns = anchors.empty() ? 0 : anchors.front().wall_time_ns;
    // A running session's recording grows, but the rows asked of it end where the gateway's
    // memory of the run begins (the first anchor): a copy that reaches that far will do.
    const double needed_until_s = anchors.empty() ? 1e300 : anchors.front().sim_time_s;
    {
      std::lock_guard<std::mutex> lock(cache_mutex);
      for (const CachedRun& c : cache) {
        if (c.folder != f.path || c.anchor_ns != anchor_ns) continue;
        const int t = c.run->layout->Column("sim_time_s");
        const bool reaches =
            !c.run->rows.empty() && t >= 0 &&
            c.run->rows.back().values[static_cast<std::size_t>(t)] >= needed_until_s;
        if (c.size == size || reaches) return c.run;
      }
    }
    StatusOr<RecordedRun> r = ReadRun(f, server, session, anchors);
    if (!r.ok()) return r.status();
    auto run = std::make_shared<const RecordedRun>(std::move(*r));
    std::lock_guard<std::mutex> lock(cache_mutex);
    cache.push_back(CachedRun{f.path, size, anchor_ns, run});
    while (cache.size() > 2) cache.pop_front();
    return run;
  }

  std::string StatsJson() const {
    const HubStats h = hub->stats();
    return json{{"http_requests", stats.http_requests.load()},
                {"ws_accepted", stats.ws_accepted.load()},
                {"ws_refused", stats.ws_refused.load()},
                {"ws_open", stats.ws_open.load()},
                {"requests", stats.requests.load()},
                {"bad_requests", stats.bad_requests.load()},
                {"data_messages", stats.data_messages.load()},
                {"data_deferred", stats.data_deferred.load()},
                {"closed_slow", stats.closed_slow.load()},
                {"rss_bytes", ResidentBytes()},
                {"hub",
                 {{"states", h.states},
                  {"events", h.events},
                  {"sessions", h.sessions},
                  {"history_rows", h.history_rows},
                  {"sessions_refused", h.sessions_refused}}}}
        .dump();
  }
};

namespace {

// ---------------------------------------------------------------------------------------------
// One WebSocket connection.

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, std::shared_ptr<Gateway::Impl> gw)
      : ws_(std::move(socket)), gw_(std::move(gw)), timer_(ws_.get_executor()) {}

  ~WsSession() { --gw_->stats.ws_open; }

  void Start(http::request<http::string_body> req) {
    ++gw_->stats.ws_open;
    ++gw_->stats.ws_accepted;
    beast::get_lowest_layer(ws_).expires_never();  // the websocket's own timeouts from here
    // A fixed kernel send buffer (Linux would grow it to 4 MiB per connection): what a client
    // does not read then waits in the gateway, where it is bounded and seen (max_queue_bytes).
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().set_option(
        asio::socket_base::send_buffer_size(256 * 1024), ignored);
    websocket::stream_base::timeout t =
        websocket::stream_base::timeout::suggested(beast::role_type::server);
    t.idle_timeout =
        std::chrono::milliseconds(static_cast<long long>(gw_->options.idle_timeout_s * 1000));
    t.keep_alive_pings = true;
    ws_.set_option(t);
    ws_.read_message_max(gw_->options.max_frame_bytes);
    ws_.text(true);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->Read();
    });
  }

 private:
  // Reads a message piece by piece: a message over max_message_bytes is read to its end and
  // dropped as it comes (the memory it takes stays one piece), then answered with an error; one
  // over max_frame_bytes (Beast's read_message_max) makes Beast close the connection (1009).
  void Read() {
    ws_.async_read_some(
        buffer_, 16 * 1024,
        [self = shared_from_this()](beast::error_code ec, std::size_t n) { self->OnRead(ec, n); });
  }

  void OnRead(beast::error_code ec, std::size_t bytes) {
    if (ec) {  // closed, timed out, or a message over max_frame_bytes
      Shutdown();
      return;
    }
    message_bytes_ += bytes;
    if (message_bytes_ > gw_->options.max_message_bytes) buffer_.clear();
    if (!ws_.is_message_done()) {
      Read();
      return;
    }
    ++gw_->stats.requests;
    const std::size_t size = message_bytes_;
    message_bytes_ = 0;
    if (size > gw_->options.max_message_bytes) {
      Error(nullptr, StatusCode::kInvalidArgument,
            "message of " + std::to_string(size) + " bytes is larger than the gateway's limit of " +
                std::to_string(gw_->options.max_message_bytes) +
                " bytes; requests are small JSON objects");
    } else if (!ws_.got_text()) {
      Error(nullptr, StatusCode::kInvalidArgument,
            "binary message refused: requests are JSON text messages");
    } else {
      Handle(beast::buffers_to_string(buffer_.data()));
    }
    buffer_.clear();
    if (!closing_) Read();
  }

  void Handle(const std::string& text) {
    json req = json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (req.is_discarded()) {
      Error(nullptr, StatusCode::kInvalidArgument,
            "malformed JSON: a request is one JSON object, e.g. {\"op\":\"dictionary\"}");
      return;
    }
    if (!req.is_object()) {
      Error(nullptr, StatusCode::kInvalidArgument, "a request is a JSON object with an \"op\"");
      return;
    }
    const json id = req.contains("id") ? req["id"] : json(nullptr);
    if (!req.contains("op") || !req["op"].is_string()) {
      Error(
          id, StatusCode::kInvalidArgument,
          "no \"op\": one of subscribe, unsubscribe, history, dictionary, sessions, command, ping");
      return;
    }
    const std::string op = req["op"];
    try {
      if (op == "subscribe") return Subscribe(id, req);
      if (op == "unsubscribe") return Unsubscribe(id, req);
      if (op == "history") return History(id, req);
      if (op == "dictionary") {
        Send("{\"op\":\"dictionary\",\"id\":" + id.dump() +
             ",\"dictionary\":" + gw_->dictionary_json + "}");
        return;
      }
      if (op == "sessions") return SessionsNow(id);
      if (op == "command") return Command(id, req);
      if (op == "ping") {
        Send(json{{"op", "pong"}, {"id", id}}.dump());
        return;
      }
    } catch (const json::exception& e) {
      Error(id, StatusCode::kInvalidArgument, std::string("bad field in ") + op + ": " + e.what());
      return;
    }
    Error(id, StatusCode::kInvalidArgument,
          "unknown op '" + op +
              "': one of subscribe, unsubscribe, history, dictionary, sessions, command, ping");
  }

  // {"op":"subscribe","id":..,"key":"parasim/local/*/state","points":[..],"rate_hz":10}
  void Subscribe(const json& id, const json& req) {
    if (subs_.size() >= gw_->options.max_subscriptions) {
      Error(id, StatusCode::kResourceExhausted,
            "this connection has " + std::to_string(subs_.size()) +
                " subscriptions, the gateway's limit: unsubscribe first");
      return;
    }
    if (!req.contains("key") || !req["key"].is_string()) {
      Error(id, StatusCode::kInvalidArgument,
            "subscribe needs \"key\", a key expression such as \"parasim/local/*/state\"");
      return;
    }
    StatusOr<KeyExpr> key = KeyExpr::Parse(req["key"].get<std::string>());
    if (!key.ok()) {
      Error(id, StatusCode::kInvalidArgument, key.status().message());
      return;
    }
    Subscription s;
    s.id = ++last_sub_;
    s.pattern = *key;
    if (req.contains("points")) {
      if (!req["points"].is_array()) {
        Error(id, StatusCode::kInvalidArgument, "\"points\" is an array of point keys");
        return;
      }
      for (const json& p : req["points"]) {
        if (!p.is_string() || gw_->state_points.count(p.get<std::string>()) == 0) {
          Error(id, StatusCode::kNotFound,
                "unknown point " + p.dump() +
                    ": the state points are those of the dictionary (op \"dictionary\" or GET "
                    "/dictionary.json), e.g. \"altitude_m\", \"drogue.riser_force_N\"");
          return;
        }
        s.points.push_back(p.get<std::string>());
      }
    }
    if (req.contains("rate_hz")) {
      if (!req["rate_hz"].is_number()) {
        Error(id, StatusCode::kInvalidArgument, "\"rate_hz\" is a number");
        return;
      }
      s.rate_hz = req["rate_hz"].get<double>();
      if (!(s.rate_hz > 0) || s.rate_hz > gw_->options.max_rate_hz) {
        Error(id, StatusCode::kInvalidArgument,
              "rate_hz " + req["rate_hz"].dump() + " is outside (0, " +
                  tools::Json::Number(gw_->options.max_rate_hz) + "]");
        return;
      }
    }
    s.wants_state = PatternMayMatchStream(s.pattern, "state");
    s.wants_events = PatternMayMatchStream(s.pattern, "events");
    s.wants_catalog = PatternMayMatchStream(s.pattern, "info");
    s.wants_servers = s.pattern.size() <= 2 || PatternMayMatchStream(s.pattern, "server");
    s.event_cursor = gw_->hub->EventCursor();  // events before now: ask history
    s.next_due = Clock::now();
    const int sub_id = s.id;
    subs_[sub_id] = std::move(s);
    Send(json{{"op", "subscribed"},
              {"id", id},
              {"sub", sub_id},
              {"key", subs_[sub_id].pattern.str()},
              {"rate_hz", subs_[sub_id].rate_hz}}
             .dump());
    Schedule();
  }

  void Unsubscribe(const json& id, const json& req) {
    if (!req.contains("sub") || !req["sub"].is_number_integer() ||
        subs_.erase(req["sub"].get<int>()) == 0) {
      Error(id, StatusCode::kNotFound,
            "unsubscribe needs \"sub\", the number of one of this connection's subscriptions");
      return;
    }
    Send(json{{"op", "unsubscribed"}, {"id", id}, {"sub", req["sub"]}}.dump());
  }

  void SessionsNow(const json& id) {
    json sessions = json::array(), servers = json::array();
    for (const auto& i : gw_->hub->Sessions(KeyExpr("parasim/**"))) sessions.push_back(InfoJson(i));
    for (const auto& s : gw_->hub->Servers(KeyExpr("parasim/**"))) servers.push_back(ServerJson(s));
    Send(json{{"op", "sessions"}, {"id", id}, {"sessions", sessions}, {"servers", servers}}.dump());
  }

  // {"op":"history","id":..,"server":"local","session":"s1","points":[..],"start":ms,"end":ms,
  //  "max_rows":N,"run":R} or "stream":"events".
  void History(const json& id, const json& req) {
    if (history_in_flight_ >= gw_->options.max_history_in_flight) {
      Error(id, StatusCode::kResourceExhausted,
            "this connection has " + std::to_string(history_in_flight_) +
                " history requests under way, the limit: wait for their replies");
      return;
    }
    const std::string server = req.value("server", gw_->options.server_id);
    const std::string session = req.value("session", "");
    if (!IsIdentifier(server) || !IsIdentifier(session)) {
      Error(id, StatusCode::kInvalidArgument,
            "history needs \"server\" and \"session\", identifiers such as \"local\" and \"s1\"");
      return;
    }
    const std::string stream = req.value("stream", "state");
    if (stream != "state" && stream != "events") {
      Error(id, StatusCode::kInvalidArgument, "\"stream\" is \"state\" or \"events\"");
      return;
    }
    std::vector<std::string> points;
    if (req.contains("points")) {
      if (!req["points"].is_array()) {
        Error(id, StatusCode::kInvalidArgument, "\"points\" is an array of point keys");
        return;
      }
      for (const json& p : req["points"]) {
        if (!p.is_string() || gw_->state_points.count(p.get<std::string>()) == 0) {
          Error(id, StatusCode::kNotFound,
                "unknown point " + p.dump() + ": see the dictionary (op \"dictionary\")");
          return;
        }
        points.push_back(p.get<std::string>());
      }
    }
    const double start_ms = req.contains("start") ? req["start"].get<double>() : -1e300;
    const double end_ms = req.contains("end") ? req["end"].get<double>() : 1e300;
    std::size_t max_rows = req.contains("max_rows") ? req["max_rows"].get<std::size_t>()
                                                    : gw_->options.max_history_rows;
    max_rows = std::clamp<std::size_t>(max_rows, 2, gw_->options.max_history_rows);
    std::optional<std::uint32_t> run;
    if (req.contains("run")) run = req["run"].get<std::uint32_t>();
    ++history_in_flight_;
    auto gw = gw_;
    auto self = weak_from_this();
    asio::post(gw->pool, [gw, self, id, server, session, stream, points, start_ms, end_ms, max_rows,
                          run, exec = ws_.get_executor()] {
      std::string reply =
          BuildHistory(*gw, id, server, session, stream, points, start_ms, end_ms, max_rows, run);
      asio::post(exec, [self, reply = std::move(reply)] {
        if (auto s = self.lock()) {
          --s->history_in_flight_;
          s->Send(reply);
        }
      });
    });
  }

  static std::string BuildHistory(Gateway::Impl& gw, const json& id, const std::string& server,
                                  const std::string& session, const std::string& stream,
                                  const std::vector<std::string>& points, double start_ms,
                                  double end_ms, std::size_t max_rows,
                                  std::optional<std::uint32_t> run) {
    const auto to_ns = [](double ms) {
      if (ms < -9e15) return std::numeric_limits<std::int64_t>::min();
      if (ms > 9e15) return std::numeric_limits<std::int64_t>::max();
      return static_cast<std::int64_t>(ms * 1e6);
    };
    const std::int64_t from_ns = to_ns(start_ms), until_ns = to_ns(end_ms);
    Hub::History mem =
        gw.hub->StateHistory(server, session, std::numeric_limits<std::int64_t>::min(),
                             std::numeric_limits<std::int64_t>::max());
    // The recording of the run asked for (or of the session's current run, or its last one).
    std::shared_ptr<const RecordedRun> rec;
    std::vector<std::string> warnings;
    if (!gw.options.data_dir.empty() && server == gw.options.server_id) {
      StatusOr<std::vector<RunFolder>> runs = ListRuns(gw.options.data_dir, session);
      if (runs.ok() && !runs->empty()) {
        const std::uint32_t want = run ? *run : (!mem.rows.empty() ? mem.run : runs->back().run);
        for (const RunFolder& f : *runs) {
          if (f.run != want) continue;
          std::vector<WallAnchor> anchors;
          if (!mem.rows.empty() && mem.run == want) {
            const int t = mem.layout->Column("sim_time_s");
            for (const StateRow* r : {&mem.rows.front(), &mem.rows.back()}) {
              anchors.push_back({r->values[static_cast<std::size_t>(t)], r->wall_time_ns});
            }
          }
          StatusOr<std::shared_ptr<const RecordedRun>> r =
              gw.ReadRunCached(f, server, session, anchors);
          if (r.ok()) {
            rec = *r;
            warnings = rec->warnings;
          } else {
            warnings.push_back(r.status().message());
          }
        }
      }
    }
    const bool mem_usable =
        !mem.rows.empty() && (!run || mem.run == *run) && (!rec || rec->run == mem.run);
    if (!rec && !mem_usable && !gw.hub->Knows(server, session)) {
      return ErrorJson(id, StatusCode::kNotFound,
                       "no session '" + session + "' of server '" + server +
                           "': neither live nor recorded" +
                           (gw.options.data_dir.empty() ? " (the gateway has no --data-dir)" : ""))
          .dump();
    }
    json out{{"op", "history"},
             {"id", id},
             {"server", server},
             {"session", session},
             {"stream", stream}};
    if (stream == "events") {
      std::map<std::pair<std::uint32_t, std::uint64_t>, client::EventSample> events;
      if (rec) {
        for (const auto& e : rec->events) events[{e.run, e.seq}] = e;
      }
      for (const auto& e : gw.hub->EventHistory(server, session)) {
        if (!rec || e.run == rec->run) events[{e.run, e.seq}] = e;
      }
      json list = json::array();
      for (const auto& [k, e] : events) {
        if (e.wall_time_ns >= from_ns && e.wall_time_ns <= until_ns) list.push_back(EventJson(e));
      }
      out["events"] = list;
      out["warnings"] = warnings;
      return out.dump();
    }
    // State rows: the recording's up to the first row the gateway holds of that run, then those.
    std::shared_ptr<const RowLayout> layout = mem_usable ? mem.layout : rec ? rec->layout : nullptr;
    std::vector<const StateRow*> rows;
    std::size_t from_recording = 0;
    if (rec) {
      const double first_mem_t =
          mem_usable
              ? mem.rows.front().values[static_cast<std::size_t>(mem.layout->Column("sim_time_s"))]
              : 1e300;
      const int t = rec->layout->Column("sim_time_s");
      if (!layout) layout = rec->layout;
      for (const StateRow& r : rec->rows) {
        if (r.values[static_cast<std::size_t>(t)] >= first_mem_t) break;
        if (r.wall_time_ns >= from_ns && r.wall_time_ns <= until_ns) rows.push_back(&r);
      }
      from_recording = rows.size();
    }
    if (mem_usable) {
      for (const StateRow& r : mem.rows) {
        if (r.wall_time_ns >= from_ns && r.wall_time_ns <= until_ns) rows.push_back(&r);
      }
    }
    std::vector<std::string> cols = points.empty() && layout ? layout->keys : points;
    // The columns each layout has (a recording and the live samples share one layout per
    // parachute set; a point the session lacks is null).
    auto col_index = [&](const RowLayout& l) {
      std::vector<int> idx;
      for (const std::string& c : cols) idx.push_back(l.Column(c));
      return idx;
    };
    const std::vector<int> rec_idx = rec ? col_index(*rec->layout) : std::vector<int>{};
    const std::vector<int> mem_idx = mem_usable ? col_index(*mem.layout) : std::vector<int>{};
    // Decimated evenly to max_rows, the last row always kept.
    const std::size_t stride = rows.size() <= max_rows ? 1
                               : max_rows < 2          ? rows.size()
                                                       : (rows.size() - 2) / (max_rows - 1) + 1;
    json jrows = json::array();
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (i % stride != 0 && i + 1 != rows.size()) continue;
      const StateRow& r = *rows[i];
      const std::vector<int>& idx = i < from_recording ? rec_idx : mem_idx;
      json row = json::array({WallMs(r.wall_time_ns)});
      for (int c : idx) {
        const double v = c >= 0 ? r.values[static_cast<std::size_t>(c)] : NAN;
        row.push_back(std::isfinite(v) ? json(v) : json(nullptr));
      }
      jrows.push_back(std::move(row));
    }
    json columns = json::array({"utc"});
    for (const std::string& c : cols) columns.push_back(c);
    out["run"] = mem_usable ? mem.run : rec ? rec->run : 0;
    out["columns"] = columns;
    out["rows"] = jrows;
    out["from_recording"] = from_recording;
    out["from_memory"] = rows.size() - from_recording;
    out["decimated"] = stride > 1;
    out["warnings"] = warnings;
    return out.dump();
  }

  // {"op":"command","id":..,"command":{"kind":"PAUSE","session_id":"s1",...}}
  void Command(const json& id, const json& req) {
    if (!gw_->options.allow_commands || gw_->client == nullptr) {
      Error(id, StatusCode::kPermissionDenied,
            "commands from displays are off: start parasim-gateway with --allow-commands");
      return;
    }
    if (!req.contains("command") || !req["command"].is_object()) {
      Error(id, StatusCode::kInvalidArgument,
            "command needs \"command\": {\"kind\":\"PAUSE\",\"session_id\":\"s1\"}");
      return;
    }
    const json& c = req["command"];
    client::CommandRequest r;
    const std::string kind = c.value("kind", "");
    std::optional<client::CommandKind> k = protocol::FromIdlName<client::CommandKind>(kind);
    if (!k) {
      Error(id, StatusCode::kInvalidArgument,
            "unknown command kind \"" + kind +
                "\": the IDL's CommandKind names (PAUSE, RESUME, ...)");
      return;
    }
    r.kind = *k;
    r.session_id = c.value("session_id", "");
    r.mission_name = c.value("mission_name", "");
    r.model = c.value("model", "");
    if (c.contains("clock_mode")) {
      auto m = client::ParseClockMode(c["clock_mode"].get<std::string>());
      if (!m) {
        Error(id, StatusCode::kInvalidArgument, "unknown clock_mode " + c["clock_mode"].dump());
        return;
      }
      r.clock_mode = *m;
    }
    r.time_scale = c.value("time_scale", 0.0);
    r.stream_rate_hz = c.value("stream_rate_hz", 0.0);
    r.step_samples = c.value("step_samples", 0u);
    r.step_duration_s = c.value("step_duration_s", 0.0);
    r.parachute_name = c.value("parachute_name", "");
    r.bridle_count = c.value("bridle_count", static_cast<std::uint16_t>(0));
    r.set_key = c.value("set_key", "");
    r.set_value = c.value("set_value", "");
    client::Client* cl = gw_->client;
    auto self = weak_from_this();
    asio::post(gw_->pool, [cl, r, id, self, exec = ws_.get_executor()] {
      // The typed setters check their ranges before sending, as parasim-ctl's `set` does.
      StatusOr<client::ReplyResult> result = [&]() -> StatusOr<client::ReplyResult> {
        if (r.kind == client::CommandKind::kSet) {
          char* end = nullptr;
          const double v = std::strtod(r.set_value.c_str(), &end);
          const bool number = end != r.set_value.c_str() && *end == '\0';
          if (r.set_key == "time_scale" && number) return cl->SetTimeScale(r.session_id, v);
          if (r.set_key == "stream_rate_hz" && number) return cl->SetStreamRate(r.session_id, v);
        }
        return cl->Call(r);
      }();
      std::string text = result.ok() ? tools::ToJson(*result) : tools::ToJson(result.status());
      std::string reply = "{\"op\":\"reply\",\"id\":" + id.dump() + ",\"reply\":" + text + "}";
      asio::post(exec, [self, reply = std::move(reply)] {
        if (auto s = self.lock()) s->Send(reply);
      });
    });
  }

  void Error(const json& id, StatusCode code, const std::string& message) {
    ++gw_->stats.bad_requests;
    Send(ErrorJson(id, code, message).dump());
  }

  // ------------------------------------------------------------------------------------------
  // Writing: one write in flight; replies queue (bounded), samples are taken when due.

  void Send(std::string text) {
    if (closing_) return;
    queued_bytes_ += text.size();
    queue_.push_back(std::make_shared<std::string>(std::move(text)));
    if (queued_bytes_ > gw_->options.max_queue_bytes) {
      ++gw_->stats.closed_slow;
      Close(websocket::close_code::policy_error,
            "send queue over " + std::to_string(gw_->options.max_queue_bytes) +
                " bytes: this client does not read its messages");
      return;
    }
    Write();
  }

  void Write() {
    if (writing_ || queue_.empty() || closing_) return;
    writing_ = true;
    auto msg = queue_.front();
    ws_.async_write(asio::buffer(*msg),
                    [self = shared_from_this(), msg](beast::error_code ec, std::size_t) {
                      self->writing_ = false;
                      self->queued_bytes_ -= msg->size();
                      self->queue_.pop_front();
                      if (ec) {
                        self->Shutdown();
                        return;
                      }
                      if (!self->queue_.empty()) {
                        self->Write();
                      } else {
                        self->Schedule();
                      }
                    });
  }

  // Arms the timer for the earliest due subscription.
  void Schedule() {
    if (closing_ || subs_.empty()) return;
    Clock::time_point due = Clock::time_point::max();
    for (const auto& [id, s] : subs_) due = std::min(due, s.next_due);
    timer_.expires_at(due);
    timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (ec) return;  // re-armed or cancelled
      self->Tick();
    });
  }

  void Tick() {
    if (closing_) return;
    const Clock::time_point now = Clock::now();
    if (writing_ || !queue_.empty()) {
      // The client has not taken the last message yet: send nothing new now. Its subscriptions
      // stay due; the write's completion schedules again, with the newest values then.
      ++gw_->stats.data_deferred;
      return;
    }
    for (auto& [id, s] : subs_) {
      if (s.next_due > now) continue;
      s.next_due = now + std::chrono::microseconds(static_cast<long long>(1e6 / s.rate_hz));
      std::string msg = Collect(s);
      if (!msg.empty()) {
        ++gw_->stats.data_messages;
        queued_bytes_ += msg.size();
        queue_.push_back(std::make_shared<std::string>(std::move(msg)));
      }
    }
    Write();
    if (!writing_) Schedule();
  }

  std::string Collect(Subscription& s) {
    json out;
    if (s.wants_state) {
      std::vector<LatestState> states = gw_->hub->StatesChanged(s.pattern, s.state_version);
      if (!states.empty()) {
        json list = json::array();
        for (const LatestState& l : states) {
          s.state_version = std::max(s.state_version, l.version);
          json values = json::object();
          const auto& keys = s.points.empty() ? l.layout->keys : s.points;
          for (const std::string& k : keys) {
            const int c = l.layout->Column(k);
            if (c < 0) continue;
            const double v = l.row.values[static_cast<std::size_t>(c)];
            values[k] = std::isfinite(v) ? json(v) : json(nullptr);
          }
          list.push_back(json{{"key", l.key},
                              {"server", l.server_id},
                              {"session", l.session_id},
                              {"run", l.row.run},
                              {"seq", l.row.seq},
                              {"utc", WallMs(l.row.wall_time_ns)},
                              {"values", std::move(values)}});
        }
        out["states"] = std::move(list);
      }
    }
    if (s.wants_events) {
      std::uint64_t lost_before = s.events_lost;
      std::vector<client::EventSample> events =
          gw_->hub->EventsSince(s.pattern, &s.event_cursor, 256, &s.events_lost);
      if (!events.empty()) {
        json list = json::array();
        for (const auto& e : events) list.push_back(EventJson(e));
        out["events"] = std::move(list);
      }
      if (s.events_lost != lost_before) out["events_lost"] = s.events_lost;
    }
    if ((s.wants_catalog || s.wants_servers) && gw_->hub->catalog_version() != s.catalog_version) {
      s.catalog_version = gw_->hub->catalog_version();
      if (s.wants_catalog) {
        json list = json::array();
        for (const auto& i : gw_->hub->Sessions(s.pattern)) list.push_back(InfoJson(i));
        out["sessions"] = std::move(list);
      }
      if (s.wants_servers) {
        json list = json::array();
        for (const auto& i : gw_->hub->Servers(s.pattern)) list.push_back(ServerJson(i));
        out["servers"] = std::move(list);
      }
    }
    if (out.is_null()) return "";
    out["op"] = "data";
    out["sub"] = s.id;
    return out.dump();
  }

  void Close(websocket::close_code code, const std::string& reason) {
    if (closing_) return;
    closing_ = true;
    timer_.cancel();
    // A write that does not complete (the client reads nothing) leaves no room for a close
    // frame (Beast allows one write at a time): the connection is just cut.
    if (writing_) {
      Shutdown();
      return;
    }
    // The reason travels in the close frame (at most 123 bytes).
    websocket::close_reason cr(code, reason.substr(0, 120));
    beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(5));
    ws_.async_close(cr, [self = shared_from_this()](beast::error_code) { self->Shutdown(); });
  }

  void Shutdown() {
    closing_ = true;
    timer_.cancel();
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

  websocket::stream<beast::tcp_stream> ws_;
  std::shared_ptr<Gateway::Impl> gw_;
  asio::steady_timer timer_;
  beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<std::string>> queue_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false;
  bool closing_ = false;
  std::map<int, Subscription> subs_;
  int last_sub_ = 0;
  std::size_t history_in_flight_ = 0;
  std::size_t message_bytes_ = 0;  // of the message being read
};

// ---------------------------------------------------------------------------------------------
// One HTTP connection: static files, the dictionary, stats, or an upgrade to WebSocket.

std::string MimeType(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json" || ext == ".map") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".woff") return "font/woff";
  if (ext == ".woff2") return "font/woff2";
  if (ext == ".ttf") return "font/ttf";
  return "application/octet-stream";
}

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, std::shared_ptr<Gateway::Impl> gw)
      : stream_(std::move(socket)), gw_(std::move(gw)) {}

  void Start() { Read(); }

 private:
  void Read() {
    parser_.emplace();
    parser_->body_limit(16 * 1024);
    parser_->header_limit(16 * 1024);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRead(ec); });
  }

  void OnRead(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec) {
      if (ec && ec != http::error::end_of_stream && ec != beast::error::timeout &&
          ec != asio::error::operation_aborted && ec != asio::error::connection_reset) {
        // A request Beast could not parse (too large, malformed): say so before closing.
        Respond(Simple(http::status::bad_request, "text/plain",
                       std::string("bad HTTP request: ") + ec.message() + "\n", 11, false));
        return;
      }
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
      return;
    }
    http::request<http::string_body> req = parser_->release();
    ++gw_->stats.http_requests;
    const std::string target(req.target());
    if (websocket::is_upgrade(req)) {
      if (target != "/ws" && target.rfind("/ws?", 0) != 0) {
        Respond(Simple(http::status::not_found, "text/plain", "WebSocket endpoint is /ws\n",
                       req.version(), false));
        return;
      }
      if (gw_->stats.ws_open.load() >= gw_->options.max_connections) {
        ++gw_->stats.ws_refused;
        Respond(
            Simple(http::status::service_unavailable, "application/json",
                   ErrorJson(nullptr, StatusCode::kResourceExhausted,
                             "the gateway serves " + std::to_string(gw_->options.max_connections) +
                                 " WebSocket connections at most; try again later")
                       .dump(),
                   req.version(), false));
        return;
      }
      std::make_shared<WsSession>(stream_.release_socket(), gw_)->Start(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      Respond(Simple(http::status::method_not_allowed, "text/plain", "GET only\n", req.version(),
                     req.keep_alive()));
      return;
    }
    std::string path = target.substr(0, target.find('?'));
    if (path == "/dictionary.json") {
      Respond(Simple(http::status::ok, "application/json", gw_->dictionary_json, req.version(),
                     req.keep_alive()));
      return;
    }
    if (path == "/api/stats") {
      Respond(Simple(http::status::ok, "application/json", gw_->StatsJson(), req.version(),
                     req.keep_alive()));
      return;
    }
    if (path == "/api/sessions") {
      json sessions = json::array();
      for (const auto& i : gw_->hub->Sessions(KeyExpr("parasim/**")))
        sessions.push_back(InfoJson(i));
      Respond(Simple(http::status::ok, "application/json", sessions.dump(), req.version(),
                     req.keep_alive()));
      return;
    }
    ServeFile(path, req);
  }

  void ServeFile(std::string path, const http::request<http::string_body>& req) {
    namespace fs = std::filesystem;
    if (gw_->options.www_dir.empty() || path.find("..") != std::string::npos ||
        path.find('\\') != std::string::npos || path.empty() || path[0] != '/') {
      Respond(Simple(http::status::not_found, "text/plain", "not found\n", req.version(),
                     req.keep_alive()));
      return;
    }
    if (path.back() == '/') path += "index.html";
    std::error_code ec;
    const fs::path root = fs::canonical(gw_->options.www_dir, ec);
    const fs::path file = fs::weakly_canonical(root / path.substr(1), ec);
    const std::string rs = root.string(), fsr = file.string();
    if (ec || fsr.compare(0, rs.size(), rs) != 0 || !fs::is_regular_file(file, ec)) {
      Respond(Simple(http::status::not_found, "text/plain", "not found: " + path + "\n",
                     req.version(), req.keep_alive()));
      return;
    }
    http::file_body::value_type body;
    beast::error_code bec;
    body.open(fsr.c_str(), beast::file_mode::scan, bec);
    if (bec) {
      Respond(Simple(http::status::not_found, "text/plain", "cannot open " + path + "\n",
                     req.version(), req.keep_alive()));
      return;
    }
    auto res = std::make_shared<http::response<http::file_body>>(
        std::piecewise_construct, std::make_tuple(std::move(body)),
        std::make_tuple(http::status::ok, req.version()));
    res->set(http::field::content_type, MimeType(fsr));
    res->set(http::field::cache_control, "no-cache");
    res->keep_alive(req.keep_alive());
    res->prepare_payload();
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res](beast::error_code wec, std::size_t) {
                        self->AfterWrite(wec, res->need_eof());
                      });
  }

  static std::shared_ptr<http::response<http::string_body>> Simple(http::status status,
                                                                   const std::string& type,
                                                                   std::string body,
                                                                   unsigned version,
                                                                   bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>(status, version);
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-cache");
    res->keep_alive(keep_alive);
    res->body() = std::move(body);
    res->prepare_payload();
    return res;
  }

  void Respond(std::shared_ptr<http::response<http::string_body>> res) {
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
                        self->AfterWrite(ec, res->need_eof());
                      });
  }

  void AfterWrite(beast::error_code ec, bool close) {
    if (ec || close) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
      return;
    }
    Read();
  }

  beast::tcp_stream stream_;
  std::shared_ptr<Gateway::Impl> gw_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

}  // namespace

void Gateway::Impl::Accept() {
  acceptor.async_accept(asio::make_strand(ioc),
                        [self = shared_from_this()](beast::error_code ec, tcp::socket socket) {
                          if (ec == asio::error::operation_aborted) return;
                          if (!ec) std::make_shared<HttpSession>(std::move(socket), self)->Start();
                          self->Accept();
                        });
}

Gateway::Gateway(GatewayOptions options, std::shared_ptr<const Dictionary> dictionary,
                 std::shared_ptr<Hub> hub, client::Client* client)
    : impl_(std::make_shared<Impl>()) {
  impl_->options = std::move(options);
  impl_->dictionary = std::move(dictionary);
  impl_->dictionary_json = DictionaryJson(*impl_->dictionary);
  for (const Point& p : impl_->dictionary->points) {
    if (p.stream == "state") impl_->state_points.insert(p.key);
  }
  impl_->hub = std::move(hub);
  impl_->client = client;
  const tcp::endpoint ep(asio::ip::make_address(impl_->options.listen_address),
                         impl_->options.port);
  impl_->acceptor.open(ep.protocol());
  impl_->acceptor.set_option(asio::socket_base::reuse_address(true));
  impl_->acceptor.bind(ep);
  impl_->acceptor.listen(asio::socket_base::max_listen_connections);
  impl_->Accept();
}

Gateway::~Gateway() {
  Stop();
  impl_->pool.join();
}

unsigned short Gateway::port() const { return impl_->acceptor.local_endpoint().port(); }

void Gateway::Run() { impl_->ioc.run(); }

void Gateway::Stop() { impl_->ioc.stop(); }

const GatewayStats& Gateway::stats() const { return impl_->stats; }

}  // namespace parasim::gateway
