// libFuzzer harness of the command path of parasim-server: command samples decoded from bytes by
// the type support the server registers (transport/type_support.h: fastddsgen's, Fast CDR), as
// the command reader receives them, converted
// (transport/conversion.h) and executed against a real session::SessionManager, and their
// replies and streamed samples converted and serialized as the transport writes them. No DDS
// participant: the bytes stand for what arrives from the network.
//
// One input is a short session's life: up to kMaxCommands commands (command_input.h) against a
// fresh manager whose missions are the repository's config/missions and whose inline missions may
// name tables there and in config/aero, as with the shipped config/server.yaml. No recording (no
// data_dir). The scheduler's threads are not started: Execute runs each command to its end on
// this thread, so that every input runs the same way.
//
// The bound on the work of one input: Execute runs a STEP or RUN_UNTIL to its end, and a
// RUN_UNTIL to the ground of the reference mission is 79,300 samples (793 s of flight at 100 Hz,
// seconds of work under the sanitizers for every input that asks for it). The manager's
// limits.max_run_samples ends every run after kRunSamples output samples (a session of the server
// can have the same limit), so that a STEP or RUN_UNTIL costs at most that many samples, and an
// input, with one run per CREATE or RESET, at most kMaxCommands runs of kRunSamples. At the
// reference mission's 100 Hz output that is 5 s of flight: mortar fire, and a parachute that a
// DEPLOY or an early event opens.
//
// The contract: a command is decoded or dropped (a sample that does not deserialize); a bad
// command gets an error reply (Status) with a message, never a crash, an abort, a hang or
// unbounded memory; every reply and sample can be serialized for the wire.
#include <fastdds/rtps/common/SerializedPayload.h>
#include <spdlog/spdlog.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "command_input.h"
#include "parasimPubSubTypes.h"
#include "session/session_manager.h"
#include "transport/conversion.h"
#include "transport/idl_enums.h"
#include "transport/type_support.h"

namespace {

using namespace parasim;
using eprosima::fastrtps::rtps::SerializedPayload_t;

constexpr long kRunSamples = 500;
const char* const kServerId = "fuzz";

// Every sample must fit the wire: a reply that cannot be serialized never reaches its client.
template <typename Type, typename T>
void Serialize(Type& type, T* sample, const char* what) {
  SerializedPayload_t payload(type.getSerializedSizeProvider(sample)());
  if (!type.serialize(sample, &payload)) {
    std::fprintf(stderr, "command_fuzzer: a %s does not serialize\n", what);
    std::abort();
  }
}

// What the transport's sink does with the manager's output, without the writers.
class WireSink : public session::ManagerSink {
 public:
  void OnState(const std::string& session_id, uint32_t run,
               const std::vector<std::string>& parachutes, const sim::Sample& sample, uint64_t seq,
               int64_t wall_time_ns) override {
    transport::FillIdlState(kServerId, session_id, run, parachutes, sample, seq, wall_time_ns,
                            &state_);
    Serialize(state_type_, &state_, "State");
  }
  void OnEvent(const session::SessionInfoView& info, const session::SessionEvent& event,
               int64_t wall_time_ns) override {
    idl::Event e = transport::ToIdlEvent(kServerId, info, event, wall_time_ns);
    Serialize(event_type_, &e, "Event");
  }
  void OnInfo(const session::SessionInfoView& info, int64_t wall_time_ns) override {
    idl::SessionInfo i = transport::ToIdlSessionInfo(kServerId, info, wall_time_ns);
    Serialize(info_type_, &i, "SessionInfo");
  }
  void OnDeleted(const std::string& /*session_id*/, int64_t /*wall_time_ns*/) override {}

 private:
  idl::State state_;  // reused, as the transport reuses one per session
  idl::StatePubSubType state_type_;
  idl::EventPubSubType event_type_;
  idl::SessionInfoPubSubType info_type_;
};

session::ManagerOptions Options(int64_t* now_ns) {
  session::ManagerOptions o;
  o.missions_dir = std::string(PARASIM_SOURCE_DIR) + "/config/missions";
  o.table_dirs = {std::string(PARASIM_SOURCE_DIR) + "/config/aero"};
  o.max_sessions = 4;  // small, so that the limit is met too
  o.limits.max_run_samples = kRunSamples;
  // Clocks that advance 1 ms per reading: the same input runs the same way every time.
  o.clock = [now_ns] { return *now_ns += 1000000; };
  o.steady_clock = [now_ns] { return *now_ns += 1000000; };
  return o;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  spdlog::set_level(spdlog::level::off);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  int64_t now_ns = 1700000000000000000;
  WireSink sink;
  session::SessionManager manager(Options(&now_ns), &sink);
  transport::ParasimTypeSupport<idl::CommandPubSubType> command_type;
  idl::ReplyPubSubType reply_type;
  for (const std::vector<uint8_t>& record : fuzz::SplitRecords(data, size)) {
    SerializedPayload_t payload(static_cast<uint32_t>(record.size()));
    if (!record.empty()) std::memcpy(payload.data, record.data(), record.size());
    payload.length = static_cast<uint32_t>(record.size());
    idl::Command command;
    // The server drops a sample that does not deserialize (transport/server_bridge.cc).
    if (!command_type.deserialize(&payload, &command)) continue;
    // As the server's command service does (transport/server_bridge.cc), but for every server id.
    idl::Reply reply;
    reply.request_id(command.request_id());
    reply.client_id(command.client_id());
    reply.server_id(kServerId);
    reply.session_id(command.session_id());
    StatusOr<session::CommandRequest> request = transport::FromIdlCommand(command);
    if (!request.ok()) {
      reply.code(transport::ToIdlCode(request.status().code()));
      reply.message(request.status().message());
    } else {
      session::CommandRequest queued = *request;
      queued.client_id = command.client_id().to_string();
      const session::CommandResult result = manager.Execute(queued);
      transport::FillIdlReply(kServerId, result, now_ns, &reply);
    }
    reply.wall_time_ns(now_ns);
    Serialize(reply_type, &reply, "Reply");
    // A refusal says why: an error code with an empty message tells a client nothing.
    if (reply.code() != idl::OK && reply.message().empty()) {
      std::fprintf(stderr, "command_fuzzer: reply code %u without a message\n",
                   static_cast<unsigned>(reply.code()));
      std::abort();
    }
    if (std::getenv("PARASIM_FUZZ_VERBOSE")) {
      const auto kind = transport::FromIdl(command.kind());
      std::fprintf(stderr, "%s %s -> code %u %s\n", kind ? protocol::IdlName(*kind) : "?",
                   command.session_id().c_str(), static_cast<unsigned>(reply.code()),
                   reply.message().c_str());
    }
  }
  return 0;
}
