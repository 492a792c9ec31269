// A fake parasim server for the client tests, run as a separate process:
//
//   parasim_fake_server DOMAIN SERVER_ID [--manual-liveliness] [--no-reply-writer] SESSION...
//
// It speaks the wire protocol of docs/transport.md and docs/protocol.md with canned content, built
// from the IDL types directly (not through the client's conversions, which the tests check):
// - ServerInfo on parasim/SERVER_ID/server;
// - per SESSION an instance of the server's State, SessionInfo and Event writers (one of each,
//   in partition parasim/SERVER_ID, as parasim-server has them): State seq 1..3 written at
//   start, SessionInfo seq 1 and one Event; every second session (s2, s4...) is model SM2, its
//   drogue with the canopy fields set (all 0 in the others, as in an SM1 session);
// - a command service: LIST, GET, CREATE answered with canned replies, any other kind with
//   FAILED_PRECONDITION; a command for session "no-reply" is never answered.
// Writers use the role profiles of config/qos/parasim_qos.xml as they are (the stream and catalog
// writers assert AUTOMATIC liveliness there), as parasim-server does. Like parasim-server, it
// keeps the last replies as live instances and unregisters the oldest beyond a limit (16 here).
// --manual-liveliness: the ServerInfo writer offers MANUAL_BY_TOPIC liveliness (the profile's
// lease) and asserts it every 0.5 s, the change the client proposes for parasim-server so that a
// killed server is noticed within the lease even while other servers run (Fast DDS 2.9 asserts
// all AUTOMATIC writers on any participant's liveliness message; see parasim_client.cc).
// --no-reply-writer: no reply writer at all (commands are read and never answered), a server
// that a client finds only half of, as one whose discovery is still under way.
//
// Stdin, one command a line (answers on stdout):
//   state SESSION     write the next State of SESSION          -> "STATE SESSION SEQ"
//   add SESSION       a new session (info, 3 states, 1 event)    -> "ADDED SESSION"
//   remove SESSION    dispose its info instance, unregister its state and events instances
//                                                                -> "REMOVED SESSION"
// It prints "READY" once everything is written, "COMMAND KIND REQUEST_ID" per command received,
// and exits cleanly when stdin closes (or after 120 s).
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <exception>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "common/key_expr.h"
#include "parasim.h"
#include "transport/fastdds_log.h"
#include "transport/participant.h"
#include "transport/qos.h"
#include "transport/topics.h"

namespace {

namespace dds = eprosima::fastdds::dds;
namespace idl = parasim::idl;
namespace transport = parasim::transport;
using eprosima::fastrtps::types::ReturnCode_t;

std::int64_t WallNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void Print(const std::string& line) {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

struct Session {
  std::string id;
  dds::DataWriter* state_writer = nullptr;  // the server's writers, shared by every session
  dds::DataWriter* info_writer = nullptr;
  dds::DataWriter* events_writer = nullptr;
  bool sm2 = false;  // its parachutes carry a canopy attitude, as an SM2 session's do
  idl::State state;
  idl::SessionInfo info;
};

class FakeServer {
 public:
  FakeServer(int domain, std::string server_id, bool manual_liveliness, bool reply_writer)
      : server_id_(std::move(server_id)), manual_liveliness_(manual_liveliness) {
    transport::ParticipantOptions options;
    options.domain_id = domain;
    options.profile = transport::kLoopbackParticipantProfile;
    options.name = "parasim_fake_server " + server_id_;
    participant_ = std::make_unique<transport::Participant>(options);
    topics_ = transport::AddParasimTopics(*participant_);

    const std::string partition = "parasim/" + server_id_;
    server_publisher_ = participant_->CreatePublisher({partition});
    server_info_writer_ = participant_->CreateWriter(
        server_publisher_, topics_.server_info, transport::WriterProfile(transport::Role::kInfo),
        [manual_liveliness](dds::DataWriterQos& qos) {
          if (manual_liveliness) qos.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
        });
    if (reply_writer) {
      reply_writer_ = participant_->CreateWriter(server_publisher_, topics_.reply,
                                                 transport::WriterProfile(transport::Role::kReply));
    }
    state_writer_ = participant_->CreateWriter(server_publisher_, topics_.state,
                                               transport::WriterProfile(transport::Role::kState));
    info_writer_ = participant_->CreateWriter(server_publisher_, topics_.session_info,
                                              transport::WriterProfile(transport::Role::kInfo));
    events_writer_ = participant_->CreateWriter(server_publisher_, topics_.events,
                                                transport::WriterProfile(transport::Role::kEvents));
    dds::Subscriber* subscriber = participant_->CreateSubscriber({partition});
    command_reader_ = participant_->CreateReader(
        subscriber, topics_.command, transport::ReaderProfile(transport::Role::kCommand));

    idl::ServerInfo info;
    info.server_id(server_id_);
    info.seq(1);
    info.wall_time_ns(WallNowNs());
    info.version("fake-0.1");
    info.start_wall_time_ns(WallNowNs());
    info.max_sessions(16);
    info.max_stream_rate_hz(1000);
    info.max_time_scale(100);
    info.max_mission_yaml_bytes(1 << 20);
    info.key_expr_prefix(partition);
    server_info_ = info;
  }

  ~FakeServer() {
    stop_.set_trigger_value(true);
    if (thread_.joinable()) thread_.join();
    stop_asserting_ = true;
    if (assert_thread_.joinable()) assert_thread_.join();
    dds::ConditionSeq conditions;
    waitset_.get_conditions(conditions);
    for (dds::Condition* c : conditions) waitset_.detach_condition(*c);
  }

  void AddSession(const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    Session s;
    s.id = id;
    s.state_writer = state_writer_;
    s.info_writer = info_writer_;
    s.events_writer = events_writer_;

    s.info.server_id(server_id_);
    s.info.session_id(id);
    s.info.seq(1);
    s.info.wall_time_ns(WallNowNs());
    s.info.mission_name("ard");
    s.sm2 = sessions_.size() % 2 == 1;  // s1 SM1, s2 SM2, ...
    s.info.model(s.sm2 ? "SM2" : "SM1");
    s.info.clock_mode(sessions_.size() % 2 == 0 ? idl::REAL_TIME : idl::LOCKSTEP);
    s.info.time_scale(1.0);
    s.info.status(sessions_.size() % 2 == 0 ? idl::RUNNING : idl::PAUSED);
    s.info.stream_rate_hz(50);
    s.info.created_wall_time_ns(WallNowNs());
    s.info.key_expr_prefix("parasim/" + server_id_ + "/" + id);
    s.info_writer->write(&s.info);

    for (int i = 0; i < 3; ++i) WriteState(s);

    idl::Event event;
    event.server_id(server_id_);
    event.session_id(id);
    event.seq(1);
    event.sim_time_s(0.5);
    event.wall_time_ns(WallNowNs());
    event.name("mortar_fire");
    event.kind(idl::TIMELINE_EVENT);
    event.altitude_m(13990.0);
    event.message("drogue mortar fired");
    s.events_writer->write(&event);

    sessions_[id] = std::move(s);
    server_info_.session_count(static_cast<std::uint32_t>(sessions_.size()));
    server_info_.seq(server_info_.seq() + 1);
    server_info_writer_->write(&server_info_);
  }

  void RemoveSession(const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = sessions_.find(id);
    if (it == sessions_.end()) return;
    it->second.info_writer->dispose(&it->second.info, dds::HANDLE_NIL);
    it->second.state_writer->unregister_instance(&it->second.state, dds::HANDLE_NIL);
    idl::Event key;
    key.server_id(server_id_);
    key.session_id(id);
    it->second.events_writer->unregister_instance(&key, dds::HANDLE_NIL);
    sessions_.erase(it);
  }

  // Returns the new seq, 0 if no such session.
  unsigned long long PublishState(const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = sessions_.find(id);
    if (it == sessions_.end()) return 0;
    WriteState(it->second);
    return it->second.state.seq();
  }

  void Start() {
    server_info_writer_->write(&server_info_);
    dds::StatusCondition& condition = command_reader_->get_statuscondition();
    condition.set_enabled_statuses(dds::StatusMask::data_available());
    waitset_.attach_condition(condition);
    waitset_.attach_condition(stop_);
    thread_ = std::thread([this] { Serve(); });
    if (manual_liveliness_) {
      assert_thread_ = std::thread([this] {
        while (!stop_asserting_) {
          server_info_writer_->assert_liveliness();
          std::this_thread::sleep_for(std::chrono::milliseconds(500));
        }
      });
    }
  }

 private:
  void WriteState(Session& s) {
    const unsigned long long seq = s.state.seq() + 1;
    s.state.server_id(server_id_);
    s.state.session_id(s.id);
    s.state.seq(seq);
    s.state.sim_time_s(0.1 * static_cast<double>(seq));
    s.state.wall_time_ns(WallNowNs());
    s.state.altitude_m(14000.0 - 50.0 * static_cast<double>(seq));
    s.state.airspeed_m_s(170.0 + static_cast<double>(seq));
    s.state.load_factor_g(1.5);
    s.state.e0(1.0);
    s.state.parachutes().clear();
    idl::ParachuteState drogue;
    drogue.name("drogue");
    drogue.stage(0);
    drogue.status(idl::OPEN);
    drogue.drag_area_m2(12.5);
    if (s.sm2) {
      drogue.canopy_alpha_deg(8.5);
      drogue.canopy_roll_deg(-3.25);
      drogue.canopy_pitch_deg(-71.375);
      drogue.canopy_yaw_deg(12.75);
      drogue.bridle_force_N(4321.5);
    }
    s.state.parachutes().push_back(drogue);
    s.state_writer->write(&s.state);
  }

  void Serve() {
    dds::ConditionSeq active;
    while (true) {
      waitset_.wait(active, eprosima::fastrtps::c_TimeInfinite);
      if (stop_.get_trigger_value()) return;
      idl::Command command;
      dds::SampleInfo info;
      while (command_reader_->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;  // a client unregistered an answered request
        Answer(command);
      }
    }
  }

  void Answer(const idl::Command& command) {
    static const char* const kNames[] = {"CREATE",    "START",  "PAUSE",   "RESUME",  "STEP",
                                         "RUN_UNTIL", "DEPLOY", "DISREEF", "RELEASE", "CUT_BRIDLE",
                                         "SET",       "RESET",  "DELETE",  "LIST",    "GET"};
    const std::string kind = command.kind() <= idl::GET ? kNames[command.kind()] : "UNKNOWN";
    Print("COMMAND " + kind + " " + command.request_id().to_string());
    const std::string session = command.session_id().to_string();
    if (session == "no-reply" || reply_writer_ == nullptr) return;

    idl::Reply reply;
    reply.request_id(command.request_id());
    reply.client_id(command.client_id());
    reply.server_id(server_id_);
    reply.session_id(session);
    reply.code(idl::OK);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      switch (command.kind()) {
        case idl::LIST:
          for (const auto& [id, s] : sessions_) reply.sessions().push_back(s.info);
          break;
        case idl::GET: {
          auto it = sessions_.find(session);
          if (it == sessions_.end()) {
            reply.code(idl::NOT_FOUND);
            reply.message("no session '" + session + "' on server '" + server_id_ +
                          "'; LIST shows the sessions");
          } else {
            reply.sessions().push_back(it->second.info);
            reply.result_state().push_back(it->second.state);
          }
          break;
        }
        case idl::CREATE: {
          const std::string id =
              session.empty() ? "s" + std::to_string(sessions_.size() + 1) : session;
          if (sessions_.count(id) != 0) {
            reply.code(idl::ALREADY_EXISTS);
            reply.message("session '" + id + "' exists; choose another id or DELETE it first");
            break;
          }
          idl::SessionInfo info;
          info.server_id(server_id_);
          info.session_id(id);
          info.seq(1);
          info.mission_name(command.mission_name());
          info.model(command.model().size() == 0 ? "SM1" : command.model().to_string());
          info.clock_mode(command.clock_mode());
          info.time_scale(command.time_scale() == 0 ? 1.0 : command.time_scale());
          info.status(idl::CREATED);
          info.key_expr_prefix("parasim/" + server_id_ + "/" + id);
          reply.session_id(id);
          reply.sessions().push_back(info);
          break;
        }
        default:
          reply.code(idl::FAILED_PRECONDITION);
          reply.message("the fake server answers only LIST, GET and CREATE, not " + kind);
          break;
      }
    }
    // Replies are volatile: a reply written before the writer matched the client's reader is lost.
    // The client waits for its own side of the match; wait here for ours (up to 1 s).
    for (int waited_ms = 0; waited_ms < 1000; ++waited_ms) {
      dds::PublicationMatchedStatus matched;
      reply_writer_->get_publication_matched_status(matched);
      if (matched.current_count > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    reply.wall_time_ns(WallNowNs());
    reply_writer_->write(&reply);
  }

  std::string server_id_;
  bool manual_liveliness_;
  std::atomic<bool> stop_asserting_{false};
  std::thread assert_thread_;
  std::unique_ptr<transport::Participant> participant_;
  transport::ParasimTopics topics_;
  dds::Publisher* server_publisher_ = nullptr;
  dds::DataWriter* state_writer_ = nullptr;
  dds::DataWriter* info_writer_ = nullptr;
  dds::DataWriter* events_writer_ = nullptr;
  dds::DataWriter* server_info_writer_ = nullptr;
  dds::DataWriter* reply_writer_ = nullptr;
  dds::DataReader* command_reader_ = nullptr;
  idl::ServerInfo server_info_;

  std::mutex mutex_;
  std::map<std::string, Session> sessions_;

  dds::WaitSet waitset_;
  dds::GuardCondition stop_;
  std::thread thread_;
};

// Reads stdin lines until end of file or `timeout_ms`; `handle` gets each line.
template <typename Handler>
void ReadCommands(int timeout_ms, const Handler& handle) {
  std::string buffer;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd fd{STDIN_FILENO, POLLIN, 0};
    if (poll(&fd, 1, 200) <= 0) continue;
    char chunk[256];
    const ssize_t n = read(STDIN_FILENO, chunk, sizeof chunk);
    if (n <= 0) return;  // end of file: the test is done with us
    buffer.append(chunk, static_cast<std::size_t>(n));
    for (std::size_t nl; (nl = buffer.find('\n')) != std::string::npos;) {
      handle(buffer.substr(0, nl));
      buffer.erase(0, nl + 1);
    }
  }
}

int Run(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: %s DOMAIN SERVER_ID [--manual-liveliness] [--no-reply-writer] "
                 "SESSION...\n",
                 argv[0]);
    return 2;
  }
  transport::RouteFastDdsLog(transport::StderrDdsLogSink(), transport::DdsLogLevel::kWarning);
  const int domain = std::atoi(argv[1]);
  const std::string server_id = argv[2];
  bool manual_liveliness = false;
  bool reply_writer = true;
  std::vector<std::string> sessions;
  for (int i = 3; i < argc; ++i) {
    if (std::string(argv[i]) == "--manual-liveliness") {
      manual_liveliness = true;
    } else if (std::string(argv[i]) == "--no-reply-writer") {
      reply_writer = false;
    } else {
      sessions.push_back(argv[i]);
    }
  }
  FakeServer server(domain, server_id, manual_liveliness, reply_writer);
  for (const std::string& s : sessions) server.AddSession(s);
  server.Start();
  Print("READY");

  ReadCommands(120000, [&](const std::string& line) {
    std::istringstream in(line);
    std::string verb;
    std::string session;
    in >> verb >> session;
    if (verb == "state") {
      Print("STATE " + session + " " + std::to_string(server.PublishState(session)));
    } else if (verb == "add") {
      server.AddSession(session);
      Print("ADDED " + session);
    } else if (verb == "remove") {
      server.RemoveSession(session);
      Print("REMOVED " + session);
    } else {
      Print("UNKNOWN " + line);
    }
  });
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const int rc = Run(argc, argv);
    transport::FlushFastDdsLog();
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parasim_fake_server: %s\n", e.what());
    return 1;
  }
}
