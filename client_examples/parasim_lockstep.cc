// parasim-lockstep: the hardware-in-the-loop pattern (docs/clients.md). A HIL rig owns the clock:
// it creates a LOCKSTEP session (or attaches to one), and advances it one step at a time, each
// STEP answered with the state after it. This program does N such steps and reports the step
// round trip as the rig sees it (from the call to the reply, microseconds: p50, p90, p99, max)
// and the final state.
//
//   parasim-lockstep [--domain D] [--server ID] [--loopback] [--session ID | --mission NAME]
//                    [--steps N] [--samples-per-step K] [--warmup W] [--keep] [--json]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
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

// The q-quantile of sorted values (nearest rank).
double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  const std::size_t rank =
      static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  tools::ConnectionFlags connection;
  bool json = false;
  bool keep = false;
  std::string session;
  std::string mission = "ard";
  std::uint32_t steps = 100;
  std::uint32_t samples_per_step = 1;
  std::uint32_t warmup = 5;
  double timeout_s = 10;

  CLI::App app{
      "parasim-lockstep: hardware-in-the-loop example: step a LOCKSTEP session N times and "
      "report the step round-trip latency and the final state",
      "parasim-lockstep"};
  tools::AddConnectionFlags(&app, &connection);
  auto* session_opt = app.add_option(
      "--session", session,
      "Attach to this session (LOCKSTEP, or any PAUSED session) instead of creating one");
  app.add_option("--mission", mission, "Mission of the session to create")
      ->capture_default_str()
      ->excludes(session_opt);
  app.add_option("--steps,-n", steps, "STEP commands to time")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  app.add_option("--samples-per-step,-k", samples_per_step, "Output samples per STEP")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  app.add_option("--warmup", warmup, "Untimed STEPs first")->capture_default_str();
  app.add_flag("--keep", keep, "Keep the session this program created (default: delete it)");
  app.add_flag("--json", json, "One JSON object with the results");
  app.add_option("--timeout,-t", timeout_s, "Seconds to wait for the server and for each reply")
      ->capture_default_str()
      ->check(parasim::cli::kPositive);
  app.footer(
      "Exit codes: 0 OK; 1 the server answered a command with an error; 2 bad usage; 3 no "
      "server or timeout.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? tools::kExitOk : tools::kExitUsage;
  }
  tools::SetDdsLoggingFor(connection);
  const auto timeout = std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000));

  // A failed call: its exit code, after saying why.
  auto fail = [&](const char* what, const StatusOr<client::ReplyResult>& r) {
    if (!r.ok()) {
      if (json) std::printf("%s\n", tools::ToJson(r.status()).c_str());
      std::fprintf(stderr, "parasim-lockstep: %s: %s\n", what, r.status().ToString().c_str());
      return tools::ExitCodeFor(r.status());
    }
    if (json) std::printf("%s\n", tools::ToJson(r.value()).c_str());
    std::fprintf(stderr, "parasim-lockstep: %s: the server answered %s: %s\n", what,
                 parasim::StatusCodeName(r->code), r->message.c_str());
    return tools::kExitServerError;
  };

  try {
    client::Client c(tools::ClientOptionsFor(connection, client::DefaultClientId("lockstep")));
    const auto t0 = Clock::now();
    if (parasim::Status s = c.WaitForServer(timeout); !s.ok()) {
      if (json) std::printf("%s\n", tools::ToJson(s).c_str());
      std::fprintf(stderr, "parasim-lockstep: %s\n", s.ToString().c_str());
      return tools::kExitNoServer;
    }
    const double discovery_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

    bool created = false;
    if (session.empty()) {
      client::CreateRequest create;
      create.mission_name = mission;
      create.clock_mode = client::ClockMode::kLockstep;
      const StatusOr<client::ReplyResult> r = c.Create(create, timeout);
      if (!r.ok() || !r->ok()) return fail("CREATE", r);
      session = r->session_id;
      created = true;
    } else {
      const StatusOr<client::ReplyResult> r = c.GetSession(session, timeout);
      if (!r.ok() || !r->ok()) return fail("GET", r);
    }

    std::vector<double> us;
    us.reserve(steps);
    client::ReplyResult last;
    int rc = tools::kExitOk;
    for (std::uint32_t i = 0; i < warmup + steps; ++i) {
      const auto start = Clock::now();
      const StatusOr<client::ReplyResult> r = c.Step(session, samples_per_step, timeout);
      const double elapsed_us =
          std::chrono::duration<double, std::micro>(Clock::now() - start).count();
      if (!r.ok() || !r->ok()) {
        rc = fail("STEP", r);  // e.g. FAILED_PRECONDITION once the run has finished
        break;
      }
      if (i >= warmup) us.push_back(elapsed_us);
      last = r.value();
    }

    std::vector<double> sorted = us;
    std::sort(sorted.begin(), sorted.end());
    double mean = 0;
    for (double v : us) mean += v;
    if (!us.empty()) mean /= static_cast<double>(us.size());
    if (json) {
      tools::Json j;
      j.Begin()
          .Str("server_id", connection.server)
          .Str("session_id", session)
          .Bool("created", created)
          .Uint("steps", us.size())
          .Uint("samples_per_step", samples_per_step)
          .Num("discovery_ms", discovery_ms)
          .BeginObject("latency_us")
          .Num("p50", Quantile(sorted, 0.50))
          .Num("p90", Quantile(sorted, 0.90))
          .Num("p99", Quantile(sorted, 0.99))
          .Num("max", sorted.empty() ? 0 : sorted.back())
          .Num("mean", mean)
          .End();
      if (last.result_state) j.Raw("final_state", tools::ToJson(*last.result_state));
      j.End();
      std::printf("%s\n", j.str().c_str());
    } else {
      std::printf("session %s on server %s: %zu steps of %u sample(s) (%u untimed first)\n",
                  session.c_str(), connection.server.c_str(), us.size(), samples_per_step, warmup);
      std::printf("step round trip, us: p50 %.0f  p90 %.0f  p99 %.0f  max %.0f  (mean %.0f)\n",
                  Quantile(sorted, 0.50), Quantile(sorted, 0.90), Quantile(sorted, 0.99),
                  sorted.empty() ? 0.0 : sorted.back(), mean);
      if (last.result_state) {
        std::printf("final state: %s\n", tools::ToLine(*last.result_state).c_str());
      }
    }

    if (created && !keep) {
      const StatusOr<client::ReplyResult> r = c.Delete(session, timeout);
      if (!r.ok() || !r->ok()) {
        const int delete_rc = fail("DELETE", r);
        if (rc == tools::kExitOk) rc = delete_rc;
      }
    }
    return rc;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "parasim-lockstep: %s\n", e.what());
    return tools::kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parasim-lockstep: cannot set up DDS: %s\n", e.what());
    return tools::kExitNoServer;
  }
}
