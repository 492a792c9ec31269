// A 1 kHz hardware-in-the-loop cycle against a real parasim-server over loopback (docs/hil.md):
// each cycle steps a LOCKSTEP session of the ARD-HIL mission by 1 ms (its IMU at 1 kHz), waits
// until the IMU's sample of the new step boundary is in (the sensor stream, not the reply's
// state), and sends one command (SET watchdog_s, a command that changes nothing of the
// trajectory, standing in for the rig's output), as a flight computer's loop does.
//
//   parasim_hil_loop_bench [--cycles 5000] [--server PATH]
//
// Reports per cycle, in microseconds (p50, p90, p99, max): the whole cycle, the STEP round trip,
// the wait for the sensor sample after the STEP's reply, and the command's round trip; and how
// many cycles would have overrun a 1 ms period.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_cli.h"
#include "parasim/client/parasim_client.h"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;
namespace client = parasim::client;

double Us(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

void Row(const char* what, const std::vector<double>& v) {
  std::printf("  %-34s %8zu %9.0f %9.0f %9.0f %9.0f\n", what, v.size(), Percentile(v, 0.5),
              Percentile(v, 0.9), Percentile(v, 0.99),
              v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()));
}

pid_t g_server = 0;

[[noreturn]] void Die(const std::string& why) {
  std::fprintf(stderr, "parasim_hil_loop_bench: %s\n", why.c_str());
  if (g_server > 0) kill(g_server, SIGKILL);
  std::exit(1);
}

}  // namespace

int main(int argc, char** argv) {
  int cycles = 5000;
  std::string server = PARASIM_SERVER_EXE;
  CLI::App app{
      "A 1 kHz hardware-in-the-loop cycle against a real parasim-server: STEP 1 ms, wait for the\n"
      "IMU's sample, send one command (docs/hil.md, bench/README.md)."};
  app.add_option("--cycles", cycles, "Cycles to time")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000000));
  app.add_option("--server", server, "The parasim-server executable to start")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  if (const std::optional<int> exit_code = parasim::bench::ParseCommandLine(app, argc, argv)) {
    return *exit_code;
  }
  client::SetDdsLogging(client::DdsLogging::kSilent);
  const int domain = 100 + static_cast<int>(getpid() % 50);
  const std::string server_id = "hilbench" + std::to_string(getpid());
  std::vector<std::string> sargv = {
      server,    "--loopback", "--domain", std::to_string(domain), "--server-id",
      server_id, "--data-dir", "",         "--log-level",          "warn"};
  std::vector<char*> args;
  for (auto& a : sargv) args.push_back(a.data());
  args.push_back(nullptr);
  if (posix_spawn(&g_server, server.c_str(), nullptr, nullptr, args.data(), environ) != 0) {
    Die("cannot start " + server);
  }

  // The ARD-HIL with its IMU at 1 kHz: the session's output interval becomes 1 ms.
  std::ifstream in(std::string(PARASIM_MISSIONS_DIR) + "/ard_hil.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::string from = "    rate_hz: 100\n    seed: 18";
  const std::size_t at = yaml.find(from);
  if (at == std::string::npos) Die("ard_hil.yaml has no IMU at 100 Hz to speed up");
  yaml.replace(at, from.size(), "    rate_hz: 1000\n    seed: 18");

  client::ClientOptions o;
  o.domain_id = domain;
  o.server_id = server_id;
  o.loopback_only = true;
  o.client_id = "hilbench-" + std::to_string(getpid());
  client::Client c(o);
  if (!c.WaitForServer(std::chrono::seconds(20)).ok()) Die("server not found");
  const std::string session = "hil";
  client::SensorReader sensors = c.OpenSensors(session);
  client::CreateRequest create;
  create.session_id = session;
  create.mission_name = "ard_hil_1khz";
  create.mission_yaml = yaml;
  create.clock_mode = client::ClockMode::kLockstep;
  const auto created = c.Create(create);
  if (!created.ok() || !created->ok()) Die("CREATE failed");
  if (!sensors.WaitForWriter(std::chrono::seconds(10)).ok()) Die("no sensors writer");

  std::vector<double> cycle_us, step_us, sensor_us, command_us;
  long overruns = 0, k = 0;
  double latest_imu_s = -1;
  auto one_cycle = [&](bool record) {
    const auto t0 = Clock::now();
    const auto stepped = c.Step(session, 1);
    const auto t1 = Clock::now();
    if (!stepped.ok() || !stepped->ok()) Die("STEP failed");
    ++k;
    const double boundary_s = 0.001 * static_cast<double>(k);
    while (latest_imu_s + 1e-7 < boundary_s) {
      for (const client::SensorReading& r : sensors.Take()) {
        if (r.sensor_name == "imu") latest_imu_s = std::max(latest_imu_s, r.sim_time_s);
      }
      if (Clock::now() - t1 > std::chrono::seconds(5)) Die("no IMU sample of the step");
    }
    const auto t2 = Clock::now();
    const auto set = c.Set(session, "watchdog_s", "1");
    const auto t3 = Clock::now();
    if (!set.ok() || !set->ok()) Die("SET failed");
    if (!record) return;
    cycle_us.push_back(Us(t3 - t0));
    step_us.push_back(Us(t1 - t0));
    sensor_us.push_back(Us(t2 - t1));
    command_us.push_back(Us(t3 - t2));
    if (t3 - t0 > std::chrono::milliseconds(1)) ++overruns;
  };
  for (int i = 0; i < 200; ++i) one_cycle(false);
  for (int i = 0; i < cycles; ++i) one_cycle(true);

  std::printf("HIL loop over loopback: %d cycles of STEP 1 ms, IMU sample, command (after 200)\n",
              cycles);
  std::printf("  %-34s %8s %9s %9s %9s %9s\n", "", "cycles", "p50 us", "p90 us", "p99 us",
              "max us");
  Row("cycle (step + sensors + command)", cycle_us);
  Row("STEP round trip", step_us);
  Row("sensor sample after the reply", sensor_us);
  Row("command round trip", command_us);
  std::printf("  cycles over 1 ms: %ld of %d (%.1f %%)\n", overruns, cycles,
              100.0 * static_cast<double>(overruns) / cycles);
  (void)c.Delete(session);
  kill(g_server, SIGTERM);
  waitpid(g_server, nullptr, 0);
  return 0;
}
