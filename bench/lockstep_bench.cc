// Lockstep step round trip (command to reply with the state) against a bare Fast DDS ping-pong of
// the same sample sizes, measured in the same run on the same machine.
//
//   parasim_lockstep_bench [--steps 10000] [--server PATH] [--bulk-threads N] [--bulk-spare-cpu]
//                          [--bulk-policy nice|idle] [--cpu-partition MODE]
//
// 1. Bare ping-pong: this program starts a copy of itself as the "pong" process; the ping side
//    writes a Command sample (as a client does) on the command topic, the pong side answers each
//    with a Reply carrying one State and one SessionInfo (the size of a real STEP reply), both
//    with parasim's command/reply QoS profiles, over loopback.
// 2. parasim: a real parasim-server process; the client library creates a LOCKSTEP session of
//    the ARD mission and sends STEP (1 sample) commands, timing each Call.
// The two are interleaved in blocks of 100 round trips, so that both see the same machine.
// 3. The same STEP while a second client runs RUN_UNTIL to the ground on an SM2 session of the
//    same server, again and again (sessions are actors: it must not wait for that work),
//    interleaved in blocks of 100 with the bare ping-pong beside the same load (what the
//    machine does to any DDS round trip while the server's bulk work takes a core).
// 4. The server's own share, in this process without DDS: the same STEP (1 sample) run by the
//    session manager on the calling thread, and submitted to its scheduler (a worker thread runs
//    it and completes it), so that the round trip above splits into the step, the hand-off to a
//    worker, and the transport.
// Reports p50, p90, p99 and max in microseconds, the ratios parasim / bare at p50 and p99
// (target: 1.3) and loaded / idle at p99 (target: 2).
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bench_cli.h"
#include "null_sink.h"
#include "parasim.h"
#include "parasim/client/parasim_client.h"
#include "percentile.h"
#include "session/session_manager.h"
#include "transport/fastdds_log.h"
#include "transport/participant.h"
#include "transport/qos.h"
#include "transport/topics.h"

extern char** environ;

namespace {

namespace dds = eprosima::fastdds::dds;
namespace transport = parasim::transport;
using Clock = std::chrono::steady_clock;

using parasim::bench::Percentile;

void Report(const char* what, const std::vector<double>& us) {
  std::printf("  %-34s %8zu %9.1f %9.1f %9.1f %9.1f\n", what, us.size(), Percentile(us, 0.5),
              Percentile(us, 0.9), Percentile(us, 0.99), *std::max_element(us.begin(), us.end()));
}

// One side of the bare ping-pong: a loopback participant with a reader of `in` and a writer of
// `out` in partition parasim/pingpong, with parasim's QoS profiles for those roles, and a WaitSet
// on the reader's data.
struct PingPongEnd {
  transport::Participant participant;
  transport::ParasimTopics topics;
  dds::DataReader* reader = nullptr;
  dds::DataWriter* writer = nullptr;
  dds::WaitSet wait_set;

  PingPongEnd(int domain, bool pong) : participant(Options(domain)) {
    topics = transport::AddParasimTopics(participant);
    dds::Subscriber* sub = participant.CreateSubscriber({"parasim/pingpong"});
    dds::Publisher* pub = participant.CreatePublisher({"parasim/pingpong"});
    const transport::Role in = pong ? transport::Role::kCommand : transport::Role::kReply;
    const transport::Role out = pong ? transport::Role::kReply : transport::Role::kCommand;
    reader = participant.CreateReader(sub, pong ? topics.command : topics.reply,
                                      transport::ReaderProfile(in));
    writer = participant.CreateWriter(pub, pong ? topics.reply : topics.command,
                                      transport::WriterProfile(out));
    dds::StatusCondition& cond = reader->get_statuscondition();
    cond.set_enabled_statuses(dds::StatusMask::data_available());
    wait_set.attach_condition(cond);
  }
  static transport::ParticipantOptions Options(int domain) {
    transport::ParticipantOptions o;
    o.domain_id = domain;
    o.profile = transport::kLoopbackParticipantProfile;
    return o;
  }
  /// Waits for data on the reader, up to `timeout`.
  bool WaitData(std::chrono::milliseconds timeout) {
    dds::ConditionSeq active;
    return wait_set.wait(active, eprosima::fastrtps::Duration_t(
                                     0, static_cast<uint32_t>(timeout.count() * 1000000))) ==
           ReturnCode_t::RETCODE_OK;
  }
};

// The pong side: answers every Command with a Reply of real size until stdin closes.
int Pong(int domain) {
  PingPongEnd end(domain, /*pong=*/true);
  parasim::idl::Reply reply;
  reply.result_state().resize(1);
  reply.sessions().resize(1);
  reply.result_state()[0].parachutes().resize(2);
  parasim::idl::Command command;
  dds::SampleInfo info;
  std::printf("pong ready\n");
  std::fflush(stdout);
  while (true) {
    if (!end.WaitData(std::chrono::milliseconds(2000))) {
      char c;
      // Parent gone (stdin closed) ends the loop.
      if (read(STDIN_FILENO, &c, 0) < 0) break;
      if (getppid() == 1) break;
      continue;
    }
    while (end.reader->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (command.kind() == parasim::idl::DELETE) return 0;  // the ping side's "stop"
      reply.request_id(command.request_id());
      reply.client_id(command.client_id());
      reply.result_state()[0].seq(reply.result_state()[0].seq() + 1);
      end.writer->write(&reply);
    }
  }
  return 0;
}

// The ping side of the bare ping-pong, with its pong process.
class PingPong {
 public:
  PingPong(const std::string& self, int domain) : end_(domain, /*pong=*/false) {
    std::vector<std::string> argv = {self, "--pong", std::to_string(domain)};
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    posix_spawn(&pid_, self.c_str(), nullptr, nullptr, args.data(), environ);
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    while (Clock::now() < deadline) {
      dds::PublicationMatchedStatus pm;
      dds::SubscriptionMatchedStatus sm;
      end_.writer->get_publication_matched_status(pm);
      end_.reader->get_subscription_matched_status(sm);
      if (pm.current_count > 0 && sm.current_count > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    command_.client_id("bench-ping");
    command_.server_id("pingpong");
    command_.session_id("s1");
    command_.kind(parasim::idl::STEP);
    command_.step_samples(1);
  }
  ~PingPong() {
    command_.kind(parasim::idl::DELETE);
    end_.writer->write(&command_);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  /// One round trip, microseconds.
  double RoundTrip() {
    command_.request_id("bench-ping-" + std::to_string(n_++));
    const auto t0 = Clock::now();
    end_.writer->write(&command_);
    bool got = false;
    while (!got) {
      if (!end_.WaitData(std::chrono::milliseconds(5000))) break;
      while (end_.reader->take_next_sample(&reply_, &info_) == ReturnCode_t::RETCODE_OK) {
        if (info_.valid_data && reply_.request_id() == command_.request_id()) got = true;
      }
    }
    return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  }

 private:
  PingPongEnd end_;
  pid_t pid_ = 0;
  long n_ = 0;
  parasim::idl::Command command_;
  parasim::idl::Reply reply_;
  dds::SampleInfo info_;
};

pid_t g_server_pid = 0;  // killed on a failure, so that no server outlives the bench

double TimedStep(parasim::client::Client& client, const std::string& session) {
  const auto t0 = Clock::now();
  auto r = client.Step(session, 1);
  const double t = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  if (!r.ok() || !r->ok()) {
    std::fprintf(stderr, "step failed: %s\n",
                 r.ok() ? r->message.c_str() : r.status().ToString().c_str());
    if (g_server_pid > 0) kill(g_server_pid, SIGKILL);
    std::exit(1);
  }
  return t;
}

// Section 4: STEP (1 sample) of a lockstep SM1 ARD session in this process, run on the calling
// thread (`scheduled` false) or by the scheduler's worker (true).
std::vector<double> InProcessSteps(int steps, bool scheduled) {
  namespace session = parasim::session;
  parasim::bench::NullSink sink;
  session::ManagerOptions o;
  o.missions_dir = PARASIM_MISSIONS_DIR;
  o.max_commands_per_s_per_client = 0;
  session::SessionManager manager(o, &sink);
  if (scheduled) manager.StartScheduler();
  session::CommandRequest create;
  create.kind = session::CommandKind::kCreate;
  create.session_id = "lock";
  create.mission_name = "ard";
  create.clock_mode = session::ClockMode::kLockstep;
  if (!manager.Execute(create).status.ok()) {
    std::fprintf(stderr, "in-process create failed\n");
    std::exit(1);
  }
  session::CommandRequest step;
  step.kind = session::CommandKind::kStep;
  step.session_id = "lock";
  step.step_samples = 1;
  std::vector<double> us;
  for (int i = 0; i < steps + 200; ++i) {
    const auto t0 = Clock::now();
    const session::CommandResult r = manager.Execute(step);
    const double t = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (!r.status.ok()) {
      std::fprintf(stderr, "in-process step failed: %s\n", r.status.message().c_str());
      std::exit(1);
    }
    if (i >= 200) us.push_back(t);
  }
  manager.Stop();
  return us;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::string(argv[1]) == "--pong") {  // the copy of itself this program starts
    transport::SilenceFastDdsLog();
    return Pong(std::atoi(argv[2]));
  }
  int steps = 10000;
  std::string server = PARASIM_SERVER_EXE;
  int bulk_threads = 0;  // 0: the server's default
  bool bulk_spare_cpu = false;
  std::string cpu_partition;
  std::string bulk_policy;  // empty: the server's default
  CLI::App app{
      "Lockstep STEP round trip against a real parasim-server, interleaved with a bare Fast DDS\n"
      "ping-pong of the same sample sizes, idle and beside an SM2 RUN_UNTIL (bench/README.md)."};
  app.add_option("--steps", steps, "Round trips of each kind (in blocks of 100)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000000));
  app.add_option("--server", server, "The parasim-server executable to start")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  app.add_option("--bulk-threads", bulk_threads, "The server's --bulk-threads (default: its own)")
      ->check(CLI::Range(1, 256));
  app.add_flag("--bulk-spare-cpu", bulk_spare_cpu, "Start the server with --bulk-spare-cpu");
  app.add_option("--cpu-partition", cpu_partition, "Start the server with --cpu-partition MODE")
      ->check(CLI::IsMember(parasim::session::kCpuPartitionModes));
  app.add_option("--bulk-policy", bulk_policy, "The server's --bulk-policy (default: its own)")
      ->check(CLI::IsMember({"nice", "idle"}));
  if (const std::optional<int> exit_code = parasim::bench::ParseCommandLine(app, argc, argv)) {
    return *exit_code;
  }
  transport::SilenceFastDdsLog();
  const int domain = 150 + static_cast<int>(getpid() % 50);

  // The real server.
  const std::string server_id = "lockbench" + std::to_string(getpid());
  pid_t pid = 0;
  std::vector<std::string> sargv = {
      server,        "--loopback", "--domain",   std::to_string(domain + 1),
      "--server-id", server_id,    "--data-dir", "",
      "--log-level", "warn"};
  if (bulk_threads > 0) {
    sargv.push_back("--bulk-threads");
    sargv.push_back(std::to_string(bulk_threads));
  }
  if (bulk_spare_cpu) sargv.push_back("--bulk-spare-cpu");
  if (!cpu_partition.empty()) {
    sargv.push_back("--cpu-partition");
    sargv.push_back(cpu_partition);
  }
  if (!bulk_policy.empty()) {
    sargv.push_back("--bulk-policy");
    sargv.push_back(bulk_policy);
  }
  std::vector<char*> args;
  for (auto& a : sargv) args.push_back(a.data());
  args.push_back(nullptr);
  if (posix_spawn(&pid, server.c_str(), nullptr, nullptr, args.data(), environ) != 0) {
    std::fprintf(stderr, "cannot start %s\n", server.c_str());
    return 1;
  }
  g_server_pid = pid;
  auto make_client = [&](const std::string& name) {
    parasim::client::ClientOptions o;
    o.domain_id = domain + 1;
    o.server_id = server_id;
    o.loopback_only = true;
    o.client_id = name + "-" + std::to_string(getpid());
    auto client = std::make_unique<parasim::client::Client>(o);
    if (!client->WaitForServer(std::chrono::seconds(20)).ok()) {
      std::fprintf(stderr, "server not found\n");
      kill(pid, SIGKILL);
      std::exit(1);
    }
    return client;
  };
  auto create = [&](parasim::client::Client& client, const std::string& id, const char* model) {
    parasim::client::CreateRequest c;
    c.session_id = id;
    c.mission_name = "ard";
    c.model = model;
    c.clock_mode = parasim::client::ClockMode::kLockstep;
    auto created = client.Create(c);
    if (!created.ok() || !created->ok()) {
      std::fprintf(stderr, "create %s failed\n", id.c_str());
      kill(pid, SIGKILL);
      std::exit(1);
    }
  };
  std::unique_ptr<parasim::client::Client> hil = make_client("bench-hil");
  create(*hil, "lock", "sm1");

  std::printf(
      "Lockstep round trip over loopback, %d steps each (after 200 warm-up), the two\n"
      "interleaved in blocks of 100\n",
      steps);
  std::printf("  %-38s %8s %9s %9s %9s %9s\n", "", "samples", "p50 us", "p90 us", "p99 us",
              "max us");
  std::vector<double> bare, parasim_us;
  {
    PingPong ping("/proc/self/exe", domain);
    for (int i = 0; i < 200; ++i) {
      ping.RoundTrip();
      TimedStep(*hil, "lock");
    }
    constexpr int kBlock = 100;
    for (int done = 0; done < steps; done += kBlock) {
      for (int i = 0; i < kBlock; ++i) bare.push_back(ping.RoundTrip());
      for (int i = 0; i < kBlock; ++i) parasim_us.push_back(TimedStep(*hil, "lock"));
    }
  }
  Report("bare Fast DDS ping-pong", bare);
  Report("parasim STEP (1 sample) + reply", parasim_us);

  // The same STEP while a second client runs an SM2 session to the ground, again and again.
  std::vector<double> loaded_us, bare_loaded;
  {
    std::unique_ptr<parasim::client::Client> other = make_client("bench-busy");
    create(*other, "busy", "sm2");
    std::atomic<bool> stop{false};
    std::atomic<int> runs{0};
    std::thread busy([&] {
      while (!stop) {
        auto r = other->RunUntilAltitude("busy", 0.0, std::chrono::seconds(120));
        if (!r.ok() || !r->ok()) break;
        ++runs;
        (void)other->Reset("busy");
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    {
      // The bare ping-pong beside the same load, interleaved as above: what the machine does to
      // any DDS round trip while the server's bulk work takes a core.
      PingPong ping("/proc/self/exe", domain);
      for (int i = 0; i < 100; ++i) ping.RoundTrip();
      constexpr int kBlock = 100;
      for (int done = 0; done < steps; done += kBlock) {
        for (int i = 0; i < kBlock; ++i) bare_loaded.push_back(ping.RoundTrip());
        for (int i = 0; i < kBlock; ++i) loaded_us.push_back(TimedStep(*hil, "lock"));
      }
    }
    stop = true;
    (void)other->Pause("busy");  // cancels the RUN_UNTIL in progress
    busy.join();
    Report("bare ping-pong, SM2 RUN_UNTIL running", bare_loaded);
    Report("parasim STEP, SM2 RUN_UNTIL running", loaded_us);
    std::printf("  (%d SM2 runs to the ground completed meanwhile)\n", runs.load());
  }
  hil.reset();
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);

  std::printf("\n  the server's own share, in one process without DDS:\n");
  Report("STEP run on the calling thread", InProcessSteps(steps, /*scheduled=*/false));
  Report("STEP through the scheduler", InProcessSteps(steps, /*scheduled=*/true));

  const double p50 = Percentile(parasim_us, 0.5) / Percentile(bare, 0.5);
  const double p99 = Percentile(parasim_us, 0.99) / Percentile(bare, 0.99);
  const double loaded = Percentile(loaded_us, 0.99) / Percentile(parasim_us, 0.99);
  std::printf("\n  parasim / bare: p50 %.2f, p99 %.2f (target <= 1.3 both): %s\n", p50, p99,
              p50 <= 1.3 && p99 <= 1.3 ? "met" : "NOT met");
  std::printf("  STEP p99 with an SM2 RUN_UNTIL running / idle: %.2f (target <= 2): %s\n", loaded,
              loaded <= 2 ? "met" : "NOT met");
  std::printf(
      "  the bare ping-pong's p99 beside the same RUN_UNTIL / idle: %.2f; parasim / bare under "
      "that load: p50 %.2f, p99 %.2f\n",
      Percentile(bare_loaded, 0.99) / Percentile(bare, 0.99),
      Percentile(loaded_us, 0.5) / Percentile(bare_loaded, 0.5),
      Percentile(loaded_us, 0.99) / Percentile(bare_loaded, 0.99));
  return 0;
}
