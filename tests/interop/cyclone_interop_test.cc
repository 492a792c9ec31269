// Interoperability with a second DDS implementation: the real parasim-server (Fast DDS) streams
// LOCKSTEP sessions of mission `ard` (SM1, and one SM2 for the canopy fields); cyclone_reader, a
// separate process written against Eclipse Cyclone DDS (C API, types from idl/parasim.idl by
// Cyclone's idlc, no Fast DDS linked), reads the state stream and the session catalog and prints
// every field as JSON. Each decoded field must equal what the Fast DDS client library reads from
// the same server: doubles exactly (both sides printed with %.17g), strings, enums as integers, the
// parachutes sequence element by element.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "integration/client_support.h"
#include "integration/process.h"
#include "parasim/client/parasim_client.h"

namespace parasim {
namespace {

using namespace std::chrono_literals;
using client::Client;
using client::ClientOptions;
using client::ClockMode;
using client::CreateRequest;

const std::string kServerExe = PARASIM_SERVER_EXE;
const std::string kReaderExe = PARASIM_CYCLONE_READER_EXE;

// ------------------------------------------------------------------- a JSON parser, just enough

struct Json {
  enum class Kind { kNull, kString, kNumber, kObject, kArray };
  Kind kind = Kind::kNull;
  std::string text;  // a string's value, or a number's token as printed
  std::vector<std::pair<std::string, Json>> members;  // in the order printed
  std::vector<Json> items;

  const Json* Find(const std::string& key) const {
    for (const auto& m : members) {
      if (m.first == key) return &m.second;
    }
    return nullptr;
  }
};

class JsonParser {
 public:
  explicit JsonParser(const std::string& text) : s_(text) {}

  /// The whole text as one value; false (and error()) if it is not exactly one.
  bool Parse(Json* out) {
    if (!Value(out)) return false;
    Space();
    if (i_ != s_.size()) return Fail("trailing characters");
    return true;
  }
  const std::string& error() const { return error_; }

 private:
  bool Fail(const std::string& why) {
    error_ = why + " at character " + std::to_string(i_);
    return false;
  }
  void Space() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\r')) ++i_;
  }
  bool Eat(char c) {
    Space();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  bool String(std::string* out) {
    if (!Eat('"')) return Fail("expected '\"'");
    out->clear();
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (c == '\\') {
        if (i_ >= s_.size()) return Fail("unterminated escape");
        const char e = s_[i_++];
        switch (e) {
          case '"':
            c = '"';
            break;
          case '\\':
            c = '\\';
            break;
          case '/':
            c = '/';
            break;
          case 'n':
            c = '\n';
            break;
          case 't':
            c = '\t';
            break;
          case 'r':
            c = '\r';
            break;
          case 'b':
            c = '\b';
            break;
          case 'f':
            c = '\f';
            break;
          case 'u': {
            if (i_ + 4 > s_.size()) return Fail("short \\u escape");
            const unsigned long code = std::strtoul(s_.substr(i_, 4).c_str(), nullptr, 16);
            if (code > 0x7f) return Fail("\\u escape beyond ASCII");
            c = static_cast<char>(code);
            i_ += 4;
            break;
          }
          default:
            return Fail("bad escape");
        }
      }
      out->push_back(c);
    }
    if (i_ >= s_.size()) return Fail("unterminated string");
    ++i_;
    return true;
  }
  bool Value(Json* out) {
    Space();
    if (i_ >= s_.size()) return Fail("expected a value");
    const char c = s_[i_];
    if (c == '"') {
      out->kind = Json::Kind::kString;
      return String(&out->text);
    }
    if (c == '{') {
      ++i_;
      out->kind = Json::Kind::kObject;
      if (Eat('}')) return true;
      do {
        std::string key;
        Json value;
        if (!String(&key)) return false;
        if (!Eat(':')) return Fail("expected ':'");
        if (!Value(&value)) return false;
        out->members.emplace_back(std::move(key), std::move(value));
      } while (Eat(','));
      return Eat('}') || Fail("expected '}'");
    }
    if (c == '[') {
      ++i_;
      out->kind = Json::Kind::kArray;
      if (Eat(']')) return true;
      do {
        Json value;
        if (!Value(&value)) return false;
        out->items.push_back(std::move(value));
      } while (Eat(','));
      return Eat(']') || Fail("expected ']'");
    }
    if (s_.compare(i_, 4, "null") == 0) {
      i_ += 4;
      return true;
    }
    const size_t start = i_;
    while (i_ < s_.size() &&
           std::string_view("+-0123456789.eE").find(s_[i_]) != std::string_view::npos) {
      ++i_;
    }
    if (i_ == start) return Fail("unexpected character");
    out->kind = Json::Kind::kNumber;
    out->text = s_.substr(start, i_ - start);
    return true;
  }

  const std::string& s_;
  size_t i_ = 0;
  std::string error_;
};

/// The JSON lines of a cyclone_reader log (its diagnostics, merged in, start with
/// "cyclone_reader:"); every line starting with '{' must parse.
std::vector<Json> JsonLines(const std::string& log) {
  std::vector<Json> out;
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != '{') continue;
    Json j;
    JsonParser parser(line);
    EXPECT_TRUE(parser.Parse(&j)) << parser.error() << ": " << line;
    out.push_back(std::move(j));
  }
  return out;
}

// ----------------------------------------------------------------------- field-by-field checks

std::string Exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

const Json& Member(const Json& o, const char* key) {
  static const Json kMissing;
  const Json* m = o.Find(key);
  EXPECT_NE(m, nullptr) << "field " << key << " missing";
  return m ? *m : kMissing;
}

void ExpectKeys(const Json& o, const std::vector<std::string>& keys) {
  ASSERT_EQ(o.kind, Json::Kind::kObject);
  std::vector<std::string> got;
  for (const auto& m : o.members) got.push_back(m.first);
  EXPECT_EQ(got, keys) << "not every field of the IDL type, or not in IDL order";
}

void ExpectString(const Json& o, const char* key, const std::string& want) {
  const Json& m = Member(o, key);
  EXPECT_EQ(m.kind, Json::Kind::kString) << key;
  EXPECT_EQ(m.text, want) << key;
}

void ExpectDouble(const Json& o, const char* key, double want) {
  const Json& m = Member(o, key);
  EXPECT_EQ(m.kind, Json::Kind::kNumber) << key << " = " << m.text;
  // The same %.17g text, and the same double once parsed back (round trip is exact).
  EXPECT_EQ(m.text, Exact(want)) << key;
  EXPECT_EQ(std::strtod(m.text.c_str(), nullptr), want) << key;
}

void ExpectInt(const Json& o, const char* key, long long want) {
  const Json& m = Member(o, key);
  EXPECT_EQ(m.kind, Json::Kind::kNumber) << key;
  EXPECT_EQ(m.text, std::to_string(want)) << key;
}

void ExpectUint(const Json& o, const char* key, unsigned long long want) {
  const Json& m = Member(o, key);
  EXPECT_EQ(m.kind, Json::Kind::kNumber) << key;
  EXPECT_EQ(m.text, std::to_string(want)) << key;
}

unsigned long long SeqOf(const Json& o) {
  return std::strtoull(Member(o, "seq").text.c_str(), nullptr, 10);
}

void ExpectStateEquals(const Json& j, const client::StateSample& s) {
  SCOPED_TRACE("State seq " + std::to_string(s.seq));
  ExpectKeys(j, {"server_id",
                 "session_id",
                 "run",
                 "seq",
                 "sim_time_s",
                 "wall_time_ns",
                 "north_m",
                 "east_m",
                 "altitude_m",
                 "v_north_m_s",
                 "v_east_m_s",
                 "v_down_m_s",
                 "airspeed_m_s",
                 "e0",
                 "e1",
                 "e2",
                 "e3",
                 "roll_deg",
                 "pitch_deg",
                 "yaw_deg",
                 "p_deg_s",
                 "q_deg_s",
                 "r_deg_s",
                 "alpha_deg",
                 "beta_deg",
                 "flight_path_deg",
                 "load_factor_g",
                 "parachutes"});
  ExpectString(j, "server_id", s.server_id);
  ExpectString(j, "session_id", s.session_id);
  ExpectUint(j, "run", s.run);
  ExpectUint(j, "seq", s.seq);
  ExpectDouble(j, "sim_time_s", s.sim_time_s);
  ExpectInt(j, "wall_time_ns", s.wall_time_ns);
  ExpectDouble(j, "north_m", s.north_m);
  ExpectDouble(j, "east_m", s.east_m);
  ExpectDouble(j, "altitude_m", s.altitude_m);
  ExpectDouble(j, "v_north_m_s", s.v_north_m_s);
  ExpectDouble(j, "v_east_m_s", s.v_east_m_s);
  ExpectDouble(j, "v_down_m_s", s.v_down_m_s);
  ExpectDouble(j, "airspeed_m_s", s.airspeed_m_s);
  ExpectDouble(j, "e0", s.e0);
  ExpectDouble(j, "e1", s.e1);
  ExpectDouble(j, "e2", s.e2);
  ExpectDouble(j, "e3", s.e3);
  ExpectDouble(j, "roll_deg", s.roll_deg);
  ExpectDouble(j, "pitch_deg", s.pitch_deg);
  ExpectDouble(j, "yaw_deg", s.yaw_deg);
  ExpectDouble(j, "p_deg_s", s.p_deg_s);
  ExpectDouble(j, "q_deg_s", s.q_deg_s);
  ExpectDouble(j, "r_deg_s", s.r_deg_s);
  ExpectDouble(j, "alpha_deg", s.alpha_deg);
  ExpectDouble(j, "beta_deg", s.beta_deg);
  ExpectDouble(j, "flight_path_deg", s.flight_path_deg);
  ExpectDouble(j, "load_factor_g", s.load_factor_g);
  const Json& chutes = Member(j, "parachutes");
  ASSERT_EQ(chutes.kind, Json::Kind::kArray);
  ASSERT_EQ(chutes.items.size(), s.parachutes.size());
  for (size_t i = 0; i < s.parachutes.size(); ++i) {
    SCOPED_TRACE("parachutes[" + std::to_string(i) + "]");
    const Json& p = chutes.items[i];
    const client::ParachuteState& want = s.parachutes[i];
    ExpectKeys(p, {"name", "stage", "status", "drag_area_m2", "drag_N", "riser_force_N",
                   "canopy_alpha_deg", "canopy_roll_deg", "canopy_pitch_deg", "canopy_yaw_deg",
                   "bridle_force_N"});
    ExpectString(p, "name", want.name);
    ExpectInt(p, "stage", want.stage);
    ExpectInt(p, "status", static_cast<int>(want.status));
    ExpectDouble(p, "drag_area_m2", want.drag_area_m2);
    ExpectDouble(p, "drag_N", want.drag_N);
    ExpectDouble(p, "riser_force_N", want.riser_force_N);
    ExpectDouble(p, "canopy_alpha_deg", want.canopy_alpha_deg);
    ExpectDouble(p, "canopy_roll_deg", want.canopy_roll_deg);
    ExpectDouble(p, "canopy_pitch_deg", want.canopy_pitch_deg);
    ExpectDouble(p, "canopy_yaw_deg", want.canopy_yaw_deg);
    ExpectDouble(p, "bridle_force_N", want.bridle_force_N);
  }
}

void ExpectInfoEquals(const Json& j, const client::SessionInfoSample& s) {
  SCOPED_TRACE("SessionInfo seq " + std::to_string(s.seq));
  ExpectKeys(j, {"server_id", "session_id", "run", "seq", "sim_time_s", "wall_time_ns",
                 "mission_name", "model", "clock_mode", "time_scale", "status", "fault_reason",
                 "stream_rate_hz", "created_wall_time_ns", "key_expr_prefix"});
  ExpectString(j, "server_id", s.server_id);
  ExpectString(j, "session_id", s.session_id);
  ExpectUint(j, "run", s.run);
  ExpectUint(j, "seq", s.seq);
  ExpectDouble(j, "sim_time_s", s.sim_time_s);
  ExpectInt(j, "wall_time_ns", s.wall_time_ns);
  ExpectString(j, "mission_name", s.mission_name);
  ExpectString(j, "model", s.model);
  ExpectInt(j, "clock_mode", static_cast<int>(s.clock_mode));
  ExpectDouble(j, "time_scale", s.time_scale);
  ExpectInt(j, "status", static_cast<int>(s.status));
  ExpectString(j, "fault_reason", s.fault_reason);
  ExpectDouble(j, "stream_rate_hz", s.stream_rate_hz);
  ExpectInt(j, "created_wall_time_ns", s.created_wall_time_ns);
  ExpectString(j, "key_expr_prefix", s.key_expr_prefix);
}

// ---------------------------------------------------------------------------- the processes

using testing::Must;

class CycloneInteropTest : public ::testing::Test {
 protected:
  // googletest skips every test of a suite whose SetUpTestSuite failed, and CTest counts a
  // skipped test as no failure: the reason the server or client did not start is kept here
  // instead and fails each test (SetUp).
  static void SetUpTestSuite() { setup_error_ = new std::string(StartServerAndClient()); }
  static std::string StartServerAndClient() {
    server_id_ = new std::string("cy" + std::to_string(getpid()));
    domain_ = testing::TestDomain(3);
    const std::string data_dir = ::testing::TempDir() + "/parasim_cy_" + *server_id_;
    std::filesystem::remove_all(data_dir);
    server_ = new testing::Process(
        {kServerExe, "--loopback", "--domain", std::to_string(domain_), "--server-id", *server_id_,
         "--data-dir", data_dir, "--log-level", "info"},
        ::testing::TempDir() + "/parasim_cy_" + *server_id_ + ".log");
    if (!server_->WaitForLog("ready", 20s)) return "the server is not ready:\n" + server_->Log();
    client_ = new Client(testing::LoopbackClientOptions(domain_, *server_id_, "cy"));
    if (const auto s = client_->WaitForServer(10s); !s.ok()) return s.ToString();
    return "";
  }
  void SetUp() override { ASSERT_EQ(*setup_error_, ""); }
  static void TearDownTestSuite() {
    delete setup_error_;
    setup_error_ = nullptr;
    delete client_;
    client_ = nullptr;
    if (server_) {
      server_->Terminate();
      server_->Wait(20s);
    }
    delete server_;
    server_ = nullptr;
    delete server_id_;
    server_id_ = nullptr;
  }

  // The server's partition, where its one writer per topic carries every session.
  static std::string Partition() { return "parasim/" + *server_id_; }
  static std::string KeyPrefix(const std::string& session) {
    return "parasim/" + *server_id_ + "/" + session;
  }

  /// A LOCKSTEP `ard` session moved past the drogue deployment: 3 x 50 samples (1.5 s), DEPLOY
  /// drogue, 2 x 25 samples, so that the parachutes sequence carries a drogue that is inflating
  /// or open (stage, status, drag area, drag and riser force all non-zero) and a stowed main.
  static client::ReplyResult PrepareSession(const std::string& id) {
    CreateRequest c;
    c.session_id = id;
    c.mission_name = "ard";
    c.clock_mode = ClockMode::kLockstep;
    Must(client_->Create(c));
    for (int i = 0; i < 3; ++i) Must(client_->Step(id, 50));
    Must(client_->Deploy(id, "drogue"));
    Must(client_->Step(id, 25));
    return Must(client_->Step(id, 25));
  }

  /// A LOCKSTEP `ard` session of model sm2 moved past the timeline's drogue snatch (3.34 s): 4 x
  /// 100 samples (4.0 s), so that the drogue carries a canopy attitude and bridle loads.
  static client::ReplyResult PrepareSm2Session(const std::string& id) {
    CreateRequest c;
    c.session_id = id;
    c.mission_name = "ard";
    c.model = "sm2";
    c.clock_mode = ClockMode::kLockstep;
    Must(client_->Create(c));
    client::ReplyResult last;
    for (int i = 0; i < 4; ++i) last = Must(client_->Step(id, 100));
    return last;
  }

  // A Cyclone reader of the server's partition that keeps the samples of `session`.
  static std::unique_ptr<testing::Process> StartReader(const std::string& session,
                                                       const std::string& topic, int count,
                                                       int timeout_s, const std::string& tag) {
    return std::make_unique<testing::Process>(
        std::vector<std::string>{kReaderExe, "--domain", std::to_string(domain_), "--partition",
                                 Partition(), "--session", session, "--topic", topic, "--count",
                                 std::to_string(count), "--timeout", std::to_string(timeout_s)},
        ::testing::TempDir() + "/parasim_cy_" + *server_id_ + "_" + tag + ".log");
  }

  // The newest state of `session` read by a Cyclone late joiner (one JSON line) and by the Fast
  // DDS client library (also a transient-local late joiner); empty if either did not get it (the
  // test has failed then).
  static std::optional<std::pair<Json, client::StateSample>> ReadNewestStateWithBoth(
      const std::string& session, const std::string& tag) {
    auto reader = StartReader(session, "state", 1, 20, tag);
    const std::optional<int> rc = reader->Wait(30s);
    EXPECT_TRUE(rc.has_value()) << reader->Log();
    EXPECT_EQ(rc.value_or(-1), 0) << reader->Log();
    std::vector<Json> lines = JsonLines(reader->Log());
    EXPECT_EQ(lines.size(), 1u) << reader->Log();
    StatusOr<client::GetResult> got =
        client_->Get("parasim/" + *server_id_ + "/" + session + "/state", 5s);
    EXPECT_TRUE(got.ok()) << got.status().ToString();
    if (!got.ok()) return std::nullopt;
    EXPECT_EQ(got->states.size(), 1u);
    if (!rc || *rc != 0 || lines.size() != 1 || got->states.size() != 1) return std::nullopt;
    return std::make_pair(std::move(lines[0]), got->states[0]);
  }

  static std::string* setup_error_;
  static std::string* server_id_;
  static int domain_;
  static testing::Process* server_;
  static Client* client_;
};
std::string* CycloneInteropTest::setup_error_ = nullptr;
std::string* CycloneInteropTest::server_id_ = nullptr;
int CycloneInteropTest::domain_ = 0;
testing::Process* CycloneInteropTest::server_ = nullptr;
Client* CycloneInteropTest::client_ = nullptr;

TEST_F(CycloneInteropTest, LateJoiningCycloneReaderDecodesTheStateFieldForField) {
  const client::ReplyResult last = PrepareSession("cys");
  ASSERT_TRUE(last.result_state.has_value());
  ASSERT_GE(last.result_state->parachutes.size(), 2u);
  const client::ParachuteState& drogue = last.result_state->parachutes[0];
  EXPECT_EQ(drogue.name, "drogue");
  EXPECT_NE(drogue.status, client::ParachuteStatus::kStowed);
  EXPECT_GT(drogue.drag_area_m2, 0.0);
  EXPECT_GT(drogue.riser_force_N, 0.0);
  EXPECT_EQ(drogue.canopy_alpha_deg, 0.0);  // SM1: no canopy attitude
  EXPECT_EQ(drogue.canopy_pitch_deg, 0.0);
  EXPECT_EQ(drogue.bridle_force_N, 0.0);

  // The same sample read by Cyclone and by the Fast DDS client library.
  const auto both = ReadNewestStateWithBoth("cys", "state");
  ASSERT_TRUE(both.has_value());
  const auto& [cyclone, fast] = *both;
  EXPECT_EQ(fast.sim_time_s, last.result_state->sim_time_s);
  ExpectStateEquals(cyclone, fast);
  Must(client_->Delete("cys"));
}

// SM1 leaves the canopy fields 0; an SM2 session fills them, and they must decode bit-exact too.
TEST_F(CycloneInteropTest, CycloneReaderDecodesTheCanopyAttitudeOfAnSm2Session) {
  const client::ReplyResult last = PrepareSm2Session("cy2");
  ASSERT_TRUE(last.result_state.has_value());
  ASSERT_GE(last.result_state->parachutes.size(), 2u);
  const client::ParachuteState& drogue = last.result_state->parachutes[0];
  EXPECT_EQ(drogue.name, "drogue");
  EXPECT_NE(drogue.status, client::ParachuteStatus::kStowed);
  EXPECT_NE(drogue.canopy_pitch_deg, 0.0);  // about -76 deg: x_C points down the lines
  EXPECT_GE(drogue.canopy_alpha_deg, 0.0);  // small: the drogue flies with the airflow
  EXPECT_GT(drogue.bridle_force_N, 0.0);

  const auto both = ReadNewestStateWithBoth("cy2", "sm2");
  ASSERT_TRUE(both.has_value());
  const auto& [cyclone, fast] = *both;
  EXPECT_EQ(fast.sim_time_s, last.result_state->sim_time_s);
  EXPECT_EQ(fast.parachutes[0].canopy_pitch_deg, drogue.canopy_pitch_deg);
  ExpectStateEquals(cyclone, fast);
  Must(client_->Delete("cy2"));
}

TEST_F(CycloneInteropTest, LateJoiningCycloneReaderDecodesTheSessionInfoFieldForField) {
  PrepareSession("cyi");
  auto reader = StartReader("cyi", "info", 1, 20, "info");
  const std::optional<int> rc = reader->Wait(30s);
  ASSERT_TRUE(rc.has_value()) << reader->Log();
  ASSERT_EQ(*rc, 0) << reader->Log();
  const std::vector<Json> lines = JsonLines(reader->Log());
  ASSERT_EQ(lines.size(), 1u) << reader->Log();

  StatusOr<client::GetResult> got = client_->Get("parasim/" + *server_id_ + "/cyi/info", 5s);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  ASSERT_EQ(got->sessions.size(), 1u);
  const client::SessionInfoSample& fast = got->sessions[0];
  EXPECT_EQ(fast.clock_mode, ClockMode::kLockstep);
  EXPECT_EQ(fast.status, client::SessionStatus::kRunning);
  EXPECT_EQ(fast.key_expr_prefix, KeyPrefix("cyi"));
  ExpectInfoEquals(lines[0], fast);
  Must(client_->Delete("cyi"));
}

// The live stream: the reader joins (transient-local gives it the current state first), then
// the session is stepped 5 times by one sample, each step publishing exactly one new state. The
// reader, asked for 6 samples (the late joiner's copy and the 5 live ones), must see them in
// order with consecutive seq numbers, the last being the newest state.
TEST_F(CycloneInteropTest, CycloneReaderFollowsTheLiveStateStream) {
  const client::ReplyResult before = PrepareSession("cyl");
  ASSERT_TRUE(before.result_state.has_value());
  constexpr int kLiveSteps = 5;
  auto reader = StartReader("cyl", "state", 1 + kLiveSteps, 30, "live");
  auto lines_seen = [&]() { return JsonLines(reader->Log()); };
  auto wait_for_lines = [&](size_t n) {
    const auto deadline = std::chrono::steady_clock::now() + 15s;
    while (std::chrono::steady_clock::now() < deadline) {
      if (lines_seen().size() >= n || reader->Exited()) break;
      std::this_thread::sleep_for(10ms);
    }
    return lines_seen().size() >= n;
  };
  ASSERT_TRUE(wait_for_lines(1)) << reader->Log();
  std::vector<double> stepped_times;
  for (int i = 0; i < kLiveSteps; ++i) {
    const client::ReplyResult r = Must(client_->Step("cyl", 1));
    ASSERT_TRUE(r.result_state.has_value());
    stepped_times.push_back(r.result_state->sim_time_s);
    // Wait until the reader printed it, so that its keep-last-1 history never drops one.
    ASSERT_TRUE(wait_for_lines(static_cast<size_t>(i) + 2)) << reader->Log();
  }
  const std::optional<int> rc = reader->Wait(20s);
  ASSERT_TRUE(rc.has_value()) << reader->Log();
  ASSERT_EQ(*rc, 0) << reader->Log();
  const std::vector<Json> lines = lines_seen();
  ASSERT_EQ(lines.size(), static_cast<size_t>(1 + kLiveSteps)) << reader->Log();

  EXPECT_EQ(Member(lines[0], "sim_time_s").text, Exact(before.result_state->sim_time_s));
  for (size_t i = 1; i < lines.size(); ++i) {
    EXPECT_EQ(SeqOf(lines[i]), SeqOf(lines[i - 1]) + 1) << "line " << i;
    EXPECT_EQ(Member(lines[i], "sim_time_s").text, Exact(stepped_times[i - 1])) << "line " << i;
  }
  StatusOr<client::GetResult> got = client_->Get("parasim/" + *server_id_ + "/cyl/state", 5s);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  ASSERT_EQ(got->states.size(), 1u);
  ExpectStateEquals(lines.back(), got->states[0]);
  Must(client_->Delete("cyl"));
}

TEST_F(CycloneInteropTest, CycloneReaderExitsWithThreeOnTimeout) {
  auto reader = StartReader("no_such_session", "state", 1, 1, "timeout");
  const std::optional<int> rc = reader->Wait(20s);
  ASSERT_TRUE(rc.has_value()) << reader->Log();
  EXPECT_EQ(*rc, 3) << reader->Log();
  EXPECT_TRUE(JsonLines(reader->Log()).empty()) << reader->Log();
}

}  // namespace
}  // namespace parasim
