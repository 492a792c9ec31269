#include "gateway/hub.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace parasim::gateway {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

const std::vector<std::string>& RowLayout::StateKeys() {
  static const std::vector<std::string> keys = {"sim_time_s",   "north_m",      "east_m",
                                                "altitude_m",   "v_north_m_s",  "v_east_m_s",
                                                "v_down_m_s",   "airspeed_m_s", "e0",
                                                "e1",           "e2",           "e3",
                                                "roll_deg",     "pitch_deg",    "yaw_deg",
                                                "p_deg_s",      "q_deg_s",      "r_deg_s",
                                                "alpha_deg",    "beta_deg",     "flight_path_deg",
                                                "load_factor_g"};
  return keys;
}

const std::vector<std::string>& RowLayout::ParachuteKeys() {
  static const std::vector<std::string> keys = {
      "stage",          "status",           "drag_area_m2",    "drag_N",
      "riser_force_N",  "canopy_alpha_deg", "canopy_roll_deg", "canopy_pitch_deg",
      "canopy_yaw_deg", "bridle_force_N"};
  return keys;
}

int RowLayout::Column(const std::string& key) const {
  auto it = index.find(key);
  return it == index.end() ? -1 : it->second;
}

std::shared_ptr<const RowLayout> RowLayout::For(const std::vector<std::string>& parachutes) {
  // Few distinct sets of names exist (one per mission): share them.
  static std::mutex mutex;
  static std::map<std::vector<std::string>, std::shared_ptr<const RowLayout>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[parachutes];
  if (!slot) {
    auto l = std::make_shared<RowLayout>();
    l->parachutes = parachutes;
    l->keys = StateKeys();
    for (const std::string& c : parachutes) {
      for (const std::string& f : ParachuteKeys()) l->keys.push_back(c + "." + f);
    }
    for (std::size_t i = 0; i < l->keys.size(); ++i) l->index[l->keys[i]] = static_cast<int>(i);
    slot = std::move(l);
  }
  return slot;
}

StateRow ToRow(const client::StateSample& s, const RowLayout& layout) {
  StateRow r;
  r.run = s.run;
  r.seq = s.seq;
  r.wall_time_ns = s.wall_time_ns;
  r.values = {s.sim_time_s,   s.north_m,      s.east_m,
              s.altitude_m,   s.v_north_m_s,  s.v_east_m_s,
              s.v_down_m_s,   s.airspeed_m_s, s.e0,
              s.e1,           s.e2,           s.e3,
              s.roll_deg,     s.pitch_deg,    s.yaw_deg,
              s.p_deg_s,      s.q_deg_s,      s.r_deg_s,
              s.alpha_deg,    s.beta_deg,     s.flight_path_deg,
              s.load_factor_g};
  r.values.resize(layout.keys.size(), kNaN);
  std::size_t col = RowLayout::StateKeys().size();
  for (const std::string& name : layout.parachutes) {
    const auto it = std::find_if(s.parachutes.begin(), s.parachutes.end(),
                                 [&](const client::ParachuteState& p) { return p.name == name; });
    if (it != s.parachutes.end()) {
      const double v[] = {static_cast<double>(it->stage),
                          static_cast<double>(static_cast<int>(it->status)),
                          it->drag_area_m2,
                          it->drag_N,
                          it->riser_force_N,
                          it->canopy_alpha_deg,
                          it->canopy_roll_deg,
                          it->canopy_pitch_deg,
                          it->canopy_yaw_deg,
                          it->bridle_force_N};
      std::copy(std::begin(v), std::end(v), r.values.begin() + static_cast<long>(col));
    }
    col += RowLayout::ParachuteKeys().size();
  }
  return r;
}

Hub::Hub(HubOptions options) : options_(options) {}

Hub::SessionData* Hub::Find(const Id& id, bool create) {
  auto it = sessions_.find(id);
  if (it != sessions_.end()) return &it->second;
  if (!create) return nullptr;
  if (sessions_.size() >= options_.max_sessions) {
    ++stats_.sessions_refused;
    return nullptr;
  }
  return &sessions_[id];
}

void Hub::OnState(const client::StateSample& s) {
  std::vector<std::string> names;
  names.reserve(s.parachutes.size());
  for (const client::ParachuteState& p : s.parachutes) names.push_back(p.name);
  std::lock_guard<std::mutex> lock(mutex_);
  SessionData* d = Find({s.server_id, s.session_id}, true);
  if (d == nullptr) return;
  ++stats_.states;
  if (!d->layout || d->layout->parachutes != names) d->layout = RowLayout::For(names);
  StateRow row = ToRow(s, *d->layout);
  // A new run starts the drawing again (docs/protocol.md): its history replaces the old run's.
  if (!d->history.empty() && d->history.back().run != s.run) d->history.clear();
  // Only newer samples (a transient-local replay can repeat the newest).
  if (d->history.empty() || d->history.back().seq < s.seq) {
    d->history.push_back(row);
    while (d->history.size() > options_.history_samples) d->history.pop_front();
  }
  LatestState latest;
  latest.key = s.key_expr();
  latest.server_id = s.server_id;
  latest.session_id = s.session_id;
  latest.layout = d->layout;
  latest.row = std::move(row);
  latest.version = ++version_;
  d->latest = std::move(latest);
}

void Hub::OnEvent(const client::EventSample& e) {
  std::lock_guard<std::mutex> lock(mutex_);
  SessionData* d = Find({e.server_id, e.session_id}, true);
  if (d == nullptr) return;
  ++stats_.events;
  const bool repeated =
      std::any_of(d->events.begin(), d->events.end(),
                  [&](const client::EventSample& x) { return x.run == e.run && x.seq == e.seq; });
  if (repeated) return;
  d->events.push_back(e);
  while (d->events.size() > options_.history_events) d->events.pop_front();
  event_log_.emplace_back(next_event_++, e);
  while (event_log_.size() > options_.event_log) event_log_.pop_front();
  ++version_;
}

void Hub::OnInfo(const client::SessionInfoSample& i) {
  std::lock_guard<std::mutex> lock(mutex_);
  SessionData* d = Find({i.server_id, i.session_id}, true);
  if (d == nullptr) return;
  ++stats_.infos;
  d->info = i;
  ++catalog_version_;
  ++version_;
}

void Hub::OnSessionGone(const client::SessionGone& g) {
  std::lock_guard<std::mutex> lock(mutex_);
  // Deleted or no writer left: forget it (its recording, if any, still answers history).
  sessions_.erase({g.server_id, g.session_id});
  ++catalog_version_;
  ++version_;
}

void Hub::OnServerInfo(const client::ServerInfoSample& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  servers_[s.server_id] = s;
  ++catalog_version_;
  ++version_;
}

std::uint64_t Hub::version() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return version_;
}

std::uint64_t Hub::catalog_version() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return catalog_version_;
}

std::vector<LatestState> Hub::StatesChanged(const KeyExpr& pattern,
                                            std::uint64_t after_version) const {
  std::vector<LatestState> out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [id, d] : sessions_) {
    if (!d.latest || d.latest->version <= after_version) continue;
    if (!MatchesSessionKey(pattern, id.first, id.second, "state")) continue;
    out.push_back(*d.latest);
  }
  return out;
}

std::vector<client::EventSample> Hub::EventsSince(const KeyExpr& pattern, std::uint64_t* cursor,
                                                  std::size_t max, std::uint64_t* lost) const {
  std::vector<client::EventSample> out;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!event_log_.empty() && event_log_.front().first > *cursor + 1) {
    *lost += event_log_.front().first - *cursor - 1;
    *cursor = event_log_.front().first - 1;
  }
  for (const auto& [n, e] : event_log_) {
    if (n <= *cursor) continue;
    if (out.size() >= max) break;
    *cursor = n;
    if (MatchesSessionKey(pattern, e.server_id, e.session_id, "events")) out.push_back(e);
  }
  return out;
}

std::uint64_t Hub::EventCursor() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return next_event_ - 1;
}

std::vector<client::SessionInfoSample> Hub::Sessions(const KeyExpr& pattern) const {
  std::vector<client::SessionInfoSample> out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [id, d] : sessions_) {
    if (d.info && MatchesSessionKey(pattern, id.first, id.second, "info")) out.push_back(*d.info);
  }
  return out;
}

std::vector<client::ServerInfoSample> Hub::Servers(const KeyExpr& pattern) const {
  std::vector<client::ServerInfoSample> out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [id, s] : servers_) {
    if (MatchesServerKey(pattern, id, "server")) out.push_back(s);
  }
  return out;
}

Hub::History Hub::StateHistory(const std::string& server_id, const std::string& session_id,
                               std::int64_t from_ns, std::int64_t to_ns) const {
  History h;
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = sessions_.find({server_id, session_id});
  if (it == sessions_.end()) return h;
  const SessionData& d = it->second;
  h.layout = d.layout;
  h.info = d.info;
  if (!d.history.empty()) h.run = d.history.back().run;
  for (const StateRow& r : d.history) {
    if (r.wall_time_ns >= from_ns && r.wall_time_ns <= to_ns) h.rows.push_back(r);
  }
  return h;
}

std::vector<client::EventSample> Hub::EventHistory(const std::string& server_id,
                                                   const std::string& session_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = sessions_.find({server_id, session_id});
  if (it == sessions_.end()) return {};
  return {it->second.events.begin(), it->second.events.end()};
}

bool Hub::Knows(const std::string& server_id, const std::string& session_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sessions_.count({server_id, session_id}) != 0;
}

HubStats Hub::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  HubStats s = stats_;
  s.sessions = sessions_.size();
  for (const auto& [id, d] : sessions_) s.history_rows += d.history.size();
  return s;
}

}  // namespace parasim::gateway
