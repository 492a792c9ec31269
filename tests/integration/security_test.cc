// DDS Security end to end (docs/security.md): the demo setup of scripts/make-security-demo.sh, a
// real parasim-server with the server identity, and clients of each identity in this process,
// all on loopback on a domain of this process's own. What is checked is what a participant can
// see and do: an operator commands and reads; a monitor reads and its commands are refused by
// access control before they leave it; participants without security, with an identity of
// another CA, or with a revoked certificate discover nothing and receive nothing, and the server
// says it refused them; an expired certificate is refused; the hil role commands only its own
// sessions (the server's own check), and the monitor role none even when its permissions were
// issued too wide.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "integration/client_support.h"
#include "parasim/client/parasim_client.h"
#include "process.h"
#include "test_utilities/text_files.h"

namespace parasim {
namespace {

using namespace std::chrono_literals;
using client::Client;
using client::ClientOptions;
using client::ClockMode;
using client::CreateRequest;
using client::PullOptions;
using client::PullStreams;
namespace fs = std::filesystem;

const std::string kServerExe = PARASIM_SERVER_EXE;
const std::string kMonitorExe = PARASIM_MONITOR_EXE;
const std::string kScript = std::string(PARASIM_SOURCE_DIR) + "/scripts/make-security-demo.sh";
// Made once per build by the SecurityDemoSetup test (the CTest fixture), else here.
const std::string kDemoDir = PARASIM_SECURITY_DEMO_DIR;

using parasim::test::ReadFile;

int Shell(const std::string& command) {
  const int rc = std::system(command.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// User and system time of the waited-for children so far.
double ChildrenCpuSeconds() {
  rusage usage{};
  ::getrusage(RUSAGE_CHILDREN, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

CreateRequest Lockstep(const std::string& id) {
  CreateRequest c;
  c.session_id = id;
  c.mission_name = "ard";
  c.clock_mode = ClockMode::kLockstep;
  return c;
}

// The reply of a call that must reach the server and succeed.
using testing::Must;

// How long these tests let a secure client take to be matched with the server both ways. What
// they check is who may do what, not how fast DDS Security discovers: Fast DDS 2.9 repairs a
// handshake, crypto-token or discovery message that was lost (or arrived before the keys to
// read it) on its own timers of 1 s and 3 s, so on a loaded machine that drops datagrams a
// client's endpoints can take tens of seconds to match (docs/security.md, "Discovery": up to
// 26 s at 5 % datagram loss). An unlucky client shows it in two ways, both seen on a loaded
// 2-core machine: WaitForServer runs out, or the server has not yet matched the client's reply
// reader when its first reply is written.
constexpr auto kSecureDiscovery = 60s;

// Waits until `c` is matched with the server both ways: its own endpoints with the server's
// (WaitForServer), and the server's reply writer with its reply reader, shown by an answered
// LIST (any reply: a monitor's is PERMISSION_DENIED). The server holds a reply for up to 10 s
// for the asker's reply reader to match, then writes it anyway, so a LIST unanswered for 12 s
// is asked again.
Status AwaitSecureMatch(Client& c) {
  const auto deadline = std::chrono::steady_clock::now() + kSecureDiscovery;
  if (Status matched = c.WaitForServer(kSecureDiscovery); !matched.ok()) return matched;
  while (true) {
    const auto listed = c.List(12s);
    if (listed.ok()) return OkStatus();
    if (listed.status().code() != StatusCode::kDeadlineExceeded ||
        std::chrono::steady_clock::now() >= deadline) {
      return listed.status();
    }
  }
}

class SecurityTest : public ::testing::Test {
 protected:
  // googletest skips every test of a suite whose SetUpTestSuite failed, and CTest counts a
  // skipped test as no failure: the reason the server did not start is kept here instead and
  // fails each test (SetUp).
  static void SetUpTestSuite() { setup_error_ = StartServer(); }
  static std::string StartServer() {
    if (!fs::exists(kDemoDir + "/.complete") &&
        Shell(kScript + " " + kDemoDir + " > /dev/null") != 0) {
      return kScript + " failed";
    }
    server_id_ = "sec" + std::to_string(getpid());
    domain_ = testing::TestDomain(0);
    log_ = ::testing::TempDir() + "/parasim_security_" + server_id_ + ".log";
    server_ = new testing::Process(
        {kServerExe, "--loopback", "--domain", std::to_string(domain_), "--server-id", server_id_,
         "--data-dir", "", "--log-level", "info", "--security-dir", kDemoDir + "/server"},
        log_);
    if (!server_->WaitForLog("ready", 20s)) return "the server is not ready:\n" + server_->Log();
    if (server_->Log().find("DDS Security on") == std::string::npos) {
      return "the server runs without DDS Security:\n" + server_->Log();
    }
    return "";
  }
  void SetUp() override { ASSERT_EQ(setup_error_, ""); }
  static void TearDownTestSuite() {
    if (server_ == nullptr) return;
    server_->Terminate();
    server_->Wait(20s);
    delete server_;
  }

  // A client of identity folder `identity` (empty: security off) named `name` (its client id
  // and, in discovery, its participant name "parasim-client <id>").
  static ClientOptions Options(const std::string& identity, const std::string& name) {
    ClientOptions o = testing::LoopbackClientOptions(domain_, server_id_, name);
    if (!identity.empty()) o.security = SecurityFilesInDir(identity);
    return o;
  }
  static std::unique_ptr<Client> Connect(const std::string& identity, const std::string& name) {
    return ConnectWith(Options(kDemoDir + "/" + identity, name), identity);
  }
  // A client of `options`, matched with its server both ways (AwaitSecureMatch; a failure names
  // `identity`).
  static std::unique_ptr<Client> ConnectWith(const ClientOptions& options,
                                             const std::string& identity) {
    auto c = std::make_unique<Client>(options);
    const Status matched = AwaitSecureMatch(*c);
    EXPECT_TRUE(matched.ok()) << identity << ": " << matched.ToString();
    return c;
  }
  static std::string Key(const std::string& session, const std::string& stream) {
    return "parasim/" + server_id_ + "/" + session + "/" + stream;
  }

  // An outsider: sees no server, no sample of the session `session` that an operator steps
  // meanwhile, no ServerInfo; its command is not answered (UNAVAILABLE: nothing matched). The
  // server says it refused the participant.
  void ExpectSeesNothing(ClientOptions outsider_options, const std::string& session) {
    auto op = Connect("operator", "op-" + session);
    Must(op->Create(Lockstep(session)));
    Must(op->Start(session));

    auto outsider = std::make_unique<Client>(outsider_options);
    auto sub = outsider->Subscribe("parasim/" + server_id_ + "/**",
                                   PullStreams::State(PullOptions::Fifo(64)));
    ASSERT_TRUE(sub.ok()) << sub.status().ToString();
    auto servers =
        outsider->Subscribe("parasim/" + server_id_ + "/server", PullStreams::ServerInfo());
    ASSERT_TRUE(servers.ok());
    const auto start = std::chrono::steady_clock::now();
    const Status wait = outsider->WaitForServer(2500ms);
    EXPECT_EQ(wait.code(), StatusCode::kUnavailable) << wait.ToString();
    for (int i = 0; i < 5; ++i) Must(op->Step(session, 5));  // the state stream moves on
    EXPECT_FALSE(sub->states().PopFor(500ms).has_value());
    EXPECT_EQ(sub->stats().received, 0u);
    EXPECT_EQ(sub->stats().matched_writers, 0);
    EXPECT_FALSE(servers->server_infos().TryPop().has_value());
    EXPECT_EQ(servers->stats().matched_writers, 0);
    client::CommandRequest list;
    list.kind = client::CommandKind::kList;
    const auto listed = outsider->Call(list, 1s);
    ASSERT_FALSE(listed.ok());
    EXPECT_EQ(listed.status().code(), StatusCode::kUnavailable) << listed.status().ToString();
    EXPECT_LT(std::chrono::steady_clock::now() - start, 10s);
    // The operator, meanwhile, saw it all.
    auto got = op->Call(list, 5s);
    ASSERT_TRUE(got.ok());
    EXPECT_FALSE(got->sessions.empty());
    EXPECT_TRUE(
        server_->WaitForLog("('parasim-client " + outsider_options.client_id + "') refused", 5s))
        << server_->Log();
  }

  static std::string setup_error_;
  static std::string server_id_;
  static int domain_;
  static std::string log_;
  static testing::Process* server_;
};
std::string SecurityTest::setup_error_;
std::string SecurityTest::server_id_;
int SecurityTest::domain_ = 0;
std::string SecurityTest::log_;
testing::Process* SecurityTest::server_ = nullptr;

TEST_F(SecurityTest, AnOperatorCommandsASessionAndReceivesItsState) {
  auto op = Connect("operator", "operator");
  Must(op->Create(Lockstep("op1")));
  client::SubscribeOptions depth;
  depth.state_history_depth = 64;
  auto sub = op->Subscribe(Key("op1", "state"), PullStreams::State(PullOptions::Fifo(64)), depth);
  ASSERT_TRUE(sub.ok()) << sub.status().ToString();
  Must(op->Start("op1"));
  const client::ReplyResult stepped = Must(op->Step("op1", 10));
  ASSERT_TRUE(stepped.result_state.has_value());
  // The stream delivers, through the encrypted topic, the very sample the reply names.
  std::optional<client::StateSample> last;
  const auto deadline = std::chrono::steady_clock::now() + kSecureDiscovery;
  while (std::chrono::steady_clock::now() < deadline &&
         !(last && last->seq == stepped.result_state->seq)) {
    if (auto s = sub->states().PopFor(100ms)) last = s;
  }
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->session_id, "op1");
  EXPECT_EQ(last->seq, stepped.result_state->seq);
  EXPECT_EQ(last->sim_time_s, stepped.result_state->sim_time_s);
  EXPECT_EQ(last->altitude_m, stepped.result_state->altitude_m);
  EXPECT_GT(last->sim_time_s, 0);
  EXPECT_TRUE(server_->WaitForLog("role 'operator'", 1s)) << server_->Log();
}

// The streams a session makes on demand pass access control too: a HIL mission's sensors (the
// writer made with the session) and a campaign session's progress.
TEST_F(SecurityTest, AnOperatorReadsASessionsSensorsAndACampaignsProgress) {
  auto op = Connect("operator", "op-sp");
  client::SensorReader sensors = op->OpenSensors("hil1");
  CreateRequest hil = Lockstep("hil1");
  hil.mission_name = "ard_hil";
  Must(op->Create(hil));
  ASSERT_TRUE(sensors.WaitForWriter(kSecureDiscovery).ok());
  Must(op->Start("hil1"));
  // The reader having matched the writer does not mean the server's writer has matched the
  // reader yet (the two sides' secure handshakes finish apart), and readings written before it
  // has reach no one: step again until 0.1 s of the 100 Hz IMU has arrived.
  std::vector<client::SensorReading> got;
  const auto deadline = std::chrono::steady_clock::now() + kSecureDiscovery;
  while (std::chrono::steady_clock::now() < deadline && got.size() < 10) {
    Must(op->StepFor("hil1", 0.1));
    const auto collect_until = std::chrono::steady_clock::now() + 500ms;
    while (std::chrono::steady_clock::now() < collect_until && got.size() < 10) {
      for (client::SensorReading& r : sensors.Take()) got.push_back(std::move(r));
      std::this_thread::sleep_for(10ms);
    }
  }
  ASSERT_GE(got.size(), 10u);
  EXPECT_EQ(got.back().session_id, "hil1");

  client::CampaignProgressReader progress = op->OpenCampaignProgress("mc1");
  CreateRequest campaign;
  campaign.session_id = "mc1";
  campaign.campaign_yaml =
      "mission: ballistic.yaml\nruns: 2\nseed: 1\ndispersions:\n"
      "  - {path: vehicle.mass.mass_kg, normal: {sigma: 10, truncate_sigma: 3}}\n";
  Must(op->Create(campaign));
  ASSERT_TRUE(progress.WaitForWriter(kSecureDiscovery).ok());
  Must(op->Start("mc1"));
  std::optional<client::CampaignProgressSample> last;
  const auto until = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < until &&
         !(last && last->status == client::SessionStatus::kFinished)) {
    for (client::CampaignProgressSample& p : progress.Take()) last = std::move(p);
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->status, client::SessionStatus::kFinished) << last->fault_reason;
  EXPECT_EQ(last->runs_done, 2u);
  EXPECT_EQ(last->runs_total, 2u);
}

TEST_F(SecurityTest, AMonitorReadsTheStreamsButAccessControlRefusesItsCommands) {
  auto op = Connect("operator", "op-m");
  Must(op->Create(Lockstep("mon1")));

  auto monitor = std::make_unique<Client>(Options(kDemoDir + "/monitor", "monitor"));
  client::SubscribeOptions depth;
  depth.state_history_depth = 64;
  auto sub =
      monitor->Subscribe(Key("mon1", "state"), PullStreams::State(PullOptions::Fifo(64)), depth);
  ASSERT_TRUE(sub.ok()) << sub.status().ToString();
  // Its permissions grant no command writer: Fast DDS' access control refuses to create one, so
  // no command can leave this participant, and the call says so at once (it does not time out).
  client::CommandRequest start;
  start.kind = client::CommandKind::kStart;
  start.session_id = "mon1";
  const auto t0 = std::chrono::steady_clock::now();
  const auto refused = monitor->Call(start, 5s);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kPermissionDenied) << refused.status().ToString();
  EXPECT_NE(refused.status().message().find("access control refused"), std::string::npos);
  EXPECT_EQ(monitor->WaitForServer(1s).code(), StatusCode::kPermissionDenied);
  // The session is still CREATED: the START never reached the server.
  const client::ReplyResult listed = Must(op->Call(client::CommandRequest{}, 5s));
  bool found = false;
  for (const auto& s : listed.sessions) {
    if (s.session_id != "mon1") continue;
    found = true;
    EXPECT_EQ(s.status, client::SessionStatus::kCreated);
  }
  EXPECT_TRUE(found);
  // It reads: the operator's steps arrive (encrypted, and decrypted with the keys the server
  // gave this authenticated reader).
  Must(op->Start("mon1"));
  const client::ReplyResult stepped = Must(op->Step("mon1", 5));
  std::optional<client::StateSample> last;
  const auto deadline = std::chrono::steady_clock::now() + kSecureDiscovery;
  while (std::chrono::steady_clock::now() < deadline &&
         !(last && last->seq == stepped.result_state->seq)) {
    if (auto s = sub->states().PopFor(100ms)) last = s;
  }
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->seq, stepped.result_state->seq);
  EXPECT_GT(sub->stats().matched_writers, 0);
  EXPECT_TRUE(server_->WaitForLog("role 'monitor'", 1s)) << server_->Log();
}

// parasim-monitor --once of a monitor identity: LIST and GET are refused to it, so the sessions
// come from the transient-local info and state streams instead.
TEST_F(SecurityTest, AMonitorsSnapshotShowsTheSessionsFromTheStreams) {
  auto op = Connect("operator", "op-snap");
  Must(op->Create(Lockstep("snap1")));
  Must(op->Start("snap1"));
  const client::ReplyResult stepped = Must(op->Step("snap1", 7));
  ASSERT_TRUE(stepped.result_state.has_value());
  testing::Process monitor(
      {kMonitorExe, "--loopback", "--domain", std::to_string(domain_), "--server", server_id_,
       "--security-dir", kDemoDir + "/monitor", "--once", "--timeout",
       std::to_string(kSecureDiscovery.count())},
      ::testing::TempDir() + "/parasim_security_monitor_" + server_id_ + ".log");
  ASSERT_EQ(monitor.Wait(kSecureDiscovery + 20s), std::optional<int>(0)) << monitor.Log();
  const std::string out = monitor.Log();
  const size_t row = out.find("\nsnap1 ");
  ASSERT_NE(row, std::string::npos) << out;
  const std::string line = out.substr(row + 1, out.find('\n', row + 1) - row - 1);
  EXPECT_NE(line.find("RUNNING"), std::string::npos) << line;
  EXPECT_NE(line.find("LOCKSTEP"), std::string::npos) << line;
  char sim_time[32];
  std::snprintf(sim_time, sizeof sim_time, "%.3f", stepped.result_state->sim_time_s);
  EXPECT_NE(line.find(sim_time), std::string::npos) << line;
}

TEST_F(SecurityTest, AParticipantWithoutSecuritySeesNothing) {
  ExpectSeesNothing(Options("", "plain"), "plain1");
}

TEST_F(SecurityTest, AnIdentityOfAnotherCaSeesNothing) {
  ExpectSeesNothing(Options(kDemoDir + "/foreign", "foreign"), "foreign1");
  EXPECT_NE(server_->Log().find("unable to get local issuer certificate"), std::string::npos);
}

TEST_F(SecurityTest, ARevokedCertificateSeesNothing) {
  // Its own folder has no CRL, so it starts; the server's CRL lists it.
  ExpectSeesNothing(Options(kDemoDir + "/revoked", "revoked"), "revoked1");
  EXPECT_NE(server_->Log().find("certificate revoked"), std::string::npos) << server_->Log();
}

TEST_F(SecurityTest, AnExpiredCertificateIsRefused) {
  // Fast DDS checks a participant's own certificate first: the participant is not created.
  try {
    Client c(Options(kDemoDir + "/expired", "expired"));
    FAIL() << "a client with an expired certificate was created";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("DDS Security refused this participant's own files"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(SecurityTest, AHilCommandsOnlyTheSessionsItCreated) {
  auto op = Connect("operator", "op-h");
  Must(op->Create(Lockstep("op-owned")));
  auto hil = Connect("hil", "hil");
  // The operator's session: the server refuses the hil's commands, and its GET is allowed.
  const auto start = hil->Start("op-owned");
  ASSERT_TRUE(start.ok()) << start.status().ToString();
  EXPECT_EQ(start->code, StatusCode::kPermissionDenied) << start->message;
  EXPECT_NE(start->message.find("created by another identity"), std::string::npos);
  const auto del = hil->Delete("op-owned");
  ASSERT_TRUE(del.ok());
  EXPECT_EQ(del->code, StatusCode::kPermissionDenied);
  client::CommandRequest get;
  get.kind = client::CommandKind::kGet;
  get.session_id = "op-owned";
  Must(hil->Call(get));
  // Its own session: every command; and another hil process of the same identity may go on
  // with it (ownership is the certificate's subject, not the process).
  Must(hil->Create(Lockstep("hil-owned")));
  Must(hil->Start("hil-owned"));
  const client::ReplyResult three = Must(hil->Step("hil-owned", 3));
  hil.reset();
  auto hil_again = Connect("hil", "hil-again");
  const client::ReplyResult five = Must(hil_again->Step("hil-owned", 2));
  ASSERT_TRUE(three.result_state.has_value());
  ASSERT_TRUE(five.result_state.has_value());
  EXPECT_GT(three.result_state->sim_time_s, 0);
  EXPECT_NEAR(five.result_state->sim_time_s, three.result_state->sim_time_s * 5 / 3, 1e-9);
  // The operator commands both.
  Must(op->Step("hil-owned", 1));
  Must(op->Start("op-owned"));
}

// The hil rule across a restart (docs/checkpoints.md, "Owners of offered sessions"): a server of
// its own with a data directory, a checkpointed session of each identity, SIGKILL, a restart.
// The operator's offer is not the hil's to take back or decline; its own is, and it commands the
// restored session; the operator takes its own back.
TEST_F(SecurityTest, AnOfferedSessionIsStillItsOwnersAfterARestart) {
  const std::string data =
      ::testing::TempDir() + "/parasim_security_offers_" + std::to_string(getpid());
  fs::remove_all(data);
  const std::string id = "secoff" + std::to_string(getpid());
  const int domain = testing::TestDomain(1);
  auto start_server = [&](const std::string& log) {
    return std::make_unique<testing::Process>(
        std::vector<std::string>{kServerExe, "--loopback", "--domain", std::to_string(domain),
                                 "--server-id", id, "--data-dir", data, "--log-level", "info",
                                 "--security-dir", kDemoDir + "/server"},
        log);
  };
  auto connect = [&](const std::string& identity, const std::string& name) {
    ClientOptions o = Options(kDemoDir + "/" + identity, name);
    o.domain_id = domain;
    o.server_id = id;
    return ConnectWith(o, identity);
  };
  {
    auto server = start_server(data + "-1.log");
    ASSERT_TRUE(server->WaitForLog("ready", 20s)) << server->Log();
    auto op = connect("operator", "op-off");
    auto hil = connect("hil", "hil-off");
    Must(op->Create(Lockstep("op-run")));
    Must(hil->Create(Lockstep("hil-run")));
    Must(op->Step("op-run", 10));
    Must(hil->Step("hil-run", 10));
    Must(op->Checkpoint("op-run"));
    Must(hil->Checkpoint("hil-run"));
    server->Kill();
    ASSERT_TRUE(server->Wait(10s).has_value());
  }
  auto server = start_server(data + "-2.log");
  ASSERT_TRUE(server->WaitForLog("ready", 20s)) << server->Log();
  auto hil = connect("hil", "hil-off2");
  client::RestoreRequest restore;
  restore.session_id = "op-run";
  const auto taken = hil->Restore(restore, 30s);
  ASSERT_TRUE(taken.ok()) << taken.status().ToString();
  EXPECT_EQ(taken->code, StatusCode::kPermissionDenied) << taken->message;
  const auto declined = hil->Delete("op-run", 30s);
  ASSERT_TRUE(declined.ok());
  EXPECT_EQ(declined->code, StatusCode::kPermissionDenied) << declined->message;
  restore.session_id = "hil-run";
  Must(hil->Restore(restore, 30s));
  EXPECT_NEAR(Must(hil->Step("hil-run", 5, 30s)).result_state->sim_time_s, 0.15, 1e-9);
  auto op = connect("operator", "op-off2");
  restore.session_id = "op-run";
  Must(op->Restore(restore, 30s));
  server->Terminate();
  EXPECT_EQ(server->Wait(20s), std::optional<int>(0)) << server->Log();
}

TEST_F(SecurityTest, TheServerRefusesAMonitorWhosePermissionsWereIssuedTooWide) {
  // Defence in depth: a monitor identity with permissions that grant commands (as an operator's
  // do), signed by the real permissions CA. DDS lets its commands through; the server's own
  // role check refuses them.
  const std::string wide =
      ::testing::TempDir() + "/parasim_wide_monitor_" + std::to_string(getpid());
  fs::remove_all(wide);
  fs::copy(kDemoDir + "/monitor", wide);
  std::string xml = ReadFile(kDemoDir + "/ca/operator.permissions.xml");
  const std::string from = "CN=operator,OU=operator", to = "CN=monitor,OU=monitor";
  ASSERT_NE(xml.find(from), std::string::npos);
  xml.replace(xml.find(from), from.size(), to);
  std::ofstream(wide + "/permissions.xml") << xml;
  fs::remove(wide + "/permissions.p7s");
  ASSERT_EQ(Shell("openssl smime -sign -in " + wide + "/permissions.xml -text -out " + wide +
                  "/permissions.p7s -signer " + kDemoDir + "/ca/permissions_ca.pem -inkey " +
                  kDemoDir + "/ca/permissions_ca.key"),
            0);
  auto monitor = std::make_unique<Client>(Options(wide, "wide-monitor"));
  const Status matched = AwaitSecureMatch(*monitor);
  ASSERT_TRUE(matched.ok()) << matched.ToString();
  const auto created = monitor->Create(Lockstep("wide1"));
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  EXPECT_EQ(created->code, StatusCode::kPermissionDenied) << created->message;
  EXPECT_NE(created->message.find("monitor role may not command"), std::string::npos);
}

// The demo script: complete, fast, idempotent, and what it makes is what it says (checked with
// openssl itself, independently of Fast DDS).
TEST(SecurityDemoTest, TheScriptMakesAVerifiableSetFastAndOnlyOnce) {
  const std::string dir = ::testing::TempDir() + "/parasim_demo_" + std::to_string(getpid());
  fs::remove_all(dir);
  // Fast: its processor time (the openssl processes'), which a loaded machine does not inflate
  // as it does the wall time (about 1.3 s here; 1.2 s of wall time on a quiet machine).
  const double cpu_before_s = ChildrenCpuSeconds();
  ASSERT_EQ(Shell(kScript + " " + dir + " > /dev/null"), 0);
  EXPECT_LT(ChildrenCpuSeconds() - cpu_before_s, 5.0);
  for (const char* identity : {"server", "operator", "monitor", "hil"}) {
    const std::string d = dir + "/" + identity;
    const SecurityFiles files = SecurityFilesInDir(d);
    EXPECT_TRUE(CheckSecurityFiles(files, "").ok()) << d;
    EXPECT_FALSE(files.identity_crl.empty()) << d;
    EXPECT_EQ(Shell("openssl verify -crl_check -CRLfile " + d + "/identity_crl.pem -CAfile " + d +
                    "/identity_ca.pem " + d + "/cert.pem > /dev/null"),
              0)
        << identity;
    EXPECT_EQ(Shell("openssl smime -verify -in " + d + "/permissions.p7s -CAfile " + d +
                    "/permissions_ca.pem -text > /dev/null 2>&1"),
              0)
        << identity;
    // ECDSA P-256, as Fast DDS' examples use.
    EXPECT_EQ(
        Shell("openssl x509 -in " + d + "/cert.pem -noout -text | grep -q 'NIST CURVE: P-256'"), 0);
    struct stat st {};
    ASSERT_EQ(::stat((d + "/key.pem").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 077, 0u) << "a private key readable by others";
  }
  const std::string ca = dir + "/ca/identity_ca.pem";
  EXPECT_NE(
      Shell("openssl verify -CAfile " + ca + " " + dir + "/expired/cert.pem > /dev/null 2>&1"), 0);
  EXPECT_NE(
      Shell("openssl verify -CAfile " + ca + " " + dir + "/foreign/cert.pem > /dev/null 2>&1"), 0);
  EXPECT_EQ(Shell("openssl verify -CAfile " + ca + " " + dir + "/revoked/cert.pem > /dev/null"), 0);
  EXPECT_NE(Shell("openssl verify -crl_check -CRLfile " + dir + "/ca/identity_crl.pem -CAfile " +
                  ca + " " + dir + "/revoked/cert.pem > /dev/null 2>&1"),
            0);
  EXPECT_FALSE(fs::exists(dir + "/revoked/identity_crl.pem"));
  // The monitor's permissions grant no command writer; the server's no command reader of others.
  const std::string monitor_xml = ReadFile(dir + "/ca/monitor.permissions.xml");
  EXPECT_EQ(monitor_xml.find("<publish>"), std::string::npos);
  EXPECT_EQ(monitor_xml.find("parasim_command"), std::string::npos);
  // Again: nothing is made anew.
  const std::string cert = ReadFile(dir + "/operator/cert.pem");
  ASSERT_EQ(Shell(kScript + " " + dir + " > /dev/null"), 0);
  EXPECT_EQ(ReadFile(dir + "/operator/cert.pem"), cert);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace parasim
