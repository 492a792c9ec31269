// Faults that must not take the server down (issue: "nothing lost on a crash"), each with the
// real parasim-server as a separate process: a reply reader that never reads, a client killed in
// the middle of its request, a full disk under the recordings (a small tmpfs in a private mount
// namespace), and a link cut between two network namespaces, the server in one and its client in
// the other. The last two need root (they skip with a message without it).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "integration/client_support.h"
#include "parasim/client/parasim_client.h"
#include "process.h"

namespace parasim {
namespace {

using namespace std::chrono_literals;
using client::Client;
using client::ClockMode;
using client::CreateRequest;
using client::SessionStatus;

const std::string kServerExe = PARASIM_SERVER_EXE;
const std::string kCtlExe = PARASIM_CTL_EXE;
const std::string kFloodExe = PARASIM_FLOOD_EXE;
const std::string kSource = PARASIM_SOURCE_DIR;

std::string Temp(const std::string& name) {
  return ::testing::TempDir() + "/parasim_faults_" + name + "_" + std::to_string(getpid());
}

std::vector<std::string> ServerArgs(const std::string& id, int domain, const std::string& data) {
  return {kServerExe,       "--loopback",
          "--domain",       std::to_string(domain),
          "--server-id",    id,
          "--data-dir",     data,
          "--missions-dir", kSource + "/config/missions",
          "--log-level",    "info"};
}

using testing::Must;

std::unique_ptr<Client> MakeClient(int domain, const std::string& server_id) {
  return testing::ConnectedClient(domain, server_id, "faults");
}

CreateRequest Session(const std::string& id, ClockMode mode, const std::string& model = "sm1") {
  CreateRequest c;
  c.session_id = id;
  c.mission_name = "ard";
  c.model = model;
  c.clock_mode = mode;
  return c;
}

double ResidentBytes(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      double kb = 0;
      in >> kb;
      return kb * 1024;
    }
    in.ignore(1 << 12, '\n');
  }
  return 0;
}

// A command line run through the shell; its exit code.
int Shell(const std::string& command) {
  const int rc = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// ---------------------------------------------------------------------------------------------

// A peer whose reply reader holds 16 replies and never takes one (reliable, keep-all: it then
// acknowledges nothing more) sends 2,000 LISTs. The server's reply writer must not block on it:
// another client's commands are answered at once all along, and the server's memory stays
// bounded. Then the peer leaves, and the server must serve on.
//
// With a volatile reply writer the last part failed in most runs: when the peer's participant
// went away, the server deadlocked inside Fast DDS 2.9 and never answered again, nor stopped on
// SIGTERM (the discovery thread, in StatefulWriter::matched_reader_remove -> check_acked_status
// -> remove_change, holding the writer's locator selector and waiting for the flow controller;
// the flow controller's thread, resending the replies the peer never acknowledged, holding the
// flow controller and waiting for that locator selector in RTPSMessageGroup::send). The reply
// writer is transient-local now, which never removes a reply on acknowledgement, so that
// matched_reader_remove no longer reaches the flow controller (docs/transport.md, "Known
// faults"). Also: `command_flood D ID c 2000 silent 4` against a server, then any command.
TEST(ServerFaultsTest, AReplyReaderThatNeverReadsHoldsUpNoOneElse) {
  const std::string id = "silent" + std::to_string(getpid());
  const int domain = testing::TestDomain(120);
  testing::Process server(ServerArgs(id, domain, Temp("silent")), Temp("silent") + ".log");
  ASSERT_TRUE(server.WaitForLog("ready", 20s)) << server.Log();
  auto c = MakeClient(domain, id);
  Must(c->Create(Session("ls", ClockMode::kLockstep)));
  const double rss_before = ResidentBytes(server.pid());
  testing::Process silent({kFloodExe, std::to_string(domain), id, "silent", "2000", "silent", "12"},
                          Temp("silent") + "_flood.log");
  ASSERT_TRUE(silent.WaitForLog("WRITTEN", 30s)) << silent.Log();
  // While it holds its reader: 40 STEPs of another client, each answered promptly.
  std::chrono::nanoseconds worst{0};
  for (int i = 0; i < 40; ++i) {
    const client::ReplyResult r = Must(c->Step("ls", 1, 5s));
    worst = std::max(worst, r.round_trip);
    std::this_thread::sleep_for(100ms);
  }
  const double rss_during = ResidentBytes(server.pid());
  std::printf(
      "worst STEP round trip while a reader never reads: %.1f ms; server RSS %.1f -> "
      "%.1f MiB\n",
      worst.count() * 1e-6, rss_before / (1 << 20), rss_during / (1 << 20));
  EXPECT_LT(worst, 1000ms) << "a reply waited for the reader that never reads";
  EXPECT_LT(rss_during, rss_before + 64.0 * (1 << 20));
  const std::optional<int> code = silent.Wait(60s);
  ASSERT_TRUE(code.has_value()) << silent.Log();
  EXPECT_NE(silent.Log().find("SILENT 2000 HELD 16"), std::string::npos) << silent.Log();
  // After it left: the server serves on.
  EXPECT_NEAR(Must(c->Step("ls", 1)).result_state->sim_time_s, 0.41, 1e-9);
  EXPECT_FALSE(server.Exited());
  server.Terminate();
  EXPECT_EQ(server.Wait(20s), std::optional<int>(0)) << server.Log();
}

// The ARD mission's text with the capsule's mass replaced by `mass`.
std::string ArdWithMass(const std::string& mass) {
  std::ifstream in(kSource + "/config/missions/ard.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::string from = "mass_kg: 2716 ";
  const size_t at = yaml.find(from);
  EXPECT_NE(at, std::string::npos);
  return yaml.replace(at, from.size(), "mass_kg: " + mass + " ");
}

// A genuine solver failure in one session, nothing injected: a capsule of 1 g under the ARD's
// aerodynamics and parachutes. The loader takes it (a mass must be positive, and is), but the
// drag decelerates it at some 10^8 g, and SUNDIALS IDA's corrector fails to converge on the
// first steps however small they get (IDASolve returns IDA_CONV_FAIL, -4). Its session must go
// FAULTED with IDA's own reason, in the reply, GET and its info and event streams; a lockstep
// session on the same server, stepped before and after, runs on to the ground with its stream
// whole; and the server answers every command meanwhile and stops cleanly. (Found by trying:
// tolerances at the loader's floor of 1e-14 only make the step collapse, which the integrator
// reports itself, not IDA; a riser 10^9 times stiffer, or a pitching moment 10^9 times larger,
// IDA integrates.)
TEST(ServerFaultsTest, ASolverFailureFaultsItsSessionAndNoOtherOne) {
  const std::string id = "idafail" + std::to_string(getpid());
  const int domain = testing::TestDomain(125);
  testing::Process server(ServerArgs(id, domain, Temp("idafail")), Temp("idafail") + ".log");
  ASSERT_TRUE(server.WaitForLog("ready", 20s)) << server.Log();
  auto c = MakeClient(domain, id);
  // Every call may wait long: the machine the tests share can be loaded far beyond its cores.
  constexpr std::chrono::milliseconds kPatient = 90s;
  std::mutex mutex;
  std::vector<client::StateSample> states;  // of "ground"
  std::vector<client::EventSample> events;
  std::vector<client::SessionInfoSample> infos;
  client::SubscriptionCallbacks callbacks;
  callbacks.on_state = [&](const client::StateSample& s) {
    std::lock_guard<std::mutex> lock(mutex);
    if (s.session_id == "ground") states.push_back(s);
  };
  callbacks.on_event = [&](const client::EventSample& e) {
    std::lock_guard<std::mutex> lock(mutex);
    events.push_back(e);
  };
  callbacks.on_info = [&](const client::SessionInfoSample& i) {
    std::lock_guard<std::mutex> lock(mutex);
    infos.push_back(i);
  };
  auto sub = c->Subscribe("parasim/" + id + "/*/*", callbacks);
  ASSERT_TRUE(sub.ok()) << sub.status().ToString();

  Must(c->Create(Session("ground", ClockMode::kLockstep), kPatient));
  CreateRequest light = Session("light", ClockMode::kLockstep);
  light.mission_name = "featherweight";
  light.mission_yaml = ArdWithMass("1.0e-3");
  Must(c->Create(light, kPatient));  // valid on load
  EXPECT_NEAR(Must(c->RunUntilTime("ground", 30, 60s)).result_state->sim_time_s, 30, 1e-9);

  const StatusOr<client::ReplyResult> failed = c->Step("light", 10, 30s);
  ASSERT_TRUE(failed.ok()) << failed.status().ToString();
  EXPECT_EQ(failed->code, StatusCode::kSessionFaulted) << failed->message;
  auto ida_reason = [](const std::string& text) {
    return text.find("IDA::IDASolve (-4)") != std::string::npos &&
           text.find("the corrector convergence failed repeatedly") != std::string::npos;
  };
  EXPECT_TRUE(ida_reason(failed->message)) << failed->message;
  const client::ReplyResult got = Must(c->GetSession("light", kPatient));
  ASSERT_EQ(got.sessions.size(), 1u);
  EXPECT_EQ(got.sessions[0].status, SessionStatus::kFaulted);
  EXPECT_TRUE(ida_reason(got.sessions[0].fault_reason)) << got.sessions[0].fault_reason;
  const StatusOr<client::ReplyResult> again = c->Step("light", 1, kPatient);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->code, StatusCode::kFailedPrecondition) << again->message;

  // The other session, and the server, go on: LIST, then the healthy session to the ground in
  // STEPs of 20 s, each STEP's last sample on the stream before the next STEP (the state
  // stream keeps a session's newest sample: nothing overwrites it until the next STEP).
  const client::ReplyResult listed = Must(c->List(kPatient));
  EXPECT_EQ(listed.sessions.size(), 2u);
  auto newest_seq = [&]() {
    std::lock_guard<std::mutex> lock(mutex);
    return states.empty() ? uint64_t{0} : states.back().seq;
  };
  std::vector<uint64_t> replied;  // the seq of each STEP's result
  client::ReplyResult landed;
  for (int i = 0; i < 400; ++i) {
    landed = Must(c->Step("ground", 2000, kPatient));
    if (!landed.result_state) break;
    replied.push_back(landed.result_state->seq);
    const auto until = std::chrono::steady_clock::now() + 10s;
    while (newest_seq() < replied.back() && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(5ms);
    }
    if (landed.sessions.empty() || landed.sessions[0].status == SessionStatus::kFinished) break;
  }
  ASSERT_TRUE(landed.result_state.has_value());
  const client::ReplyResult ground = Must(c->GetSession("ground", kPatient));
  EXPECT_EQ(ground.sessions.at(0).status, SessionStatus::kFinished);
  EXPECT_TRUE(ground.sessions.at(0).fault_reason.empty());
  EXPECT_GT(replied.size(), 10u);

  // The streams: the fault on the faulted session's info and events; the healthy session's
  // states in order, of one run, finite, every STEP's result among them, the last the landing.
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  auto seen = [&]() {
    std::lock_guard<std::mutex> lock(mutex);
    bool info = false, event = false;
    for (const client::SessionInfoSample& i : infos) {
      info |= i.session_id == "light" && i.status == SessionStatus::kFaulted &&
              ida_reason(i.fault_reason);
    }
    for (const client::EventSample& e : events) {
      event |= e.session_id == "light" && e.name == "fault" &&
               e.kind == client::EventKind::kSessionFault && ida_reason(e.message);
    }
    return info && event && !states.empty() && states.back().seq == landed.result_state->seq;
  };
  while (!seen() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(50ms);
  EXPECT_TRUE(seen()) << "the fault on the info and event streams, and the last state";
  {
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_FALSE(states.empty());
    for (size_t i = 1; i < states.size(); ++i) {
      EXPECT_GT(states[i].seq, states[i - 1].seq) << i;
      EXPECT_GE(states[i].sim_time_s, states[i - 1].sim_time_s) << i;
      EXPECT_EQ(states[i].run, states[0].run) << i;
      EXPECT_TRUE(std::isfinite(states[i].altitude_m)) << i;
    }
    std::set<uint64_t> streamed;
    for (const client::StateSample& st : states) streamed.insert(st.seq);
    size_t missing = 0;
    for (uint64_t seq : replied) missing += streamed.count(seq) == 0;
    EXPECT_EQ(missing, 0u) << "of " << replied.size() << " STEP results, not on the stream";
    EXPECT_EQ(states.back().sim_time_s, landed.result_state->sim_time_s);
    EXPECT_LT(states.back().altitude_m, 1.0);
    for (const client::EventSample& e : events) {
      EXPECT_FALSE(e.session_id == "ground" && e.kind == client::EventKind::kSessionFault)
          << e.name << ": " << e.message;
    }
  }
  // A new session is served as ever; SIGTERM stops the server cleanly.
  Must(c->Create(Session("after", ClockMode::kLockstep), kPatient));
  EXPECT_NEAR(Must(c->Step("after", 10, kPatient)).result_state->sim_time_s, 0.1, 1e-9);
  EXPECT_FALSE(server.Exited());
  server.Terminate();
  EXPECT_EQ(server.Wait(20s), std::optional<int>(0)) << server.Log();
}

// parasim-ctl sends a RUN_UNTIL to the ground of an SM2 session (seconds of work) and is killed
// with SIGKILL before the reply. The command still runs to its end; its reply goes to no one,
// and the server serves the next command of the session and of others at once.
TEST(ServerFaultsTest, AClientKilledInTheMiddleOfItsRequestLeavesTheServerServing) {
  const std::string id = "midreq" + std::to_string(getpid());
  const int domain = testing::TestDomain(121);
  testing::Process server(ServerArgs(id, domain, Temp("midreq")), Temp("midreq") + ".log");
  ASSERT_TRUE(server.WaitForLog("ready", 20s)) << server.Log();
  auto c = MakeClient(domain, id);
  Must(c->Create(Session("long", ClockMode::kLockstep, "sm2")));
  Must(c->Create(Session("other", ClockMode::kLockstep)));
  testing::Process ctl({kCtlExe, "--loopback", "--domain", std::to_string(domain), "--server", id,
                        "--timeout", "120", "run-until", "long", "--altitude", "-1e9"},
                       Temp("midreq") + "_ctl.log");
  // Killed once the command is under way (the session has left t = 0).
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  double t = 0;
  while (t <= 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    StatusOr<client::ReplyResult> g = c->GetSession("long");  // answered between slices
    if (g.ok() && g->result_state) t = g->result_state->sim_time_s;
  }
  ASSERT_GT(t, 0) << "the RUN_UNTIL did not start";
  ctl.Kill();
  ASSERT_TRUE(ctl.Wait(5s).has_value());
  // Another session is answered at once, and the killed client's command goes on to the end.
  const client::ReplyResult step = Must(c->Step("other", 10, 5s));
  EXPECT_LT(step.round_trip, 1000ms);
  SessionStatus status = SessionStatus::kRunning;
  const auto until = std::chrono::steady_clock::now() + 120s;
  while (status != SessionStatus::kFinished && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(200ms);
    StatusOr<client::ReplyResult> g = c->GetSession("long");
    if (g.ok() && g->ok() && !g->sessions.empty()) status = g->sessions[0].status;
  }
  EXPECT_EQ(status, SessionStatus::kFinished) << "the killed client's RUN_UNTIL reached the ground";
  const client::ReplyResult after = Must(c->Step("other", 1, 5s));
  EXPECT_NEAR(after.result_state->sim_time_s, 0.11, 1e-9);
  EXPECT_FALSE(server.Exited());
  server.Terminate();
  EXPECT_EQ(server.Wait(20s), std::optional<int>(0)) << server.Log();
}

// ---------------------------------------------------------------------------------------------
// A full disk: the server's data directory is a 1 MiB tmpfs, mounted in a mount namespace of the
// server's own (unshare -m), so nothing on the machine sees it. The test reads it through
// /proc/<server>/root, which resolves paths in the server's mount namespace.

struct DiskFullServer {
  std::unique_ptr<testing::Process> process;
  std::string data;  // as the server sees it
  std::string seen_from_here;
};

std::optional<DiskFullServer> StartOnSmallDisk(const std::string& id, int domain,
                                               const std::string& policy) {
  DiskFullServer s;
  s.data = Temp("disk_" + policy);
  std::filesystem::remove_all(s.data);
  std::filesystem::create_directories(s.data);
  if (Shell("unshare -m --propagation private sh -c 'mount -t tmpfs -o size=1m tmpfs " + s.data +
            "'") != 0) {
    return std::nullopt;
  }
  std::string command = "mount -t tmpfs -o size=1m parasim-full " + s.data + " && exec";
  for (const std::string& a : ServerArgs(id, domain, s.data + "/data")) command += " '" + a + "'";
  command += " --recording-failure " + policy;
  s.process = std::make_unique<testing::Process>(
      std::vector<std::string>{"/usr/bin/unshare", "-m", "--propagation", "private", "sh", "-c",
                               command},
      Temp("disk_" + policy) + ".log");
  EXPECT_TRUE(s.process->WaitForLog("ready", 20s)) << s.process->Log();
  s.seen_from_here = "/proc/" + std::to_string(s.process->pid()) + "/root" + s.data + "/data";
  return s;
}

struct Events {
  std::mutex mutex;
  std::vector<client::EventSample> events;
  std::optional<client::EventSample> Named(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const client::EventSample& e : events) {
      if (e.name == name) return e;
    }
    return std::nullopt;
  }
};

client::SubscriptionCallbacks Collect(Events* events) {
  client::SubscriptionCallbacks callbacks;
  callbacks.on_event = [events](const client::EventSample& e) {
    std::lock_guard<std::mutex> lock(events->mutex);
    events->events.push_back(e);
  };
  return callbacks;
}

// A data directory the server cannot make, a missions folder that is not there, a negative
// session limit: the server says which and exits 2 at once, instead of serving and failing each
// session's recording (or each CREATE by mission name) later, or serving without a limit.
TEST(ServerFaultsTest, AServerWhoseSetUpIsUnusableSaysWhyAndDoesNotStart) {
  const std::string file = Temp("plain_file");
  std::ofstream(file) << "not a folder\n";
  const int domain = testing::TestDomain(124);
  struct Case {
    std::vector<std::string> flags;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--data-dir", file + "/recordings"},
       "error: command line: data_dir: '" + file +
           "/recordings' cannot be created: Not a directory"},
      {{"--missions-dir", file + "/missions"},
       "error: command line: missions_dir: '" + file +
           "/missions' is not a folder (it does not exist)"},
      {{"--max-sessions", "-5"},
       "--max-sessions: `-5` is not allowed: a finite number greater than 0"},
      {{"--bulk-policy", "fifo"}, "error: command line: bulk_policy: 'fifo'; allowed: nice, idle"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> argv = {
        kServerExe,    "--loopback", "--domain",    std::to_string(domain),
        "--server-id", "folders",    "--log-level", "info"};
    argv.insert(argv.end(), c.flags.begin(), c.flags.end());
    testing::Process server(argv, Temp("folders.log"));
    EXPECT_EQ(server.Wait(10s), std::optional<int>(2)) << server.Log();
    EXPECT_NE(server.Log().find(c.message), std::string::npos) << server.Log();
    EXPECT_EQ(server.Log().find("ready"), std::string::npos) << server.Log();
  }
  std::filesystem::remove(file);
}

TEST(ServerFaultsTest, ADiskFullForRecordingsIsReportedAndTheSessionRunsOnByDefault) {
  const std::string id = "full" + std::to_string(getpid());
  const int domain = testing::TestDomain(122);
  std::optional<DiskFullServer> server = StartOnSmallDisk(id, domain, "continue");
  if (!server) GTEST_SKIP() << "cannot mount a tmpfs in a private mount namespace (needs root)";
  auto c = MakeClient(domain, id);
  Events events;
  auto sub = c->Subscribe("parasim/" + id + "/*/events", Collect(&events));
  ASSERT_TRUE(sub.ok()) << sub.status().ToString();
  Must(c->Create(Session("big", ClockMode::kLockstep)));
  // About 400 bytes a row at 100 Hz: 1 MiB holds about 26 s. Stepped to 60 s: full on the way.
  const client::ReplyResult stepped = Must(c->RunUntilTime("big", 60, 60s));
  EXPECT_NEAR(stepped.result_state->sim_time_s, 60, 0.011) << "the session ran on";
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!events.Named("recording_failed") && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(50ms);
  }
  const std::optional<client::EventSample> failed = events.Named("recording_failed");
  ASSERT_TRUE(failed.has_value()) << "no recording_failed event";
  EXPECT_EQ(failed->kind, client::EventKind::kSessionFault);
  EXPECT_NE(failed->message.find("No space left on device"), std::string::npos) << failed->message;
  EXPECT_NE(failed->message.find("keeps running"), std::string::npos) << failed->message;
  const client::ReplyResult info = Must(c->GetSession("big"));
  EXPECT_EQ(info.sessions.at(0).status, SessionStatus::kRunning);
  // The recording ends on a whole row, up to where the disk was full.
  std::vector<std::string> runs;
  for (const auto& e : std::filesystem::directory_iterator(server->seen_from_here + "/big")) {
    runs.push_back(e.path().string());
  }
  ASSERT_EQ(runs.size(), 1u);
  std::ifstream in(runs[0] + "/state.csv", std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  const std::string csv = text.str();
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv.back(), '\n') << "cut back to its last whole row";
  const long rows = std::count(csv.begin(), csv.end(), '\n') - 1;
  EXPECT_GT(rows, 100);
  EXPECT_LT(rows, 6000) << "the disk was full before 60 s";
  // The server serves on: another session, stepped.
  Must(c->Create(Session("small", ClockMode::kLockstep)));
  EXPECT_NEAR(Must(c->Step("small", 10)).result_state->sim_time_s, 0.1, 1e-9);
  EXPECT_FALSE(server->process->Exited());
  server->process->Terminate();
  EXPECT_EQ(server->process->Wait(20s), std::optional<int>(0)) << server->process->Log();
}

TEST(ServerFaultsTest, ADiskFullPausesTheSessionWhenConfiguredTo) {
  const std::string id = "fullp" + std::to_string(getpid());
  const int domain = testing::TestDomain(123);
  std::optional<DiskFullServer> server = StartOnSmallDisk(id, domain, "pause");
  if (!server) GTEST_SKIP() << "cannot mount a tmpfs in a private mount namespace (needs root)";
  auto c = MakeClient(domain, id);
  Events events;
  auto sub = c->Subscribe("parasim/" + id + "/*/events", Collect(&events));
  ASSERT_TRUE(sub.ok()) << sub.status().ToString();
  CreateRequest rt = Session("rt", ClockMode::kRealTime);
  rt.time_scale = 50;  // fills the disk in about half a second
  Must(c->Create(rt));
  Must(c->Start("rt"));
  SessionStatus status = SessionStatus::kRunning;
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (status == SessionStatus::kRunning && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(100ms);
    const client::ReplyResult g = Must(c->GetSession("rt"));
    if (!g.sessions.empty()) status = g.sessions[0].status;
  }
  EXPECT_EQ(status, SessionStatus::kPaused) << "paused by the full disk";
  const std::optional<client::EventSample> failed = events.Named("recording_failed");
  ASSERT_TRUE(failed.has_value());
  EXPECT_NE(failed->message.find("PAUSED"), std::string::npos) << failed->message;
  // (The message is cut at the wire's 256 characters, inside the reason.)
  EXPECT_NE(failed->message.find("No space left"), std::string::npos) << failed->message;
  // Paused: simulated time stands still. RESUME runs it on, unrecorded.
  const double t_paused = Must(c->GetSession("rt")).result_state->sim_time_s;
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(Must(c->GetSession("rt")).result_state->sim_time_s, t_paused);
  Must(c->Resume("rt"));
  std::this_thread::sleep_for(500ms);
  const client::ReplyResult resumed = Must(c->GetSession("rt"));
  EXPECT_EQ(resumed.sessions.at(0).status, SessionStatus::kRunning);
  EXPECT_GT(resumed.result_state->sim_time_s, t_paused + 5);
  EXPECT_FALSE(server->process->Exited());
  server->process->Terminate();
  EXPECT_EQ(server->process->Wait(20s), std::optional<int>(0)) << server->process->Log();
}

// ---------------------------------------------------------------------------------------------
// A link cut between two network namespaces: the server in one, its clients (parasim-ctl) in the
// other, joined by a veth pair with loopback-range addresses (127.100.<k>.1 and .2, routed with
// route_localnet; the namespaces have no other interface up, so nothing else is reachable and
// shared memory is not used: the loopback profile's UDP transport, bound to the namespace's
// address). The link is set down for 6 s, longer than the liveliness leases, and up again.

class NetnsLink {
 public:
  NetnsLink() {
    const std::string k = std::to_string(getpid() % 250);
    server_ns_ = "parasim-s" + std::to_string(getpid());
    client_ns_ = "parasim-c" + std::to_string(getpid());
    server_if_ = "pvs" + std::to_string(getpid());
    client_if_ = "pvc" + std::to_string(getpid());
    server_ip_ = "127.100." + k + ".1";
    client_ip_ = "127.100." + k + ".2";
    ok_ = Shell("ip netns add " + server_ns_) == 0 && Shell("ip netns add " + client_ns_) == 0 &&
          Shell("ip link add " + server_if_ + " type veth peer name " + client_if_) == 0 &&
          Shell("ip link set " + server_if_ + " netns " + server_ns_) == 0 &&
          Shell("ip link set " + client_if_ + " netns " + client_ns_) == 0 &&
          Configure(server_ns_, server_if_, server_ip_) &&
          Configure(client_ns_, client_if_, client_ip_);
  }
  ~NetnsLink() {
    Shell("ip netns del " + server_ns_);  // the veth pair goes with it
    Shell("ip netns del " + client_ns_);
  }
  bool ok() const { return ok_; }
  std::vector<std::string> InServer(std::vector<std::string> argv) const {
    return In(server_ns_, std::move(argv));
  }
  std::vector<std::string> InClient(std::vector<std::string> argv) const {
    return In(client_ns_, std::move(argv));
  }
  bool SetLink(bool up) const {
    return Shell("ip netns exec " + server_ns_ + " ip link set " + server_if_ +
                 (up ? " up" : " down")) == 0;
  }
  // The loopback QoS profile, with this side's address instead of 127.0.0.1 (the transport's
  // interface) and the other side's as the initial peer.
  std::string QosFile(bool server_side) const {
    std::ifstream in(kSource + "/config/qos/parasim_qos.xml");
    std::stringstream text;
    text << in.rdbuf();
    std::string xml = text.str();
    const std::string own = server_side ? server_ip_ : client_ip_;
    const std::string peer = server_side ? client_ip_ : server_ip_;
    const std::string white = "<interfaceWhiteList>\n          <address>127.0.0.1</address>";
    const size_t w = xml.find(white);
    EXPECT_NE(w, std::string::npos);
    if (w != std::string::npos) {
      xml.replace(w, white.size(),
                  "<interfaceWhiteList>\n          <address>" + own + "</address>");
    }
    xml = std::regex_replace(xml, std::regex("<address>127\\.0\\.0\\.1</address>"),
                             "<address>" + peer + "</address>");
    const std::string path = Temp(server_side ? "qos_server.xml" : "qos_client.xml");
    std::ofstream(path) << xml;
    return path;
  }

 private:
  static bool Configure(const std::string& ns, const std::string& ifname, const std::string& ip) {
    const std::string exec = "ip netns exec " + ns + " ";
    return Shell(exec + "sysctl -qw net.ipv4.conf.all.route_localnet=1") == 0 &&
           Shell(exec + "ip addr add " + ip + "/24 dev " + ifname) == 0 &&
           Shell(exec + "ip link set " + ifname + " up") == 0 &&
           Shell(exec + "sysctl -qw net.ipv4.conf." + ifname + ".route_localnet=1") == 0;
  }
  static std::vector<std::string> In(const std::string& ns, std::vector<std::string> argv) {
    argv.insert(argv.begin(), {"/usr/sbin/ip", "netns", "exec", ns});
    return argv;
  }
  bool ok_ = false;
  std::string server_ns_, client_ns_, server_if_, client_if_, server_ip_, client_ip_;
};

TEST(ServerFaultsTest, ALinkCutBetweenNetworkNamespacesIsSurvivedAndRecoveredFrom) {
  NetnsLink link;
  if (!link.ok()) {
    GTEST_SKIP() << "cannot create network namespaces and a veth pair (needs root and "
                    "iproute2)";
  }
  const std::string id = "netns" + std::to_string(getpid());
  const std::string domain = std::to_string(testing::TestDomain(124));
  std::vector<std::string> server_args = ServerArgs(id, std::stoi(domain), Temp("netns"));
  server_args.push_back("--qos-file");
  server_args.push_back(link.QosFile(true));
  testing::Process server(link.InServer(server_args), Temp("netns") + ".log");
  ASSERT_TRUE(server.WaitForLog("ready", 20s)) << server.Log();
  const std::string client_qos = link.QosFile(false);
  int calls = 0;
  auto ctl = [&](std::vector<std::string> args, double timeout_s = 5) {
    std::vector<std::string> argv = {
        kCtlExe, "--loopback", "--qos-file", client_qos,  "--domain",
        domain,  "--server",   id,           "--timeout", std::to_string(timeout_s),
        "--json"};
    argv.insert(argv.end(), args.begin(), args.end());
    auto p = std::make_unique<testing::Process>(
        link.InClient(argv), Temp("netns_ctl" + std::to_string(++calls)) + ".log");
    return p;
  };
  auto run = [&](std::vector<std::string> args, double timeout_s = 5) {
    auto p = ctl(std::move(args), timeout_s);
    const std::optional<int> code =
        p->Wait(std::chrono::milliseconds(static_cast<long>((timeout_s + 20) * 1000)));
    return std::make_pair(code.value_or(-1), p->Log());
  };
  // Across the link: a real-time session created and started from the client's namespace, and a
  // subscriber to its state for the whole test.
  auto [created, created_log] = run(
      {"create", "--id", "rt", "--mission", "ard", "--clock", "realtime", "--time-scale", "2"}, 15);
  ASSERT_EQ(created, 0) << created_log << server.Log();
  ASSERT_EQ(run({"start", "rt"}).first, 0);
  auto sub = ctl({"sub", "parasim/" + id + "/rt/state", "--duration", "40"}, 5);
  std::this_thread::sleep_for(3s);

  ASSERT_TRUE(link.SetLink(false));
  const auto cut_at = std::chrono::steady_clock::now();
  // Cut: a command from the client's side finds no server (exit 3).
  auto [during, during_log] = run({"list"}, 2);
  EXPECT_EQ(during, 3) << during_log;
  std::this_thread::sleep_for(6s - (std::chrono::steady_clock::now() - cut_at));
  EXPECT_FALSE(server.Exited()) << server.Log();
  ASSERT_TRUE(link.SetLink(true));

  // Recovered: within 20 s a command goes through again, and the session ran on through the cut
  // (simulated time at 2x: more than 2 * 6 s since the cut).
  std::optional<double> t_after;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (!t_after && std::chrono::steady_clock::now() < deadline) {
    auto [code, log] = run({"get-session", "rt"}, 3);
    std::smatch m;
    if (code == 0 && std::regex_search(log, m, std::regex("\"sim_time_s\":([0-9.]+)"))) {
      t_after = std::stod(m[1]);
    }
  }
  ASSERT_TRUE(t_after.has_value()) << "no command got through within 20 s of the link's return";
  const double recovery_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - cut_at).count() - 6;
  std::printf("a command went through %.1f s after the link came back; sim time %.2f s\n",
              recovery_s, *t_after);
  EXPECT_GT(*t_after, 3 * 2 + 6 * 2 - 1.0);
  // The subscriber, in the client's namespace all along, receives samples again: its last one is
  // later than the cut.
  std::this_thread::sleep_for(3s);
  sub->Terminate();
  sub->Wait(10s);
  const std::string streamed = sub->Log();
  double last_t = 0;
  const std::regex time_of(R"(sim_time_s[": =]+([0-9]+\.[0-9]+))");
  for (auto it = std::sregex_iterator(streamed.begin(), streamed.end(), time_of);
       it != std::sregex_iterator(); ++it) {
    last_t = std::max(last_t, std::stod((*it)[1]));
  }
  EXPECT_GT(last_t, 3 * 2 + 6 * 2 - 1.0)
      << streamed.substr(streamed.size() > 800 ? streamed.size() - 800 : 0);
  EXPECT_FALSE(server.Exited());
  server.Terminate();
  EXPECT_EQ(server.Wait(20s), std::optional<int>(0)) << server.Log();
}

}  // namespace
}  // namespace parasim
