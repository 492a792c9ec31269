// parasim-monitor: a live view of the sessions of one parasim server (docs/clients.md).
//
//   parasim-monitor [--domain D] [--server ID] [--loopback] [--pattern KEYEXPR]
//                   [--once | --plain] [--rate HZ] [--timeout S]
//
// One row per session: id, status, clock mode, sim time, altitude, airspeed, load factor and the
// parachutes' status and reefing stage (and, for SM2 canopies, their angle of attack and pitch:
// tools::ParachuteSummary). On a terminal the view is redrawn in place (ANSI) at
// --rate Hz; --once / --plain print one snapshot (the latest values, as `parasim-ctl get` reads
// them) and exit; with stdout not a terminal, a plain snapshot is printed every second.
// "SERVER LOST" is shown when the server's writers lose liveliness. The monitor only reads: any
// number of them can run at once.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/cli_checks.h"
#include "parasim/client/parasim_client.h"
#include "tools/connection.h"
#include "tools/format.h"

namespace {

namespace client = parasim::client;
namespace tools = parasim::tools;
using parasim::StatusOr;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_interrupted{false};
void OnSignal(int) { g_interrupted = true; }

struct Row {
  std::optional<client::SessionInfoSample> info;
  std::optional<client::StateSample> state;
  bool lost = false;  // its writers lost liveliness
};

// Everything the view shows; filled from the client's dispatch thread (the callbacks), drawn
// from the main thread.
class Model {
 public:
  using Key = std::pair<std::string, std::string>;  // server id, session id

  void State(const client::StateSample& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    Row& row = rows_[{s.server_id, s.session_id}];
    row.state = s;
    row.lost = false;
    // A server whose samples arrive is alive, whatever a liveliness status said: under an
    // as-fast-as-possible session the server's liveliness messages can come late (its cores
    // are busy) while its data flows, and Fast DDS then reports a live writer as lost.
    lost_servers_.erase(s.server_id);
  }
  void Info(const client::SessionInfoSample& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    Row& row = rows_[{s.server_id, s.session_id}];
    row.info = s;
    row.lost = false;
    lost_servers_.erase(s.server_id);
  }
  void Server(const client::ServerInfoSample& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    servers_[s.server_id] = s;
  }
  void Gone(const client::SessionGone& g) {
    std::lock_guard<std::mutex> lock(mutex_);
    rows_.erase({g.server_id, g.session_id});
  }
  void Liveliness(const client::WriterLiveliness& l) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (l.stream == client::Stream::kServerInfo) {
      if (l.alive) {
        lost_servers_.erase(l.server_id);
      } else {
        lost_servers_.emplace(l.server_id, "its ServerInfo writer lost liveliness");
      }
      return;
    }
    auto it = rows_.find({l.server_id, l.session_id});
    if (it != rows_.end()) it->second.lost = !l.alive;
  }
  void ServerLost(const std::string& server_id, const std::string& reason) {
    std::lock_guard<std::mutex> lock(mutex_);
    lost_servers_[server_id] = reason;
  }
  void ServerAlive(const std::string& server_id) {
    std::lock_guard<std::mutex> lock(mutex_);
    lost_servers_.erase(server_id);
  }

  // The whole view as text; `ansi` adds colours.
  std::string Render(const std::string& title, bool ansi) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const char* bold = ansi ? "\x1b[1m" : "";
    const char* red = ansi ? "\x1b[1;31m" : "";
    const char* dim = ansi ? "\x1b[2m" : "";
    const char* reset = ansi ? "\x1b[0m" : "";
    std::string out;
    char line[1024];
    std::snprintf(line, sizeof line, "%s%s%s\n", bold, title.c_str(), reset);
    out += line;
    for (const auto& [id, s] : servers_) {
      std::snprintf(line, sizeof line, "server %s: parasim %s, %u/%u sessions, max %.0f Hz\n",
                    id.c_str(), s.version.c_str(), s.session_count, s.max_sessions,
                    s.max_stream_rate_hz);
      out += line;
    }
    for (const auto& [id, reason] : lost_servers_) {
      std::snprintf(line, sizeof line, "%sSERVER LOST: %s: %s%s\n", red, id.c_str(), reason.c_str(),
                    reset);
      out += line;
    }
    std::set<std::string> server_ids;
    for (const auto& [key, row] : rows_) server_ids.insert(key.first);
    const bool show_server = server_ids.size() > 1;
    std::snprintf(line, sizeof line, "%s%s%-16s %-9s %-19s %9s %9s %9s %6s  %s%s\n", bold,
                  show_server ? "SERVER           " : "", "SESSION", "STATUS", "CLOCK", "SIM_T_S",
                  "ALT_M", "AIRSPD_MS", "LOAD_G", "PARACHUTES", reset);
    out += line;
    if (rows_.empty()) {
      out += std::string(dim) + (servers_.empty() ? "(waiting for data)" : "(no sessions)") +
             reset + "\n";
    }
    for (const auto& [key, row] : rows_) {
      const bool lost = row.lost || lost_servers_.count(key.first) != 0;
      std::string server_col;
      if (show_server) {
        std::snprintf(line, sizeof line, "%-16s ", key.first.c_str());
        server_col = line;
      }
      const char* status = row.info ? client::ToString(row.info->status) : "?";
      const char* clock = row.info ? client::ToString(row.info->clock_mode) : "?";
      std::string numbers = "        -         -         -      -";
      std::string chutes = "-";
      if (row.state) {
        std::snprintf(line, sizeof line, "%9.3f %9.1f %9.2f %6.2f", row.state->sim_time_s,
                      row.state->altitude_m, row.state->airspeed_m_s, row.state->load_factor_g);
        numbers = line;
        chutes = tools::ParachuteSummary(row.state->parachutes);
      }
      std::snprintf(line, sizeof line, "%s%s%-16s %-9s %-19s %s  %s%s%s\n", lost ? dim : "",
                    server_col.c_str(), key.second.c_str(), status, clock, numbers.c_str(),
                    chutes.c_str(), lost ? "  [lost]" : "", lost ? reset : "");
      out += line;
      if (row.info && !row.info->fault_reason.empty()) {
        out += std::string("    ") + red + "fault: " + row.info->fault_reason + reset + "\n";
      }
    }
    return out;
  }

  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return rows_.size() + servers_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::map<Key, Row> rows_;
  std::map<std::string, client::ServerInfoSample> servers_;
  std::map<std::string, std::string> lost_servers_;
};

std::string Title(const std::string& pattern, int domain) {
  char when[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(when, sizeof when, "%H:%M:%S", std::localtime(&now));
  return "parasim-monitor  " + pattern + "  domain " + std::to_string(domain) + "  " + when;
}

}  // namespace

int main(int argc, char** argv) {
  tools::ConnectionFlags connection;
  std::string pattern;
  bool once = false;
  bool plain = false;
  double rate_hz = 4;
  double timeout_s = 3;

  CLI::App app{
      "parasim-monitor: a live view of the sessions of a parasim server (status, clock mode, "
      "simulated time, altitude, airspeed, load factor, parachutes), redrawn in place on a "
      "terminal; shows SERVER LOST when the server's writers lose liveliness",
      "parasim-monitor"};
  tools::AddConnectionFlags(&app, &connection);
  app.add_option("--pattern,-p", pattern,
                 "Key expression of what to show instead of one server's sessions, e.g. "
                 "'parasim/**' (all servers) or 'parasim/*/s1/*' (default parasim/<server>/**)");
  app.add_flag("--once", once, "Print one snapshot and exit (0 if anything was found, else 3)");
  app.add_flag("--plain", plain, "Like --once (no ANSI codes)");
  app.add_option("--rate", rate_hz, "Redraws per second on a terminal")
      ->capture_default_str()
      ->check(CLI::Range(2.0, 5.0));
  app.add_option("--timeout,-t", timeout_s, "Seconds to wait for data (--once)")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  app.footer("Exit codes: 0 OK; 2 bad usage; 3 nothing found (--once) or DDS unavailable.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? tools::kExitOk : tools::kExitUsage;
  }
  if (pattern.empty()) pattern = "parasim/" + connection.server + "/**";
  tools::SetDdsLoggingFor(connection);

  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  try {
    client::Client c(tools::ClientOptionsFor(connection, client::DefaultClientId("monitor")));
    Model model;

    if (once || plain) {
      const StatusOr<client::GetResult> got =
          c.Get(pattern, std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000)));
      if (!got.ok()) {
        std::fprintf(stderr, "parasim-monitor: %s\n", got.status().ToString().c_str());
        return tools::ExitCodeFor(got.status());
      }
      for (const auto& s : got->servers) model.Server(s);
      for (const auto& s : got->sessions) model.Info(s);
      for (const auto& s : got->states) model.State(s);
      bool read_only_found = false;
      if (c.WaitForServer(std::chrono::milliseconds(0)).code() ==
          parasim::StatusCode::kPermissionDenied) {
        // A client that may not command (the monitor role under DDS Security, docs/security.md)
        // gets no LIST or GET answers: the latest values of the transient-local info and state
        // streams stand in for them, read until every session seen has both and nothing new
        // came for 300 ms. The wait until then is the timeout's: each session's writers are
        // discovered anew for this subscription, which DDS Security can take seconds to do,
        // the info's and the state's each in its own time. A server that says it holds no
        // session has nothing to wait for.
        std::uint64_t sessions_held = 0;
        for (const auto& s : got->servers) sessions_held += s.session_count;
        client::PullStreams pull;
        pull.info = client::PullOptions::Latest();
        pull.state = client::PullOptions::Latest();
        StatusOr<client::Subscription> latest = c.Subscribe(pattern, pull);
        if (latest.ok()) {
          const auto deadline = std::chrono::steady_clock::now() +
                                std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000));
          auto quiet_since = std::chrono::steady_clock::now();
          uint64_t seen = 0;
          auto both_seen = [&] {
            std::set<std::string> with_info, with_state;
            for (const auto& s : latest->infos().LatestAll()) with_info.insert(s.session_id);
            for (const auto& s : latest->states().LatestAll()) with_state.insert(s.session_id);
            return !with_info.empty() && with_info == with_state;
          };
          while (sessions_held > 0 && std::chrono::steady_clock::now() < deadline &&
                 (std::chrono::steady_clock::now() - quiet_since < std::chrono::milliseconds(300) ||
                  !both_seen())) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            const uint64_t now_seen = latest->infos().pushed() + latest->states().pushed();
            if (now_seen != seen) quiet_since = std::chrono::steady_clock::now();
            seen = now_seen;
          }
          for (const auto& s : latest->infos().LatestAll()) model.Info(s);
          for (const auto& s : latest->states().LatestAll()) model.State(s);
          read_only_found = seen > 0;
        }
      }
      std::fputs(model.Render(Title(pattern, connection.domain), false).c_str(), stdout);
      if (got->empty() && !read_only_found) {
        std::fprintf(stderr, "parasim-monitor: nothing matched '%s' within %.3g s\n",
                     pattern.c_str(), timeout_s);
        return tools::kExitNoServer;
      }
      return tools::kExitOk;
    }

    c.OnServerLost([&](const client::ServerLost& l) { model.ServerLost(l.server_id, l.reason); },
                   [&](const std::string& id) { model.ServerAlive(id); });
    client::SubscriptionCallbacks cb;
    cb.on_state = [&](const client::StateSample& s) { model.State(s); };
    cb.on_info = [&](const client::SessionInfoSample& s) { model.Info(s); };
    cb.on_server_info = [&](const client::ServerInfoSample& s) { model.Server(s); };
    cb.on_session_gone = [&](const client::SessionGone& g) { model.Gone(g); };
    cb.on_liveliness = [&](const client::WriterLiveliness& l) { model.Liveliness(l); };
    StatusOr<client::Subscription> sub = c.Subscribe(pattern, cb);
    if (!sub.ok()) {
      std::fprintf(stderr, "parasim-monitor: %s\n", sub.status().ToString().c_str());
      return tools::ExitCodeFor(sub.status());
    }

    const bool terminal = isatty(STDOUT_FILENO) != 0;
    const auto period = terminal ? std::chrono::milliseconds(static_cast<long long>(1000 / rate_hz))
                                 : std::chrono::milliseconds(1000);
    if (terminal) std::fputs("\x1b[?25l\x1b[2J", stdout);  // hide the cursor, clear
    while (!g_interrupted) {
      const std::string view = model.Render(Title(pattern, connection.domain), terminal);
      if (terminal) {
        // Home, the view with every line cleared to its end, then clear the rest of the screen.
        std::printf("\x1b[H%s\x1b[J", tools::ClearingLineEnds(view).c_str());
      } else {
        std::printf("%s\n", view.c_str());
      }
      std::fflush(stdout);
      const auto next = Clock::now() + period;
      while (!g_interrupted && Clock::now() < next) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    if (terminal) std::fputs("\x1b[?25h\n", stdout);  // show the cursor again
    sub.value().Stop();
    return tools::kExitOk;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "parasim-monitor: %s\n", e.what());
    return tools::kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parasim-monitor: cannot set up DDS: %s\n", e.what());
    return tools::kExitNoServer;
  }
}
