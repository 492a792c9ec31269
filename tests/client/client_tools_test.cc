// parasim-ctl, parasim-monitor, parasim-lockstep (and flight_computer's flags) as a user runs
// them, against a fake server: their output (human and --json) and their exit codes (0 OK,
// 1 server error, 2 bad usage, 3 no server / timeout).
#include <unistd.h>

#include <array>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "loopback_fixture.h"

namespace parasim::client {
namespace {

struct ToolRun {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
  std::vector<std::string> lines() const {
    std::vector<std::string> v;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);) v.push_back(line);
    return v;
  }
};

std::string Slurp(const std::string& path) {
  std::string text;
  if (FILE* f = std::fopen(path.c_str(), "r")) {
    std::array<char, 4096> buffer{};
    std::size_t n = 0;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), f)) > 0) text.append(buffer.data(), n);
    std::fclose(f);
  }
  return text;
}

class ClientToolsTest : public testing::FakeServerTest {
 protected:
  void SetUp() override { Server("fakeT"); }

  // Runs `exe` with the loopback profile, this test's domain and `args`.
  static ToolRun Exec(const std::string& exe, const std::string& args) {
    return Shell(exe + " --loopback -d " + std::to_string(domain_) + " " + args);
  }
  // Runs a command line as given, its stderr kept apart.
  static ToolRun Shell(const std::string& command_line) {
    // One file per test process: ctest -j runs the cases of this file in parallel processes.
    const std::string err_path =
        ::testing::TempDir() + "/client_tools_test." + std::to_string(getpid()) + ".err";
    const std::string command = command_line + " 2>" + err_path;
    ToolRun r;
    FILE* pipe = popen(command.c_str(), "r");
    std::array<char, 4096> buffer{};
    std::size_t n = 0;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
      r.out.append(buffer.data(), n);
    }
    const int status = pclose(pipe);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.err = Slurp(err_path);
    return r;
  }
  static ToolRun Ctl(const std::string& args) { return Exec(PARASIM_CTL, args); }
};

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST_F(ClientToolsTest, CtlListPrintsOneJsonLineWithTheSessions) {
  const ToolRun r = Ctl("-s fakeT --json list");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = r.lines();
  ASSERT_EQ(lines.size(), 1u) << r.out;
  const std::string& line = lines[0];
  EXPECT_EQ(line.front(), '{');
  EXPECT_EQ(line.back(), '}');
  EXPECT_TRUE(Has(line, R"("ok":true,"code":"OK")")) << line;
  EXPECT_TRUE(Has(line, R"("session_id":"s1")")) << line;
  EXPECT_TRUE(Has(line, R"("session_id":"s2")")) << line;
  EXPECT_TRUE(Has(line, R"("clock_mode":"LOCKSTEP")")) << line;
  // Human-readable: a table.
  const ToolRun human = Ctl("-s fakeT list");
  EXPECT_EQ(human.exit_code, 0);
  EXPECT_TRUE(Has(human.out, "SESSION")) << human.out;
  EXPECT_TRUE(Has(human.out, "s2                   PAUSED")) << human.out;
}

TEST_F(ClientToolsTest, CtlExitCodes) {
  // 1: the server answered with an error code; its name and message are printed.
  ToolRun r = Ctl("-s fakeT get-session nope");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Has(r.err, "NOT_FOUND")) << r.err;
  EXPECT_TRUE(Has(r.err, "no session 'nope'")) << r.err;
  r = Ctl("-s fakeT --json create --mission ard --id s1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Has(r.out, R"("ok":false,"code":"ALREADY_EXISTS")")) << r.out;
  // 3: no server.
  r = Ctl("-s nobody -t 0.5 --json list");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(Has(r.out, R"("code":"UNAVAILABLE")")) << r.out;
  EXPECT_TRUE(Has(r.out, R"("client_error":true)")) << r.out;
  // 3: a server that does not answer. The timeout leaves discovery time on a loaded machine
  // (found but silent is DEADLINE_EXCEEDED; not found in time would be UNAVAILABLE).
  r = Ctl("-s fakeT -t 3 get-session no-reply");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(Has(r.err, "DEADLINE_EXCEEDED")) << r.err;
  // 2: bad usage.
  EXPECT_EQ(Ctl("step").exit_code, 2);
  EXPECT_EQ(Ctl("run-until s1 --time 1 --altitude 2").exit_code, 2);
  EXPECT_EQ(Ctl("create").exit_code, 2);
  EXPECT_EQ(Ctl("create --mission-file /no/such/file.yaml").exit_code, 2);
  EXPECT_EQ(Ctl("--server 'bad id' list").exit_code, 2);
  const ToolRun nan_timeout = Ctl("-t nan list");  // CLI11's own check let NaN through
  EXPECT_EQ(nan_timeout.exit_code, 2);
  EXPECT_TRUE(
      Has(nan_timeout.err, "--timeout: `nan` is not allowed: a finite number greater than 0"))
      << nan_timeout.err;
  r = Ctl("sub 'a//b'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Has(r.err, "invalid key expression 'a//b'")) << r.err;
  // 0: --help, and each subcommand's help says what it does and when it is allowed.
  r = Ctl("step --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(Has(r.out, "LOCKSTEP")) << r.out;
  EXPECT_TRUE(Has(r.out, "PAUSED")) << r.out;
  r = Ctl("create --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(Has(r.out, "--model")) << r.out;
  EXPECT_TRUE(Has(r.out, "sm1") && Has(r.out, "sm2")) << r.out;
}

TEST_F(ClientToolsTest, CtlSubAndGetPrintOneLinePerSample) {
  ToolRun r = Ctl("sub 'parasim/fakeT/*/state' --count 2 --duration 10 --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(r.lines().size(), 2u) << r.out;
  for (const std::string& line : r.lines()) {
    EXPECT_TRUE(Has(line, R"("stream":"state")")) << line;
    EXPECT_TRUE(Has(line, R"("seq":3)")) << line;
    EXPECT_TRUE(Has(line, R"("name":"drogue")")) << line;
    // Every field, the canopy's too (0 for s1, an SM1 session; set for s2, an SM2 one).
    EXPECT_TRUE(Has(line, R"("canopy_alpha_deg":)")) << line;
    EXPECT_TRUE(Has(line, R"("bridle_force_N":)")) << line;
    if (Has(line, R"("session_id":"s2")")) {
      EXPECT_TRUE(Has(line, R"("canopy_alpha_deg":8.5,"canopy_roll_deg":-3.25,)"
                            R"("canopy_pitch_deg":-71.375,"canopy_yaw_deg":12.75,)"
                            R"("bridle_force_N":4321.5})"))
          << line;
    } else {
      EXPECT_TRUE(Has(line, R"("canopy_alpha_deg":0,)")) << line;
    }
  }
  // --count not reached within --duration: 3 (the duration leaves discovery time on a loaded
  // machine for the two latest values to arrive).
  r = Ctl("sub 'parasim/fakeT/*/state' --count 5 --duration 3");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.lines().size(), 2u) << r.out;

  r = Ctl("get 'parasim/fakeT/s1/*'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Has(r.out, "parasim/fakeT/s1/state seq=3 t=0.300s alt=13850.0m")) << r.out;
  EXPECT_TRUE(Has(r.out, "parasim/fakeT/s1/info seq=1")) << r.out;
  EXPECT_TRUE(Has(r.out, "parasim/fakeT/s1/events seq=1 t=0.500s TIMELINE_EVENT mortar_fire"))
      << r.out;
  EXPECT_FALSE(Has(r.out, "s2")) << r.out;
  // Nothing matched: 3.
  EXPECT_EQ(Ctl("-t 0.5 get 'parasim/nobody/**'").exit_code, 3);
}

TEST_F(ClientToolsTest, MonitorOncePrintsOneRowPerSession) {
  ToolRun r = Exec(PARASIM_MONITOR, "-s fakeT --once");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Has(r.out, "server fakeT: parasim fake-0.1, 2/16 sessions")) << r.out;
  EXPECT_TRUE(Has(r.out, "PARACHUTES")) << r.out;
  std::vector<std::string> rows;
  for (const std::string& line : r.lines()) {
    if (line.rfind("s1 ", 0) == 0 || line.rfind("s2 ", 0) == 0) rows.push_back(line);
  }
  ASSERT_EQ(rows.size(), 2u) << r.out;
  EXPECT_TRUE(Has(rows[0], "RUNNING")) << rows[0];
  EXPECT_TRUE(Has(rows[0], "REAL_TIME")) << rows[0];
  EXPECT_TRUE(Has(rows[0], "13850.0")) << rows[0];
  EXPECT_TRUE(Has(rows[0], "drogue OPEN/0")) << rows[0];
  EXPECT_FALSE(Has(rows[0], "alpha=")) << "s1 is SM1: no canopy attitude\n" << rows[0];
  EXPECT_TRUE(Has(rows[1], "drogue OPEN/0 alpha=8.5deg pitch=-71.4deg")) << rows[1];
  EXPECT_TRUE(Has(rows[1], "PAUSED")) << rows[1];
  EXPECT_TRUE(Has(rows[1], "LOCKSTEP")) << rows[1];
  EXPECT_FALSE(Has(r.out, "\x1b[")) << "no ANSI codes in a snapshot";
  // Several servers: a server column.
  r = Exec(PARASIM_MONITOR, "--pattern 'parasim/*/s2/*' --plain");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Has(r.out, "s2")) << r.out;
  // Nothing there: 3.
  r = Exec(PARASIM_MONITOR, "-s nobody --once -t 0.5");
  EXPECT_EQ(r.exit_code, 3);
}

TEST_F(ClientToolsTest, LockstepReportsTheServersRefusalWithExitCode1) {
  // The fake server creates sessions but answers STEP with FAILED_PRECONDITION.
  const ToolRun r = Exec(PARASIM_LOCKSTEP, "-s fakeT --steps 3 --warmup 0 --json");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(Has(r.err, "STEP: the server answered FAILED_PRECONDITION")) << r.err;
  EXPECT_TRUE(Has(r.out, R"("steps":0)")) << r.out;
  EXPECT_EQ(Exec(PARASIM_LOCKSTEP, "-s nobody -t 0.5").exit_code, 3);
  EXPECT_EQ(Exec(PARASIM_LOCKSTEP, "--steps 0").exit_code, 2);
}

TEST_F(ClientToolsTest, EveryToolRefusesADomainOutsideTheRtpsRangeAsBadUsage) {
  // Fast DDS itself would log a port overflow for 233 and accept -1, whose participant then
  // meets no one: the tools used to wait out their timeout and report no server.
  for (const char* exe :
       {PARASIM_CTL, PARASIM_MONITOR, PARASIM_LOCKSTEP, PARASIM_FLIGHT_COMPUTER}) {
    for (const char* domain : {"233", "-1"}) {
      const std::string args = std::string(exe) + " --loopback --domain " + domain +
                               (exe == std::string(PARASIM_CTL) ? " list" : "");
      const ToolRun r = Shell(args);
      EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
      EXPECT_TRUE(Has(r.err, "--domain")) << args << ": " << r.err;
      EXPECT_TRUE(Has(r.err, "0 to 232")) << args << ": " << r.err;
    }
  }
}

}  // namespace
}  // namespace parasim::client
