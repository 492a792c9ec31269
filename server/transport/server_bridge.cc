#include "transport/server_bridge.h"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "common/key_expr.h"
#include "transport/conversion.h"
#include "transport/participant.h"
#include "transport/qos.h"
#include "transport/topics.h"

namespace parasim::transport {

namespace {

int64_t WallNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Resident set of this process (Linux: /proc/self/statm counts pages).
uint64_t ResidentBytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  unsigned long long size = 0, resident = 0;
  const int n = std::fscanf(f, "%llu %llu", &size, &resident);
  std::fclose(f);
  return n == 2 ? resident * static_cast<uint64_t>(sysconf(_SC_PAGESIZE)) : 0;
}

std::string ServerPartition(const std::string& server_id) {
  return std::string(kKeyRoot) + "/" + server_id;
}

}  // namespace

struct ServerBridge::Impl {
  ServerBridgeOptions options;
  std::unique_ptr<Participant> participant;
  ParasimTopics topics;
  dds::DataWriter* server_info_writer = nullptr;
  dds::DataWriter* health_writer = nullptr;
  uint64_t health_seq = 0;
  dds::DataWriter* reply_writer = nullptr;
  dds::DataReader* command_reader = nullptr;
  int64_t start_wall_ns = 0;
  uint64_t server_info_seq = 0;
  session::SessionManager* manager = nullptr;

  // The sessions' streams, in the server's partition parasim/<server>: a session is an instance
  // (key server_id, session_id), not a partition. One State and one SessionInfo writer carry
  // every session, so that a reader matches two writers per server instead of two per session
  // (docs/transport.md, "One writer per server"). Events keep their last 32 per session, and
  // Fast DDS 2.9 loops for ever in StatefulWriter::check_acked_status when an acknowledged
  // unregistration removes an instance that still holds several samples (the events of a
  // deleted session): each session has an events writer of its own, in the same partition,
  // destroyed after the grace below. Events are rare, so the readers' cost of matching a writer
  // per session does not grow with the stream's rate.
  dds::Publisher* publisher = nullptr;
  dds::DataWriter* state_writer = nullptr;
  dds::DataWriter* info_writer = nullptr;
  // Campaign sessions' progress (idl::CampaignProgress), one instance per campaign session.
  dds::DataWriter* progress_writer = nullptr;

  struct SessionStreams {
    dds::DataWriter* events = nullptr;
    // Reused for every write of the session (see FillIdlState): a session's samples are
    // produced one at a time, under the session's lock.
    std::shared_ptr<idl::State> state_sample = std::make_shared<idl::State>();
    // Sensors (docs/hil.md): a writer per session that has sensors, made at its first sample.
    // Not one writer for all sessions: with keep-last 1 per instance, an idle session's last
    // samples hold the writer's oldest sequence number while the live ones climb, and every
    // heartbeat then makes a reliable reader process a GAP over the whole range between, one
    // sequence number at a time on its receive thread (Fast DDS 2.9.1: a gettid system call
    // each): a flight computer's replies waited behind it for seconds, its steps stalled.
    dds::DataWriter* sensors = nullptr;
    bool campaign = false;  // has a progress instance
  };
  std::mutex writers_mutex;
  std::map<std::string, SessionStreams> sessions;
  // Deleted sessions whose catalog instance is disposed but still registered: it is unregistered
  // once `due` has passed, so that the dispose reaches every reader first (a reader whose
  // instance loses its writer before it saw the dispose would report "no writer", not
  // "deleted"), and the session's events writer is destroyed. Unregistered, the writer forgets
  // the instance once every reader acknowledged it. Under writers_mutex.
  struct Retired {
    std::string session_id;
    std::chrono::steady_clock::time_point due;
    dds::DataWriter* events = nullptr;
    bool unregister_info = true;  // false once the id is a live session again
    bool unregister_progress = false;
  };
  std::deque<Retired> retired;
  // Under create/delete churn the grace would keep hundreds of events writers alive at once;
  // beyond this many the oldest go early (their dispose long sent).
  static constexpr size_t kMaxRetired = 16;

  SessionStreams& StreamsFor(const std::string& session_id) {
    std::lock_guard<std::mutex> lock(writers_mutex);
    return StreamsForLocked(session_id);
  }
  // The session's sensor writer, created with its first use.
  dds::DataWriter* SensorsWriterFor(const std::string& session_id) {
    std::lock_guard<std::mutex> lock(writers_mutex);
    SessionStreams& streams = StreamsForLocked(session_id);
    if (streams.sensors == nullptr) {
      streams.sensors =
          participant->CreateWriter(publisher, topics.sensors, WriterProfile(Role::kSensors));
    }
    return streams.sensors;
  }
  // Before Serve.
  void CreateStreamWriters() {
    state_writer = participant->CreateWriter(publisher, topics.state, WriterProfile(Role::kState));
    info_writer =
        participant->CreateWriter(publisher, topics.session_info, WriterProfile(Role::kInfo));
    progress_writer =
        participant->CreateWriter(publisher, topics.campaign_progress, WriterProfile(Role::kInfo));
    frame_writer =
        participant->CreateWriter(publisher, topics.state_frame, WriterProfile(Role::kStateFrame));
    frame_listener.wanted = &frames_wanted;
    frame_writer->set_listener(&frame_listener, dds::StatusMask::publication_matched());
    frame.server_id(options.server_id);
  }

  // State frames (idl::StateFrame, docs/transport.md "State frames"): the states the scheduler's
  // threads publish are also gathered into one frame, written once it is kFrameLinger old (at
  // the next OnState or OnIdle after that), when it holds kMaxFrameStates, or when a thread goes
  // idle for longer than the frame may still wait (OnIdle). The server spreads real-time
  // sessions' phases over their period, so its threads idle between sessions every few tens of
  // microseconds: without the linger a frame would hold one or two states. The linger bounds
  // the latency frames add. Only while some reader is matched (frame_listener).
  static constexpr size_t kMaxFrameStates = 256;  // the IDL's bound
  static constexpr std::chrono::milliseconds kFrameLinger{2};
  dds::DataWriter* frame_writer = nullptr;
  std::atomic<bool> frames_wanted{false};
  struct FrameMatchListener : dds::DataWriterListener {
    std::atomic<bool>* wanted = nullptr;
    void on_publication_matched(dds::DataWriter* /*writer*/,
                                const dds::PublicationMatchedStatus& status) override {
      *wanted = status.current_count > 0;
    }
  } frame_listener;
  std::mutex frame_mutex;
  idl::StateFrame frame;    // under frame_mutex; its states() reused (their storage kept)
  size_t frame_states = 0;  // pending in frame.states()[0, frame_states)
  std::chrono::steady_clock::time_point frame_started;
  uint64_t frames_written = 0;

  void AddToFrame(const idl::State& state) {
    std::lock_guard<std::mutex> lock(frame_mutex);
    const auto now = std::chrono::steady_clock::now();
    if (frame_states == 0) frame_started = now;
    std::vector<idl::State>& states = frame.states();
    if (states.size() <= frame_states) {
      states.push_back(state);
    } else {
      states[frame_states] = state;  // copies into the element's own storage
    }
    ++frame_states;
    if (frame_states >= kMaxFrameStates || now - frame_started >= kFrameLinger) FlushFrameLocked();
  }
  void FlushFrameLocked() {
    if (frame_states == 0) return;
    frame.states().resize(frame_states);
    frame.seq(++frames_written);
    frame.wall_time_ns(WallNowNs());
    frame_writer->write(&frame);
    frame_states = 0;
  }
  void FlushFrame(int64_t wait_ns) {
    std::lock_guard<std::mutex> lock(frame_mutex);
    if (frame_states == 0) return;
    const auto deadline = frame_started + kFrameLinger;
    if (wait_ns >= 0 &&
        std::chrono::steady_clock::now() + std::chrono::nanoseconds(wait_ns) < deadline) {
      return;  // this thread is back before the frame has to go
    }
    FlushFrameLocked();
  }
  SessionStreams& StreamsForLocked(const std::string& session_id) {
    auto it = sessions.find(session_id);
    if (it != sessions.end()) return it->second;
    // A deleted id created again: its catalog instance is live again, keep it registered.
    for (Retired& r : retired) {
      if (r.session_id == session_id) r.unregister_info = r.unregister_progress = false;
    }
    // With the session's first sample of any stream, as a client's Get expects one events
    // writer per live session.
    SessionStreams& streams = sessions[session_id];
    streams.events =
        participant->CreateWriter(publisher, topics.events, WriterProfile(Role::kEvents));
    return streams;
  }
  dds::DataWriter* EventsWriterFor(const std::string& session_id) {
    std::lock_guard<std::mutex> lock(writers_mutex);
    return StreamsForLocked(session_id).events;
  }

  // Under writers_mutex.
  void RetireFront() {
    Retired& r = retired.front();
    if (r.unregister_info) {
      idl::SessionInfo key;
      key.server_id(options.server_id);
      key.session_id(r.session_id);
      info_writer->unregister_instance(&key, eprosima::fastrtps::rtps::c_InstanceHandle_Unknown);
    }
    if (r.unregister_progress) {
      idl::CampaignProgress key;
      key.server_id(options.server_id);
      key.session_id(r.session_id);
      progress_writer->unregister_instance(&key,
                                           eprosima::fastrtps::rtps::c_InstanceHandle_Unknown);
    }
    if (r.events != nullptr) participant->DestroyWriter(r.events);
    retired.pop_front();
  }
  void UnregisterRetired(bool all) {
    std::lock_guard<std::mutex> lock(writers_mutex);
    const auto now = std::chrono::steady_clock::now();
    while (!retired.empty() && (all || retired.front().due <= now)) RetireFront();
  }
  size_t session_instances() {
    std::lock_guard<std::mutex> lock(writers_mutex);
    return sessions.size() + retired.size();
  }

  std::mutex reply_mutex;
  std::atomic<long> replies_failed{0};
  // Asserts the ServerInfo writer's MANUAL_BY_TOPIC liveliness every 0.5 s, on a thread of its
  // own so that a long command (a RUN_UNTIL to the ground) never lets the lease run out.
  std::thread liveliness_thread;
  std::mutex liveliness_mutex;
  std::condition_variable liveliness_cv;

  void LivelinessLoop() {
    std::unique_lock<std::mutex> lock(liveliness_mutex);
    int beat = 0;
    auto next_beat = std::chrono::steady_clock::now();
    while (!stopping) {
      held_replies_ready = false;
      lock.unlock();
      WriteHeldReplies(/*all=*/false);
      if (std::chrono::steady_clock::now() >= next_beat) {
        next_beat += std::chrono::milliseconds(500);
        server_info_writer->assert_liveliness();
        UnregisterRetired(/*all=*/false);
        if (beat++ % 2 == 0) {
          PublishHealth();  // every second
          // Bursts of commands and replies leave freed memory in the allocator's per-thread
          // arenas (Fast DDS receives and the workers reply on different threads); give it back.
          malloc_trim(0);
        }
      }
      liveliness_passes.fetch_add(1, std::memory_order_relaxed);
      lock.lock();
      liveliness_cv.wait_until(lock, next_beat,
                               [this] { return stopping.load() || held_replies_ready; });
    }
  }
  std::atomic<bool> stopping{false};
  std::atomic<long> commands_served{0};
  std::atomic<uint64_t> liveliness_passes{0};

  // The discovery probe (ServerBridge::discovery_probes_passed).
  void DiscoveryProbeLoop() {
    const auto period =
        std::chrono::milliseconds(static_cast<int64_t>(options.discovery_probe_period_s * 1000.0));
    std::unique_lock<std::mutex> lock(liveliness_mutex);
    while (!stopping) {
      lock.unlock();
      const auto start = std::chrono::steady_clock::now();
      if (ProbeDiscovery(start + period)) {
        discovery_probes_passed.fetch_add(1, std::memory_order_relaxed);
      } else if (!stopping) {
        std::fprintf(stderr,
                     "parasim-server: discovery probe: a new participant was not discovered "
                     "within %.0f s\n",
                     options.discovery_probe_period_s);
      }
      lock.lock();
      liveliness_cv.wait_until(lock, start + period, [this] { return stopping.load(); });
    }
  }
  // One probe: a participant like the server's own; true once the server's participant has
  // discovered it (before `until`, and before Stop).
  bool ProbeDiscovery(std::chrono::steady_clock::time_point until) {
    ParticipantOptions probe_options = participant_options;
    probe_options.name = kProbeNamePrefix + options.server_id;
    probe_options.security_log = {};
    try {
      Participant probe(probe_options);
      const GuidPrefix prefix = probe.guid_prefix();
      while (!stopping && std::chrono::steady_clock::now() < until) {
        if (participant->WaitForDiscoveryOf(prefix, std::chrono::milliseconds(100))) return true;
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "parasim-server: discovery probe: %s\n", e.what());
    }
    return false;
  }
  ParticipantOptions participant_options;
  std::thread probe_thread;
  std::atomic<uint64_t> discovery_probes_passed{0};

  // Replies wait for their asker's reply reader. Discovery matches the two ends of a pair of
  // endpoints each on its own side: a client that has matched the server's reply writer (and so
  // sends its command) may not yet be matched by that writer, and a volatile reply written then
  // reaches no one (with DDS Security, on a loaded machine, seconds pass between the two sides).
  // A reply whose asking participant has no reply reader matched is held until one matches
  // (the liveliness thread writes it: a listener must not write) or kReplyHold has passed, when
  // it is written anyway and logged. Later replies to that participant queue behind it, so its
  // replies keep their order.
  static constexpr std::chrono::seconds kReplyHold{10};
  struct HeldReply {
    GuidPrefix asker;
    idl::Reply reply;
    std::chrono::steady_clock::time_point until;
  };
  std::map<GuidPrefix, int> reply_readers;  // matched reply readers per participant; reply_mutex
  std::deque<HeldReply> held_replies;       // under reply_mutex
  bool held_replies_ready = false;          // under liveliness_mutex: a held reply's reader came
  struct ReplyMatchListener : dds::DataWriterListener {
    Impl* impl = nullptr;
    void on_publication_matched(dds::DataWriter* /*writer*/,
                                const dds::PublicationMatchedStatus& status) override {
      impl->ReplyReaderMatched(status.last_subscription_handle, status.current_count_change);
    }
  } reply_listener;

  static GuidPrefix PrefixOf(const eprosima::fastrtps::rtps::InstanceHandle_t& handle) {
    const eprosima::fastrtps::rtps::GUID_t guid = eprosima::fastrtps::rtps::iHandle2GUID(handle);
    GuidPrefix prefix;
    std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), prefix.begin());
    return prefix;
  }

  void ReplyReaderMatched(const eprosima::fastrtps::rtps::InstanceHandle_t& reader, int change) {
    const GuidPrefix prefix = PrefixOf(reader);
    bool wake = false;
    {
      std::lock_guard<std::mutex> lock(reply_mutex);
      int& count = reply_readers[prefix];
      count += change;
      if (count <= 0) {
        reply_readers.erase(prefix);
      } else {
        wake = std::any_of(held_replies.begin(), held_replies.end(),
                           [&](const HeldReply& h) { return h.asker == prefix; });
      }
    }
    if (!wake) return;
    {
      std::lock_guard<std::mutex> lock(liveliness_mutex);
      held_replies_ready = true;
    }
    liveliness_cv.notify_all();
  }

  // Called from the transport thread (refusals) and from the scheduler's workers (results).
  // asker: the asking participant (the command writer's GUID prefix); nullptr writes at once.
  void WriteReply(idl::Reply& reply, const GuidPrefix* asker) {
    std::lock_guard<std::mutex> lock(reply_mutex);
    if (asker != nullptr && (reply_readers.count(*asker) == 0 ||
                             std::any_of(held_replies.begin(), held_replies.end(),
                                         [&](const HeldReply& h) { return h.asker == *asker; }))) {
      held_replies.push_back({*asker, reply, std::chrono::steady_clock::now() + kReplyHold});
      return;
    }
    WriteReplyLocked(reply);
  }
  void WriteReplyLocked(idl::Reply& reply) {
    if (!reply_writer->write(&reply)) {
      ++replies_failed;
      // A client waits for every reply: one that could not be written is worth a line.
      std::fprintf(stderr, "parasim-server: the reply to %s could not be written\n",
                   reply.request_id().c_str());
    }
  }
  // The held replies whose asker's reader has matched, and those held too long (all: every one).
  void WriteHeldReplies(bool all) {
    std::lock_guard<std::mutex> lock(reply_mutex);
    if (held_replies.empty()) return;
    const auto now = std::chrono::steady_clock::now();
    std::deque<HeldReply> still;
    std::set<GuidPrefix> waiting;  // askers with a reply still held: their later ones wait too
    for (HeldReply& h : held_replies) {
      const bool matched = reply_readers.count(h.asker) > 0;
      if (waiting.count(h.asker) == 0 && (all || matched || now >= h.until)) {
        if (!matched) {
          std::fprintf(stderr,
                       "parasim-server: no reply reader of the participant that sent %s matched "
                       "within %lld s; the reply is written anyway\n",
                       h.reply.request_id().c_str(), static_cast<long long>(kReplyHold.count()));
        }
        WriteReplyLocked(h.reply);
      } else {
        waiting.insert(h.asker);
        still.push_back(std::move(h));
      }
    }
    held_replies.swap(still);
  }

  // Validates and queues: the command runs on its session's worker, and the reply is written
  // when it completes, so that no command holds this thread.
  void Handle(const idl::Command& command, const dds::SampleInfo& info) {
    // First: a command addressed to another server (one whose writer reaches several servers'
    // partitions) is that server's to answer, even when it is malformed; every server on the
    // domain answering it with an error would bury the one reply that counts.
    if (command.server_id().to_string() != options.server_id) return;
    const GuidPrefix asker = PrefixOf(info.publication_handle);
    auto reply = std::make_shared<idl::Reply>();
    reply->request_id(command.request_id());
    reply->client_id(command.client_id());
    reply->server_id(options.server_id);
    reply->session_id(command.session_id());
    StatusOr<session::CommandRequest> request = FromIdlCommand(command);
    if (!request.ok()) {
      reply->code(ToIdlCode(request.status().code()));
      reply->message(request.status().message());
      reply->wall_time_ns(WallNowNs());
      WriteReply(*reply, &asker);
      ++commands_served;
      return;
    }
    session::CommandRequest queued = *request;
    queued.client_id = command.client_id().to_string();
    if (const PeerRegistry* peers = participant->peers()) {
      if (Status s = Authorize(*peers, info, &queued); !s.ok()) {
        reply->code(ToIdlCode(s.code()));
        reply->message(s.message());
        reply->wall_time_ns(WallNowNs());
        WriteReply(*reply, &asker);
        ++commands_served;
        return;
      }
    }
    const session::CommandKind kind = queued.kind;
    manager->Submit(queued, [this, reply, kind, asker](session::CommandResult result) {
      FillIdlReply(options.server_id, result, WallNowNs(), reply.get());
      if ((kind == session::CommandKind::kCreate || kind == session::CommandKind::kDelete) &&
          result.status.ok()) {
        PublishServerInfo();
      }
      reply->wall_time_ns(WallNowNs());
      WriteReply(*reply, &asker);
      ++commands_served;
    });
  }

  // With DDS Security: the sender's identity and what its role may do (docs/security.md, Roles).
  // A writer's GUID prefix is its participant's, whose subject bits DDS Security authenticated.
  static Status Authorize(const PeerRegistry& peers, const dds::SampleInfo& info,
                          session::CommandRequest* request) {
    const PeerIdentity peer = peers.Find(PrefixOf(info.publication_handle));
    request->principal = peer.subject_key;
    if (peer.role == "monitor") {
      return Status(StatusCode::kPermissionDenied,
                    "the monitor role may not command (its certificate subject '" + peer.subject +
                        "'); use an operator or hil identity");
    }
    // hil, and an identity whose subject the server could not verify: its own sessions only.
    request->own_sessions_only = peer.role == "hil" || !peer.verified;
    return OkStatus();
  }

  void PublishHealth() {
    if (!manager) return;
    const session::ManagerHealth h = manager->Health();
    idl::ServerHealth out;
    out.server_id(options.server_id);
    out.seq(++health_seq);
    out.wall_time_ns(WallNowNs());
    out.session_count(static_cast<uint32_t>(h.sessions));
    out.queued_commands(static_cast<uint32_t>(h.queued_commands));
    out.deepest_queue(static_cast<uint32_t>(h.deepest_queue));
    out.commands_done(h.commands_done);
    out.commands_refused(h.commands_refused);
    out.lateness_p50_ms(h.lateness_p50_s * 1e3);
    out.lateness_p99_ms(h.lateness_p99_s * 1e3);
    out.lateness_max_ms(h.lateness_max_s * 1e3);
    out.resident_bytes(ResidentBytes());
    out.session_publishers(static_cast<uint32_t>(session_instances()));
    health_writer->write(&out);
  }

  std::mutex server_info_mutex;
  void PublishServerInfo() {
    std::lock_guard<std::mutex> lock(server_info_mutex);
    idl::ServerInfo info;
    info.server_id(options.server_id);
    info.seq(++server_info_seq);
    info.wall_time_ns(WallNowNs());
    info.version(options.version);
    info.start_wall_time_ns(start_wall_ns);
    if (manager) {
      info.session_count(static_cast<uint32_t>(manager->session_count()));
      info.max_sessions(static_cast<uint32_t>(manager->options().max_sessions));
      info.max_stream_rate_hz(manager->options().limits.max_stream_rate_hz);
      info.max_time_scale(manager->options().limits.max_time_scale);
      info.max_mission_yaml_bytes(static_cast<uint32_t>(manager->options().max_mission_yaml_bytes));
    }
    info.key_expr_prefix(ServerPartition(options.server_id));
    server_info_writer->write(&info);
  }

  // Commands are taken on Fast DDS' receive thread, in the reader's listener: checking and
  // queueing a command is short, and the hop to a thread of our own would add a wake-up to
  // every round trip (a lockstep STEP's included). The work runs on the scheduler's workers.
  struct CommandListener : dds::DataReaderListener {
    Impl* impl = nullptr;
    void on_data_available(dds::DataReader* /*reader*/) override { impl->TakeCommands(); }
  };
  CommandListener command_listener;
  // One thread at a time drains the command reader, so that commands are submitted in the
  // order they arrived: the listener's and Serve's first drain. take_mutex guards `draining`
  // and `drain_again` only and is never held across a Fast DDS call: Fast DDS 2.9 calls the
  // listener with the reader's mutex held and take locks that mutex, so holding ours across
  // take would order the two mutexes one way on Serve's thread and the other way on the
  // receive thread (a deadlock if a command arrives during Serve's first drain). A drain that
  // finds another under way asks it for one more pass and returns; Stop waits for the drain
  // under way to end (drain_done), so that no callback takes a command once Stop returns.
  std::mutex take_mutex;
  std::condition_variable drain_done;
  bool draining = false;
  bool drain_again = false;

  void TakeCommands() {
    {
      std::lock_guard<std::mutex> lock(take_mutex);
      if (draining) {
        drain_again = true;
        return;
      }
      draining = true;
    }
    while (true) {
      DrainCommands();
      std::lock_guard<std::mutex> lock(take_mutex);
      if (!drain_again || stopping) {
        draining = false;
        drain_done.notify_all();
        return;
      }
      drain_again = false;
    }
  }

  void DrainCommands() {
    idl::Command command;
    dds::SampleInfo info;
    while (!stopping &&
           command_reader->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
      // A sample that did not deserialize arrives empty (transport/type_support.h): no server
      // id addresses it, and no reply can name its request.
      if (!info.valid_data || command.server_id().size() == 0) continue;
      // One bad command never stops the server: every failure becomes an error reply.
      try {
        Handle(command, info);
      } catch (const std::exception& e) {
        idl::Reply reply;
        reply.request_id(command.request_id());
        reply.client_id(command.client_id());
        reply.server_id(options.server_id);
        reply.code(idl::INTERNAL);
        reply.message(std::string("internal error: ") + e.what());
        const GuidPrefix asker = PrefixOf(info.publication_handle);
        WriteReply(reply, &asker);
      }
    }
  }
};

ServerBridge::ServerBridge(const ServerBridgeOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  if (Status s = ValidateChunk(options.server_id, "server id"); !s.ok()) {
    throw std::invalid_argument(s.message());
  }
  m.start_wall_ns = WallNowNs();
  if (options.discovery_probe_period_s > 0) Participant::TurnOffIntraprocessDelivery();
  ParticipantOptions p;
  p.domain_id = options.domain_id;
  p.profile = options.loopback_only ? kLoopbackParticipantProfile : kParticipantProfile;
  p.qos_file = options.qos_file;
  p.name = "parasim-server " + options.server_id;
  p.security = options.security;
  p.security_log = options.security_log;
  m.participant = std::make_unique<Participant>(p);
  m.participant_options = p;
  m.topics = AddParasimTopics(*m.participant);
  const std::string partition = ServerPartition(options.server_id);
  dds::Publisher* publisher = m.participant->CreatePublisher({partition});
  // The ServerInfo writer offers MANUAL_BY_TOPIC liveliness and a thread of its own asserts it
  // every 0.5 s (lease 2 s): Fast DDS 2.9 renews every AUTOMATIC writer a reader knows whenever
  // any participant's liveliness message arrives, so with AUTOMATIC a killed server would go
  // unnoticed while another server runs (until its 20 s participant lease expires). Readers that
  // request AUTOMATIC are compatible with it.
  m.server_info_writer = m.participant->CreateWriter(
      publisher, m.topics.server_info, WriterProfile(Role::kInfo),
      [](dds::DataWriterQos& qos) { qos.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS; });
  // Replies are filtered by the readers only (each client's reads its own client id), not per
  // reader here: Fast DDS 2.9's writer-side filtering announced the replies it filtered out as
  // GAPs, and sent the same GAPs again and again; each costs a client's receive thread a system
  // call per sequence number, and three flight computers on one server crawled to a stop
  // (docs/hil.md, "Several flight computers on one server"). Every client receives every reply.
  m.reply_listener.impl = &m;
  m.reply_writer = m.participant->CreateWriter(
      publisher, m.topics.reply, WriterProfile(Role::kReply),
      [](dds::DataWriterQos& qos) {
        qos.writer_resource_limits().reader_filters_allocation =
            eprosima::fastrtps::ResourceLimitedContainerConfig(0, 0, 0);
      },
      &m.reply_listener);
  m.health_writer =
      m.participant->CreateWriter(publisher, m.topics.health, WriterProfile(Role::kInfo));
  m.publisher = publisher;
  m.CreateStreamWriters();
  dds::Subscriber* subscriber = m.participant->CreateSubscriber({partition});
  m.command_reader =
      m.participant->CreateReader(subscriber, m.topics.command, ReaderProfile(Role::kCommand));
}

ServerBridge::~ServerBridge() { Stop(); }

void ServerBridge::Serve(session::SessionManager* manager) {
  impl_->manager = manager;
  impl_->PublishServerInfo();
  impl_->command_listener.impl = impl_.get();
  impl_->command_reader->set_listener(&impl_->command_listener, dds::StatusMask::data_available());
  impl_->TakeCommands();  // those that arrived before the listener was set
  impl_->liveliness_thread = std::thread([this] { impl_->LivelinessLoop(); });
  if (impl_->options.discovery_probe_period_s > 0) {
    impl_->probe_thread = std::thread([this] { impl_->DiscoveryProbeLoop(); });
  }
}

void ServerBridge::Stop() {
  if (!impl_) return;
  {
    std::lock_guard<std::mutex> lock(impl_->liveliness_mutex);
    impl_->stopping = true;
  }
  impl_->liveliness_cv.notify_all();
  if (impl_->command_reader != nullptr) {
    impl_->command_reader->set_listener(nullptr, dds::StatusMask::none());
    std::unique_lock<std::mutex> lock(impl_->take_mutex);
    impl_->drain_done.wait(lock, [this] { return !impl_->draining; });
  }
  if (impl_->liveliness_thread.joinable()) impl_->liveliness_thread.join();
  if (impl_->probe_thread.joinable()) impl_->probe_thread.join();
  impl_->WriteHeldReplies(/*all=*/true);
  if (impl_->reply_writer != nullptr) impl_->reply_writer->set_listener(nullptr);
  if (impl_->frame_writer != nullptr) impl_->frame_writer->set_listener(nullptr);
}

void ServerBridge::PublishServerInfo() { impl_->PublishServerInfo(); }

long ServerBridge::commands_served() const { return impl_->commands_served; }

uint64_t ServerBridge::discovery_probes_passed() const {
  return impl_->discovery_probes_passed.load(std::memory_order_relaxed);
}

uint64_t ServerBridge::liveliness_passes() const {
  return impl_->liveliness_passes.load(std::memory_order_relaxed);
}

size_t ServerBridge::session_publishers() const { return impl_->session_instances(); }

void ServerBridge::OnState(const std::string& session_id, uint32_t run,
                           const std::vector<std::string>& parachutes, const sim::Sample& sample,
                           uint64_t seq, int64_t wall_time_ns) {
  Impl::SessionStreams& streams = impl_->StreamsFor(session_id);
  FillIdlState(impl_->options.server_id, session_id, run, parachutes, sample, seq, wall_time_ns,
               streams.state_sample.get());
  impl_->state_writer->write(streams.state_sample.get());
  if (impl_->frames_wanted) impl_->AddToFrame(*streams.state_sample);
}

void ServerBridge::OnIdle(int64_t wait_ns) { impl_->FlushFrame(wait_ns); }

void ServerBridge::OnSensor(const std::string& session_id, const session::SensorSample& sample,
                            int64_t wall_time_ns) {
  dds::DataWriter* writer = impl_->SensorsWriterFor(session_id);
  // The session's own writer, written and destroyed only from its work (one at a time).
  idl::SensorSample out =
      ToIdlSensorSample(impl_->options.server_id, session_id, sample, wall_time_ns);
  writer->write(&out);
}

void ServerBridge::OnEvent(const session::SessionInfoView& info, const session::SessionEvent& event,
                           int64_t wall_time_ns) {
  dds::DataWriter* writer = impl_->EventsWriterFor(info.session_id);
  idl::Event e = ToIdlEvent(impl_->options.server_id, info, event, wall_time_ns);
  writer->write(&e);
}

void ServerBridge::OnCampaignProgress(const session::CampaignProgressView& progress,
                                      int64_t wall_time_ns) {
  {
    std::lock_guard<std::mutex> lock(impl_->writers_mutex);
    impl_->StreamsForLocked(progress.session_id).campaign = true;
  }
  idl::CampaignProgress out =
      ToIdlCampaignProgress(impl_->options.server_id, progress, wall_time_ns);
  impl_->progress_writer->write(&out);
}

void ServerBridge::OnInfo(const session::SessionInfoView& info, int64_t wall_time_ns) {
  // A session with sensors has its sensor writer from its first catalog entry on (CREATE and
  // RESTORE alike), before its first sample: a reader can match it before the first STEP and miss
  // none of the samples (the writer keeps only the latest of each sensor for a late joiner).
  if (info.has_sensors) {
    impl_->SensorsWriterFor(info.session_id);
  } else {
    impl_->StreamsFor(info.session_id);
  }
  idl::SessionInfo i = ToIdlSessionInfo(impl_->options.server_id, info, wall_time_ns);
  impl_->info_writer->write(&i);
}

void ServerBridge::OnDeleted(const std::string& session_id, int64_t wall_time_ns) {
  std::lock_guard<std::mutex> lock(impl_->writers_mutex);
  const auto it = impl_->sessions.find(session_id);
  if (it == impl_->sessions.end()) return;  // never published anything
  dds::DataWriter* events = it->second.events;
  const bool campaign = it->second.campaign;
  // Its sensors' instances go with their writer (readers see them without a writer).
  if (it->second.sensors != nullptr) impl_->participant->DestroyWriter(it->second.sensors);
  impl_->sessions.erase(it);
  // The catalog entry is disposed now (readers see NOT_ALIVE_DISPOSED) and unregistered after the
  // grace; the state instance is unregistered now: with keep-last 1 the state writer then holds
  // no sample of the session for a late joiner, and once every reader has acknowledged an
  // unregistration Fast DDS removes the instance from the writer's history, so that
  // create/delete churn leaves nothing behind.
  idl::SessionInfo key;
  key.server_id(impl_->options.server_id);
  key.session_id(session_id);
  key.wall_time_ns(wall_time_ns);
  impl_->info_writer->dispose(&key, eprosima::fastrtps::rtps::c_InstanceHandle_Unknown);
  if (!campaign) {  // a campaign session has no state instance
    idl::State state;
    state.server_id(impl_->options.server_id);
    state.session_id(session_id);
    impl_->state_writer->unregister_instance(&state,
                                             eprosima::fastrtps::rtps::c_InstanceHandle_Unknown);
  } else {
    idl::CampaignProgress progress;
    progress.server_id(impl_->options.server_id);
    progress.session_id(session_id);
    impl_->progress_writer->dispose(&progress, eprosima::fastrtps::rtps::c_InstanceHandle_Unknown);
  }
  // The events writer goes after the grace (readers then see its instance without a writer).
  impl_->retired.push_back({session_id, std::chrono::steady_clock::now() + std::chrono::seconds(2),
                            events, true, campaign});
  while (impl_->retired.size() > Impl::kMaxRetired) impl_->RetireFront();
}

}  // namespace parasim::transport
