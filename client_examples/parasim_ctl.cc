// parasim-ctl: drive a parasim server from the command line (docs/clients.md).
//
//   parasim-ctl [--domain D] [--server ID] [--timeout S] [--loopback] [--json] COMMAND ...
//
// One subcommand per command of docs/protocol.md, plus `sub` (stream samples) and `get` (latest
// values). Human-readable output by default; --json prints one JSON object a line.
// Exit codes: 0 OK, 1 the server answered with an error code, 2 bad usage, 3 no server / timeout.
#include <signal.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "common/cli_checks.h"
#include "parasim/client/parasim_client.h"
#include "tools/connection.h"
#include "tools/format.h"

namespace {

namespace client = parasim::client;
namespace tools = parasim::tools;
using parasim::Status;
using parasim::StatusCode;
using parasim::StatusOr;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_interrupted{false};

void OnSignal(int) { g_interrupted = true; }

struct Globals {
  tools::ConnectionFlags connection;
  double timeout_s = 5.0;
  bool json = false;
  std::string client_id;

  std::chrono::milliseconds timeout() const {
    return std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000.0));
  }
};

void PrintError(const Globals& g, const Status& status) {
  if (g.json) std::printf("%s\n", tools::ToJson(status).c_str());
  std::fprintf(stderr, "parasim-ctl: %s\n", status.ToString().c_str());
}

std::unique_ptr<client::Client> MakeClient(const Globals& g) {
  return std::make_unique<client::Client>(tools::ClientOptionsFor(
      g.connection, g.client_id.empty() ? client::DefaultClientId("ctl") : g.client_id));
}

void PrintSessionsTable(const std::vector<client::SessionInfoSample>& sessions) {
  std::printf("%-20s %-9s %-20s %-16s %-6s %10s %8s\n", "SESSION", "STATUS", "CLOCK", "MISSION",
              "MODEL", "SIM_TIME_S", "RATE_HZ");
  for (const client::SessionInfoSample& s : sessions) {
    std::printf("%-20s %-9s %-20s %-16s %-6s %10.3f %8.1f\n", s.session_id.c_str(),
                client::ToString(s.status), client::ToString(s.clock_mode), s.mission_name.c_str(),
                s.model.c_str(), s.sim_time_s, s.stream_rate_hz);
    if (!s.fault_reason.empty()) std::printf("  fault: %s\n", s.fault_reason.c_str());
  }
}

void PrintReply(const Globals& g, client::CommandKind kind, const client::ReplyResult& r) {
  if (g.json) {
    std::printf("%s\n", tools::ToJson(r).c_str());
    return;
  }
  if (!r.ok()) {
    std::fprintf(stderr, "parasim-ctl: server '%s' answered %s to %s%s: %s\n", r.server_id.c_str(),
                 StatusCodeName(r.code), client::ToString(kind),
                 r.session_id.empty() ? "" : (" " + r.session_id).c_str(), r.message.c_str());
    return;
  }
  if (kind == client::CommandKind::kList) {
    if (r.sessions.empty()) {
      std::printf("no sessions on server '%s'\n", r.server_id.c_str());
    } else {
      PrintSessionsTable(r.sessions);
    }
    return;
  }
  std::printf("OK %s%s%s%s\n", client::ToString(kind),
              r.session_id.empty() ? "" : (" " + r.session_id).c_str(),
              r.message.empty() ? "" : ": ", r.message.c_str());  // a note (a FIRE repeated)
  if (!r.sessions.empty()) PrintSessionsTable(r.sessions);
  if (r.result_state) std::printf("%s\n", tools::ToLine(*r.result_state).c_str());
}

int RunCall(const Globals& g, const client::CommandRequest& request) {
  std::unique_ptr<client::Client> c = MakeClient(g);
  const StatusOr<client::ReplyResult> reply = c->Call(request, g.timeout());
  if (!reply.ok()) {
    PrintError(g, reply.status());
    return tools::ExitCodeFor(reply.status());
  }
  PrintReply(g, request.kind, reply.value());
  return reply->ok() ? tools::kExitOk : tools::kExitServerError;
}

// ------------------------------------------------------------------------------ sub, get

class LinePrinter {
 public:
  explicit LinePrinter(bool json) : json_(json) {}
  template <typename T>
  void Sample(const T& s) {
    Print(json_ ? tools::ToJson(s) : tools::ToLine(s));
    std::lock_guard<std::mutex> lock(mutex_);
    ++count_;
    cv_.notify_all();
  }
  void Gone(const client::SessionGone& g) {
    const std::string key = "parasim/" + g.server_id + "/" + g.session_id + "/info";
    if (json_) {
      tools::Json j;
      j.Begin()
          .Str("key", key)
          .Str("stream", "info")
          .Str("event", "gone")
          .Bool("disposed", g.disposed)
          .End();
      Print(j.str());
    } else {
      Print(key + (g.disposed ? " gone (deleted)" : " gone (no writer left)"));
    }
  }
  void Liveliness(const client::WriterLiveliness& l) {
    std::string key = "parasim/" + l.server_id + "/";
    if (!l.session_id.empty()) key += l.session_id + "/";
    key += client::ToString(l.stream);
    if (json_) {
      tools::Json j;
      j.Begin()
          .Str("key", key)
          .Str("stream", client::ToString(l.stream))
          .Str("event", "liveliness")
          .Bool("alive", l.alive)
          .End();
      Print(j.str());
    } else {
      Print(key + (l.alive ? " writer alive again" : " writer lost liveliness"));
    }
  }
  // Waits until `count` samples were printed (0: no limit), `until`, or an interrupt.
  bool Wait(std::uint64_t count, Clock::time_point until) {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!g_interrupted && Clock::now() < until) {
      if (count > 0 && count_ >= count) return true;
      cv_.wait_for(lock, std::chrono::milliseconds(50));
    }
    return count == 0 || count_ >= count;
  }

 private:
  void Print(const std::string& line) {
    std::lock_guard<std::mutex> lock(print_mutex_);
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  }
  bool json_;
  std::mutex print_mutex_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t count_ = 0;
};

int RunSub(const Globals& g, const std::string& key_expr, std::uint64_t count, double duration_s,
           bool best_effort, double max_rate_hz, int depth, bool frames) {
  std::unique_ptr<client::Client> c = MakeClient(g);
  LinePrinter printer(g.json);
  client::SubscriptionCallbacks cb;
  cb.on_state = [&](const client::StateSample& s) { printer.Sample(s); };
  cb.on_event = [&](const client::EventSample& s) { printer.Sample(s); };
  cb.on_info = [&](const client::SessionInfoSample& s) { printer.Sample(s); };
  cb.on_server_info = [&](const client::ServerInfoSample& s) { printer.Sample(s); };
  cb.on_session_gone = [&](const client::SessionGone& s) { printer.Gone(s); };
  cb.on_liveliness = [&](const client::WriterLiveliness& l) { printer.Liveliness(l); };
  client::SubscribeOptions options;
  options.best_effort_state = best_effort;
  options.max_state_rate_hz = max_rate_hz;
  options.state_history_depth = depth;
  options.state_frames = frames;
  StatusOr<client::Subscription> sub = c->Subscribe(key_expr, cb, options);
  if (!sub.ok()) {
    PrintError(g, sub.status());
    return tools::ExitCodeFor(sub.status());
  }
  if (sub->streams().empty()) {
    std::fprintf(stderr,
                 "parasim-ctl: '%s' matches no parasim key (keys are parasim/<server>/<session>/"
                 "{state,events,info} and parasim/<server>/server); nothing will arrive\n",
                 key_expr.c_str());
  }
  const Clock::time_point until =
      duration_s > 0
          ? Clock::now() + std::chrono::milliseconds(static_cast<long long>(duration_s * 1000.0))
          : Clock::time_point::max();
  const bool complete = printer.Wait(count, until);
  sub.value().Stop();
  if (!complete && !g_interrupted) {
    std::fprintf(stderr, "parasim-ctl: fewer than %llu samples within %.3g s\n",
                 static_cast<unsigned long long>(count), duration_s);
    return tools::kExitNoServer;
  }
  return tools::kExitOk;
}

int RunGet(const Globals& g, const std::string& key_expr) {
  std::unique_ptr<client::Client> c = MakeClient(g);
  const StatusOr<client::GetResult> got = c->Get(key_expr, g.timeout());
  if (!got.ok()) {
    PrintError(g, got.status());
    return tools::ExitCodeFor(got.status());
  }
  for (const auto& s : got->servers)
    std::printf("%s\n", (g.json ? tools::ToJson(s) : tools::ToLine(s)).c_str());
  for (const auto& s : got->sessions)
    std::printf("%s\n", (g.json ? tools::ToJson(s) : tools::ToLine(s)).c_str());
  for (const auto& s : got->states)
    std::printf("%s\n", (g.json ? tools::ToJson(s) : tools::ToLine(s)).c_str());
  for (const auto& s : got->events)
    std::printf("%s\n", (g.json ? tools::ToJson(s) : tools::ToLine(s)).c_str());
  // What was printed is partial: say which servers did not answer (stderr, the output stays
  // one sample per line).
  for (const auto& u : got->unanswered) {
    std::fprintf(stderr, "parasim-ctl: incomplete: server '%s' did not answer: %s\n",
                 u.server_id.c_str(), u.reason.c_str());
  }
  if (got->empty()) {
    std::fprintf(stderr, "parasim-ctl: nothing matched '%s' within %.3g s (%d writers matched)\n",
                 key_expr.c_str(), g.timeout_s, got->matched_writers);
    return tools::kExitNoServer;
  }
  return tools::kExitOk;
}

// `progress`: a campaign session's progress (docs/campaign.md, "In the server"), and with `runs`
// each run's outcome as it finishes (its RUN_FINISHED event).
int RunProgress(const Globals& g, const std::string& id, bool wait, bool runs) {
  std::unique_ptr<client::Client> c = MakeClient(g);
  std::mutex print_mutex;
  auto print = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(print_mutex);
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  std::atomic<long> runs_printed{0};
  std::optional<client::Subscription> events;
  if (runs) {
    client::SubscriptionCallbacks cb;
    cb.on_event = [&](const client::EventSample& e) {
      const std::optional<client::RunFinished> r = client::ParseRunFinished(e);
      if (!r) return;
      if (g.json) {
        tools::Json j;
        j.Begin()
            .Str("key", e.key_expr())
            .Str("stream", "events")
            .Str("kind", "RUN_FINISHED")
            .Uint("seq", e.seq)
            .Int("run_index", r->run)
            .Num("ground_time_s", r->ground_time_s)
            .Num("ground_north_m", r->ground_north_m)
            .Num("ground_east_m", r->ground_east_m)
            .Num("touchdown_airspeed_m_s", r->touchdown_airspeed_m_s)
            .Num("touchdown_v_down_m_s", r->touchdown_v_down_m_s)
            .Num("peak_load_factor_g", r->peak_load_factor_g)
            .Int("anomalies", r->anomalies)
            .Str("status", r->status)
            .End();
        print(j.str());
      } else {
        char text[256];
        std::snprintf(text, sizeof text,
                      "run %ld %s: landed north %.1f m, east %.1f m; touchdown %.2f m/s "
                      "(v_down %.2f m/s)",
                      r->run, r->status.c_str(), r->ground_north_m, r->ground_east_m,
                      r->touchdown_airspeed_m_s, r->touchdown_v_down_m_s);
        print(e.key_expr() + " " + text);
      }
      ++runs_printed;
    };
    StatusOr<client::Subscription> sub =
        c->Subscribe("parasim/" + g.connection.server + "/" + id + "/events", cb);
    if (!sub.ok()) {
      PrintError(g, sub.status());
      return tools::ExitCodeFor(sub.status());
    }
    events.emplace(std::move(sub).value());
  }
  client::CampaignProgressReader reader = c->OpenCampaignProgress(id);
  if (Status s = reader.WaitForWriter(g.timeout()); !s.ok()) {
    PrintError(g, s);
    return tools::ExitCodeFor(s);
  }
  const Clock::time_point first_by = Clock::now() + g.timeout();
  bool seen = false;
  while (!g_interrupted) {
    for (const client::CampaignProgressSample& p : reader.Take()) {
      seen = true;
      print(g.json ? tools::ToJson(p) : tools::ToLine(p));
      const bool ended = p.status == client::SessionStatus::kFinished ||
                         p.status == client::SessionStatus::kFaulted;
      if (!wait || ended) {
        if (runs && ended) {
          // The last runs' events come on their own writer: give them a moment to arrive.
          const Clock::time_point by = Clock::now() + std::chrono::seconds(2);
          while (runs_printed < static_cast<long>(p.runs_done) && Clock::now() < by) {
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
          }
        }
        if (events) events->Stop();
        return p.status == client::SessionStatus::kFaulted ? tools::kExitServerError
                                                           : tools::kExitOk;
      }
    }
    if (!seen && Clock::now() > first_by) {
      std::fprintf(stderr,
                   "parasim-ctl: no progress of campaign '%s' within %.3g s (is it a "
                   "campaign session?)\n",
                   id.c_str(), g.timeout_s);
      return tools::kExitNoServer;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (events) events->Stop();
  return tools::kExitOk;
}

bool ReadFile(const std::string& path, std::string* out, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = "cannot read file '" + path + "'";
    return false;
  }
  std::ostringstream s;
  s << in.rdbuf();
  *out = s.str();
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Globals g;
  CLI::App app{
      "parasim-ctl: drive a parasim server over DDS: create and control simulation sessions, "
      "stream or read their state (docs/clients.md, docs/protocol.md)",
      "parasim-ctl"};
  app.fallthrough();  // global options may also follow the subcommand
  app.require_subcommand(1);
  app.add_option("--timeout,-t", g.timeout_s,
                 "Seconds to wait for the server (discovery and reply; for get: for data)")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  tools::AddConnectionFlags(&app, &g.connection);
  app.add_flag("--json", g.json, "One JSON object a line (for scripts)");
  app.add_option("--client-id", g.client_id, "Client id (default ctl-<host>-<pid>)");
  app.footer(
      "Exit codes: 0 OK; 1 the server answered with an error code (printed with its message);\n"
      "2 bad usage; 3 no server or timeout.\n"
      "Examples:\n"
      "  parasim-ctl --loopback create --mission ard --clock lockstep --id s1\n"
      "  parasim-ctl --loopback step s1 -n 100\n"
      "  parasim-ctl --loopback fire s1 mortar\n"
      "  parasim-ctl --loopback sub 'parasim/local/*/state' --count 10 --json\n"
      "  parasim-ctl --loopback get 'parasim/local/**'");

  std::function<int()> run;
  auto id_command = [&](const char* name, client::CommandKind kind, const char* help) {
    auto* sub = app.add_subcommand(name, help);
    auto id = std::make_shared<std::string>();
    sub->add_option("ID", *id, "Session id")->required();
    sub->callback([&g, &run, kind, id] {
      run = [&g, kind, id] {
        client::CommandRequest r;
        r.kind = kind;
        r.session_id = *id;
        return RunCall(g, r);
      };
    });
    return sub;
  };

  // create
  auto* create = app.add_subcommand(
      "create",
      "Create a session from a mission of the server (--mission) or a local mission file "
      "(--mission-file). Always allowed (up to the server's max_sessions); the new session is "
      "CREATED.");
  auto create_args = std::make_shared<client::CommandRequest>();
  auto mission_file = std::make_shared<std::string>();
  auto clock_text = std::make_shared<std::string>("realtime");
  auto* mission_opt = create->add_option("--mission", create_args->mission_name,
                                         "Mission name: config/missions/<NAME>.yaml of the server");
  auto* file_opt = create->add_option("--mission-file", *mission_file,
                                      "A mission YAML file, sent whole (mission_yaml)");
  mission_opt->excludes(file_opt);
  auto campaign_file = std::make_shared<std::string>();
  auto* campaign_opt = create->add_option(
      "--campaign", *campaign_file,
      "A Monte Carlo campaign file (docs/campaign.md), sent whole (campaign_yaml): a campaign "
      "session, whose runs the server makes after START; its mission path is relative to the "
      "server's missions folder. --model overrides the file's model");
  campaign_opt->excludes(mission_opt)->excludes(file_opt);
  create->add_option("--id", create_args->session_id, "Session id (default: the server chooses)");
  create->add_option("--clock", *clock_text, "realtime, afap (as fast as possible) or lockstep")
      ->capture_default_str()
      ->check(CLI::IsMember({"realtime", "afap", "lockstep"}));
  create->add_option("--time-scale", create_args->time_scale,
                     "Sim seconds per wall second in realtime mode, 0.1..100 (0: 1)");
  create->add_option("--rate", create_args->stream_rate_hz,
                     "State stream rate in Hz (0: server default, at most 1000)");
  create->add_option("--model", create_args->model,
                     "Flight-dynamics model: sm1 (parachutes on the flight path) or sm2 (6-DOF "
                     "canopies, distributed suspension, turbulence); default sm1. The server "
                     "checks it: another name is refused with the allowed values");
  create->callback([&] {
    run = [&] {
      client::CommandRequest r = *create_args;
      r.kind = client::CommandKind::kCreate;
      r.clock_mode = client::ParseClockMode(*clock_text).value_or(client::ClockMode::kRealTime);
      if (!campaign_file->empty()) {
        std::string error;
        if (!ReadFile(*campaign_file, &r.campaign_yaml, &error)) {
          std::fprintf(stderr, "parasim-ctl: %s\n", error.c_str());
          return tools::kExitUsage;
        }
        // Names the campaign in the server's messages (<name>.yaml:<line>: <field>: ...).
        r.mission_name = std::filesystem::path(*campaign_file).stem().string();
      } else if (!mission_file->empty()) {
        std::string error;
        if (!ReadFile(*mission_file, &r.mission_yaml, &error)) {
          std::fprintf(stderr, "parasim-ctl: %s\n", error.c_str());
          return tools::kExitUsage;
        }
        r.mission_name = std::filesystem::path(*mission_file).stem().string();
      } else if (r.mission_name.empty()) {
        std::fprintf(stderr,
                     "parasim-ctl create: give --mission NAME, --mission-file FILE or "
                     "--campaign FILE\n");
        return tools::kExitUsage;
      }
      return RunCall(g, r);
    };
  });

  // progress
  auto* progress = app.add_subcommand(
      "progress",
      "Show a campaign session's progress (runs done, not ok, the landing point's mean and "
      "sigma, touchdown speed): its latest, or with --wait every update until it is FINISHED "
      "(exit 0) or FAULTED (exit 1); --runs also prints each run's outcome as it finishes.");
  auto progress_id = std::make_shared<std::string>();
  auto progress_wait = std::make_shared<bool>(false);
  auto progress_runs = std::make_shared<bool>(false);
  progress->add_option("ID", *progress_id, "Session id of the campaign")->required();
  progress->add_flag("--wait", *progress_wait, "Follow it until it ends");
  progress->add_flag("--runs", *progress_runs, "Also print each finished run's outcome");
  progress->callback(
      [&] { run = [&] { return RunProgress(g, *progress_id, *progress_wait, *progress_runs); }; });

  id_command("start", client::CommandKind::kStart,
             "Start a CREATED session: RUNNING (realtime and afap sessions start advancing).");
  id_command("pause", client::CommandKind::kPause,
             "Pause a RUNNING session: PAUSED, simulated time stops. Prints the state.");
  id_command("resume", client::CommandKind::kResume,
             "Resume a PAUSED session: RUNNING from exactly where it stopped.");

  // step
  auto* step = app.add_subcommand(
      "step",
      "Advance by N output samples or by a duration of simulated time and print the state. "
      "Allowed for LOCKSTEP sessions (CREATED, RUNNING or PAUSED) and any PAUSED session.");
  auto step_id = std::make_shared<std::string>();
  auto step_n = std::make_shared<std::uint32_t>(1);
  auto step_duration = std::make_shared<double>(0.0);
  step->add_option("ID", *step_id, "Session id")->required();
  auto* n_opt = step->add_option("-n,--samples", *step_n, "Output samples to advance")
                    ->capture_default_str()
                    ->check(parasim::cli::kPositive);
  auto* d_opt = step->add_option("--duration", *step_duration, "Simulated seconds to advance")
                    ->check(parasim::cli::kPositive);
  n_opt->excludes(d_opt);
  step->callback([&] {
    run = [&] {
      client::CommandRequest r;
      r.kind = client::CommandKind::kStep;
      r.session_id = *step_id;
      if (*step_duration > 0) {
        r.step_duration_s = *step_duration;
      } else {
        r.step_samples = *step_n;
      }
      return RunCall(g, r);
    };
  });

  // run-until
  auto* until = app.add_subcommand(
      "run-until",
      "Advance until a simulated time, an altitude (descending through it) or a named event, "
      "or the end of the run, and print the state. Allowed as step.");
  auto until_id = std::make_shared<std::string>();
  auto until_args = std::make_shared<client::CommandRequest>();
  until->add_option("ID", *until_id, "Session id")->required();
  auto* condition = until->add_option_group("condition", "exactly one of");
  auto* t_opt = condition->add_option("--time", until_args->until_sim_time_s, "Simulated time, s");
  auto* h_opt = condition->add_option("--altitude", until_args->until_altitude_m, "Altitude, m");
  auto* e_opt = condition->add_option("--event", until_args->until_event, "Event name");
  condition->require_option(1);
  until->callback([&, t_opt, h_opt] {
    run = [&, t_opt, h_opt] {
      client::CommandRequest r = *until_args;
      r.kind = client::CommandKind::kRunUntil;
      r.session_id = *until_id;
      r.until_kind = t_opt->count() > 0   ? client::UntilKind::kSimTime
                     : h_opt->count() > 0 ? client::UntilKind::kAltitude
                                          : client::UntilKind::kEvent;
      return RunCall(g, r);
    };
  });
  (void)e_opt;

  // deploy, disreef, release, cut-bridle
  auto chute_command = [&](const char* name, client::CommandKind kind, const char* help) {
    auto* sub = app.add_subcommand(name, help);
    auto args = std::make_shared<client::CommandRequest>();
    args->kind = kind;
    sub->add_option("ID", args->session_id, "Session id")->required();
    sub->add_option("CHUTE", args->parachute_name, "Parachute name (as in the mission)")
        ->required();
    if (kind == client::CommandKind::kCutBridle) {
      args->bridle_count = 1;
      sub->add_option("-n,--count", args->bridle_count, "Bridle legs to cut")
          ->capture_default_str()
          ->check(CLI::Range(1, 65535));
    }
    sub->callback([&g, &run, args] { run = [&g, args] { return RunCall(g, *args); }; });
  };
  chute_command("deploy", client::CommandKind::kDeploy,
                "Deploy a parachute now, overriding the timeline. RUNNING or PAUSED sessions.");
  chute_command("disreef", client::CommandKind::kDisreef,
                "Move a parachute to its next reefing stage now. RUNNING or PAUSED sessions.");
  chute_command("release", client::CommandKind::kRelease,
                "Cut a parachute away now. RUNNING or PAUSED sessions.");
  chute_command("cut-bridle", client::CommandKind::kCutBridle,
                "Cut N bridle legs of a parachute now. RUNNING or PAUSED sessions.");

  // set
  auto* set = app.add_subcommand(
      "set",
      "Set a session parameter: time_scale (0.1..100), stream_rate_hz (0 < r <= 1000), wind "
      "(north_m_s,east_m_s: a steady wind at every altitude from now on). Any status but "
      "FAULTED.");
  auto set_args = std::make_shared<client::CommandRequest>();
  set_args->kind = client::CommandKind::kSet;
  set->add_option("ID", set_args->session_id, "Session id")->required();
  set->add_option("KEY", set_args->set_key, "time_scale, stream_rate_hz or wind")->required();
  set->add_option("VALUE", set_args->set_value, "The value, e.g. 2 or 3.5,-1")->required();
  set->callback([&] { run = [&] { return RunCall(g, *set_args); }; });

  id_command("reset", client::CommandKind::kReset,
             "Back to the initial state: CREATED, recording restarted. Any status.");
  id_command("delete", client::CommandKind::kDelete,
             "Remove a session; its info instance is disposed. Any status.");
  id_command("get-session", client::CommandKind::kGet,
             "Print one session's info and current state. Always allowed.");

  id_command("checkpoint", client::CommandKind::kCheckpoint,
             "Write the session's checkpoint now, next to its recording; prints the state it "
             "holds (its run is what restore --run names). Not FINISHED or FAULTED.");

  // restore
  auto* restore = app.add_subcommand(
      "restore",
      "A new session from the latest checkpoint of a run (--run N, a run of the server's data "
      "directory), or an OFFERED session taken back (ID without --run); PAUSED at the "
      "checkpoint: resume or step it.");
  auto restore_args = std::make_shared<client::CommandRequest>();
  restore_args->kind = client::CommandKind::kRestore;
  restore->add_option("ID", restore_args->session_id,
                      "The new session's id (empty: the server chooses), or the OFFERED one");
  restore->add_option("--run", restore_args->restore_run, "The run whose checkpoint to restore");
  restore->add_option("--mission", restore_args->mission_name,
                      "The server's mission to restore it with (default: the run's own)");
  restore->callback([&] { run = [&] { return RunCall(g, *restore_args); }; });

  // fire
  auto* fire = app.add_subcommand(
      "fire",
      "Fire a pyro channel of the session's mission (its `pyros`): its actions apply after the "
      "channel's delay, from the session's current simulated time (between the steps of a "
      "lockstep session: that step boundary). A channel fires once per run: firing it again is "
      "OK, fires nothing, and the reply says when it fired. CREATED, RUNNING or PAUSED "
      "sessions. Prints the state.");
  auto fire_args = std::make_shared<client::CommandRequest>();
  fire_args->kind = client::CommandKind::kFire;
  fire->add_option("ID", fire_args->session_id, "Session id")->required();
  fire->add_option("CHANNEL", fire_args->pyro_channel, "Pyro channel name (as in the mission)")
      ->required();
  fire->callback([&] { run = [&] { return RunCall(g, *fire_args); }; });

  auto* list = app.add_subcommand("list", "List the server's sessions. Always allowed.");
  list->callback([&] {
    run = [&] {
      client::CommandRequest r;
      r.kind = client::CommandKind::kList;
      return RunCall(g, r);
    };
  });

  // sub
  auto* sub = app.add_subcommand(
      "sub",
      "Stream the samples of a key expression, one line each (key expression, seq, sim time, "
      "then the main fields): e.g. 'parasim/local/*/state', 'parasim/**/events', "
      "'parasim/local/s1/*'. '*' is one level, '**' any number. Reads no command.");
  auto sub_key = std::make_shared<std::string>();
  auto sub_count = std::make_shared<std::uint64_t>(0);
  auto sub_duration = std::make_shared<double>(0.0);
  auto sub_best_effort = std::make_shared<bool>(false);
  auto sub_max_rate = std::make_shared<double>(0.0);
  auto sub_depth = std::make_shared<int>(1);
  auto sub_frames = std::make_shared<bool>(false);
  sub->add_option("--max-rate", *sub_max_rate,
                  "At most this many state samples per simulated second and session (a display's "
                  "own rate; 0: every sample)")
      ->check(parasim::cli::kNonNegative);
  sub->add_option("--depth", *sub_depth,
                  "State samples held per session until printed (1: newest only; more: lossless "
                  "at high stream rates)")
      ->check(CLI::Range(1, 10000));
  sub->add_option("KEYEXPR", *sub_key, "Key expression")->required();
  sub->add_option("--count,-c", *sub_count,
                  "Exit after N samples (exit 3 if --duration ends "
                  "first)");
  sub->add_option("--duration", *sub_duration, "Exit after S seconds")
      ->check(parasim::cli::kPositive);
  sub->add_flag("--best-effort", *sub_best_effort,
                "Live state only: best effort, no latest value on joining");
  sub->add_flag("--frames", *sub_frames,
                "Live state in the servers' frames (many sessions' samples a message: for "
                "hundreds of sessions); no latest value on joining")
      ->excludes("--best-effort");
  sub->callback([&] {
    run = [&] {
      return RunSub(g, *sub_key, *sub_count, *sub_duration, *sub_best_effort, *sub_max_rate,
                    *sub_depth, *sub_frames);
    };
  });

  // get
  auto* get = app.add_subcommand(
      "get",
      "Print the latest value of every instance matching a key expression (sessions' state and "
      "info, their last events, ServerInfo) and exit; 3 if nothing matched within --timeout.");
  auto get_key = std::make_shared<std::string>();
  get->add_option("KEYEXPR", *get_key, "Key expression")->required();
  get->callback([&] { run = [&] { return RunGet(g, *get_key); }; });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? tools::kExitOk : tools::kExitUsage;
  }
  if (!run) return tools::kExitUsage;

  tools::SetDdsLoggingFor(g.connection);
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  try {
    return run();
  } catch (const std::invalid_argument& e) {  // a bad --server or --client-id
    std::fprintf(stderr, "parasim-ctl: %s\n", e.what());
    return tools::kExitUsage;
  } catch (const std::exception& e) {  // DDS could not be set up
    std::fprintf(stderr, "parasim-ctl: cannot set up DDS: %s\n", e.what());
    return tools::kExitNoServer;
  }
}
