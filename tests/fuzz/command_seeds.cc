// The seed corpus of command_fuzzer (tests/fuzz/corpus/command_fuzzer/): commands of every kind,
// serialized by the generated type support as a client writes them, in short sessions of the
// shipped missions by name and inline, in each clock mode and with each model, and the errors a
// client can make. Regression inputs (regression-*) are kept by hand, not made here.
//
//   command_fuzzer_seeds write DIR   writes the seeds into DIR
//   command_fuzzer_seeds check DIR   fails, naming them, if DIR's seeds are not what it would write
//                                    (the IDL or the scenarios changed: write them again)
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "command_input.h"
#include "parasimPubSubTypes.h"

namespace {

using namespace parasim;
using Bytes = std::vector<uint8_t>;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "command_fuzzer_seeds: cannot read %s\n", path.c_str());
    std::exit(2);
  }
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A mission file without its comments (seeds stay small; the loader sees the same document).
std::string WithoutComments(const std::string& yaml) {
  std::istringstream in(yaml);
  std::string out, line;
  while (std::getline(in, line)) {
    const size_t hash = line.find(" #");
    if (hash != std::string::npos) line.erase(hash);
    while (!line.empty() && line.back() == ' ') line.pop_back();
    if (line.empty() || line.front() == '#') continue;
    out += line + "\n";
  }
  return out;
}

const std::string kMissions = std::string(PARASIM_SOURCE_DIR) + "/config/missions/";

idl::Command Make(idl::CommandKind kind, const std::string& session = "") {
  static int request = 0;
  idl::Command c;
  c.request_id("r" + std::to_string(++request));
  c.client_id("seed");
  c.server_id("fuzz");
  c.session_id(session);
  c.kind(kind);
  c.bridle_count(1);
  return c;
}

idl::Command Create(const std::string& session, const std::string& mission, idl::ClockMode mode) {
  idl::Command c = Make(idl::CREATE, session);
  c.mission_name(mission);
  c.clock_mode(mode);
  return c;
}

idl::Command CreateInline(const std::string& session, const std::string& name,
                          const std::string& yaml, idl::ClockMode mode,
                          const std::string& model = "") {
  idl::Command c = Create(session, name, mode);
  c.mission_yaml(yaml);
  c.model(model);
  return c;
}

idl::Command Step(const std::string& session, uint32_t samples, double duration_s = 0) {
  idl::Command c = Make(idl::STEP, session);
  c.step_samples(samples);
  c.step_duration_s(duration_s);
  return c;
}

idl::Command RunUntil(const std::string& session, idl::UntilKind kind, double value,
                      const std::string& event = "") {
  idl::Command c = Make(idl::RUN_UNTIL, session);
  c.until_kind(kind);
  if (kind == idl::UNTIL_ALTITUDE) c.until_altitude_m(value);
  if (kind == idl::UNTIL_SIM_TIME) c.until_sim_time_s(value);
  c.until_event(event);
  return c;
}

idl::Command Chute(idl::CommandKind kind, const std::string& session, const std::string& name,
                   uint16_t count = 1) {
  idl::Command c = Make(kind, session);
  c.parachute_name(name);
  c.bridle_count(count);
  return c;
}

idl::Command Set(const std::string& session, const std::string& key, const std::string& value) {
  idl::Command c = Make(idl::SET, session);
  c.set_key(key);
  c.set_value(value);
  return c;
}

// As a DataReader receives it: encapsulation, then the sample (little-endian, as Fast DDS writes
// on x86, or big-endian as another host may).
Bytes Payload(idl::Command c, bool big_endian = false) {
  if (!big_endian) {
    idl::CommandPubSubType type;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&c)());
    if (!type.serialize(&c, &payload)) std::exit(3);
    return Bytes(payload.data, payload.data + payload.length);
  }
  std::vector<char> buffer(idl::Command::getCdrSerializedSize(c) + 4);
  eprosima::fastcdr::FastBuffer fast(buffer.data(), buffer.size());
  eprosima::fastcdr::Cdr cdr(fast, eprosima::fastcdr::Cdr::BIG_ENDIANNESS,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  c.serialize(cdr);
  return Bytes(buffer.begin(),
               buffer.begin() + static_cast<std::ptrdiff_t>(cdr.getSerializedDataLength()));
}

Bytes Input(const std::vector<idl::Command>& commands) {
  std::vector<Bytes> records;
  for (const idl::Command& c : commands) records.push_back(Payload(c));
  return fuzz::JoinRecords(records);
}

std::map<std::string, Bytes> Seeds() {
  const std::string ard = WithoutComments(ReadFile(kMissions + "ard.yaml"));
  const std::string ballistic = WithoutComments(ReadFile(kMissions + "ballistic.yaml"));
  const std::string s = "f1";
  std::map<std::string, Bytes> seeds;
  seeds["list"] = Input({Make(idl::LIST)});
  seeds["list-big-endian"] = fuzz::JoinRecords({Payload(Make(idl::LIST), true)});
  seeds["ard-lockstep-step-get-delete"] =
      Input({Create(s, "ard", idl::LOCKSTEP), Step(s, 10), Step(s, 0, 0.25), Make(idl::GET, s),
             Make(idl::LIST), Make(idl::DELETE, s), Make(idl::GET, s)});
  seeds["ard-parachute-commands"] =
      Input({Create("", "ard", idl::LOCKSTEP), Chute(idl::DEPLOY, "s1", "drogue"), Step("s1", 40),
             Chute(idl::DISREEF, "s1", "drogue"), Step("s1", 20),
             Chute(idl::CUT_BRIDLE, "s1", "drogue", 2), Chute(idl::RELEASE, "s1", "drogue"),
             Chute(idl::DEPLOY, "s1", "main"), Step("s1", 20), Make(idl::GET, "s1")});
  seeds["ard-run-until"] =
      Input({Create(s, "ard", idl::LOCKSTEP), RunUntil(s, idl::UNTIL_SIM_TIME, 0.5),
             RunUntil(s, idl::UNTIL_ALTITUDE, 13900), RunUntil(s, idl::UNTIL_EVENT, 0, "fault"),
             Make(idl::RESET, s), RunUntil(s, idl::UNTIL_ALTITUDE, 0)});
  seeds["ard-real-time-settings"] = Input([&] {
    idl::Command create = Create(s, "ard", idl::REAL_TIME);
    create.time_scale(2);
    create.stream_rate_hz(20);
    return std::vector<idl::Command>{create,
                                     Make(idl::START, s),
                                     Make(idl::PAUSE, s),
                                     Step(s, 5),
                                     Make(idl::RESUME, s),
                                     Set(s, "time_scale", "3"),
                                     Set(s, "stream_rate_hz", "100"),
                                     Set(s, "wind", "3.5,-2"),
                                     Make(idl::PAUSE, s),
                                     Make(idl::RESET, s),
                                     Make(idl::DELETE, s)};
  }());
  seeds["ballistic-inline-as-fast-as-possible"] =
      Input({CreateInline(s, "ballistic", ballistic, idl::AS_FAST_AS_POSSIBLE), Make(idl::START, s),
             Make(idl::GET, s), Make(idl::PAUSE, s), Step(s, 10), Make(idl::LIST)});
  seeds["ballistic-campaign"] = Input([&] {
    idl::Command create = Make(idl::CREATE, s);
    create.mission_name("mc");
    create.campaign_yaml(
        "mission: ballistic.yaml\nruns: 2\nseed: 5\ndispersions:\n"
        "  - {path: vehicle.mass.mass_kg, normal: {sigma: 10}}\n");
    return std::vector<idl::Command>{create,
                                     Step(s, 5),
                                     Make(idl::START, s),
                                     Make(idl::GET, s),
                                     Make(idl::PAUSE, s),
                                     Make(idl::RESUME, s),
                                     Make(idl::LIST),
                                     Make(idl::DELETE, s)};
  }());
  seeds["ard-inline-sm2"] =
      Input({CreateInline(s, "ard_inline", ard, idl::LOCKSTEP, "sm2"), Step(s, 5),
             Chute(idl::DEPLOY, s, "drogue"), Step(s, 20), Make(idl::GET, s)});
  seeds["ballistic-by-name-sm2"] =
      Input({[&] {
               idl::Command c = Create("", "ballistic", idl::LOCKSTEP);
               c.model("sm2");
               return c;
             }(),
             RunUntil("s1", idl::UNTIL_SIM_TIME, 1.0), Make(idl::GET, "s1")});
  seeds["ard-checkpoint-restore"] = Input([&] {
    idl::Command restore = Make(idl::RESTORE, "f2");
    restore.restore_run(1);
    idl::Command other = restore;
    other.session_id("f3");
    other.mission_name("ballistic");
    return std::vector<idl::Command>{Create(s, "ard", idl::LOCKSTEP),
                                     Step(s, 25),
                                     Make(idl::CHECKPOINT, s),
                                     restore,
                                     other,
                                     Make(idl::RESTORE, ""),
                                     Step("f2", 5),
                                     Make(idl::GET, "f2"),
                                     Make(idl::CHECKPOINT, "nope")};
  }());
  seeds["errors"] =
      Input({Make(idl::GET, "nope"), Create("", "missing", idl::LOCKSTEP),
             Create("", "../config/missions/ard", idl::LOCKSTEP), Make(idl::CREATE, ""),
             Create(s, "ballistic", idl::LOCKSTEP), Create(s, "ballistic", idl::LOCKSTEP),
             Make(idl::START, s), Chute(idl::DEPLOY, s, "none"), Set(s, "bogus", "1"),
             Chute(idl::CUT_BRIDLE, s, "none", 0), Step(s, 0, 0), Make(idl::DELETE, s)});
  return seeds;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 || (std::string(argv[1]) != "write" && std::string(argv[1]) != "check")) {
    std::fprintf(stderr, "usage: %s write|check DIR\n", argv[0]);
    return 2;
  }
  const bool write = std::string(argv[1]) == "write";
  const std::string dir = argv[2];
  int stale = 0;
  for (const auto& [name, bytes] : Seeds()) {
    const std::string path = dir + "/" + name;
    if (write) {
      std::ofstream(path, std::ios::binary)
          .write(reinterpret_cast<const char*>(bytes.data()),
                 static_cast<std::streamsize>(bytes.size()));
      continue;
    }
    std::ifstream in(path, std::ios::binary);
    const Bytes committed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.is_open() || committed != bytes) {
      std::fprintf(stderr, "stale or missing seed: %s\n", path.c_str());
      ++stale;
    }
  }
  if (stale > 0) {
    std::fprintf(stderr, "%d seed(s) differ from what the generator writes: run `%s write %s`\n",
                 stale, argv[0], dir.c_str());
    return 1;
  }
  return 0;
}
