// The DDS side of parasim_client: participant, readers and writers, the Client's three threads
// (its WaitSet thread, the intake, the dispatch thread), request matching, pull handlers.
// Conversions live in idl_conversions.cc, key-expression decisions in subscription_plan.cc.
#include "parasim/client/parasim_client.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <exception>
#include <future>
#include <initializer_list>
#include <list>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <utility>
#include <variant>

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>

#include "client/idl_conversions.h"
#include "client/subscription_plan.h"
#include "common/key_expr.h"
#include "common/protocol.h"
#include "parasim.h"
#include "transport/dds_error.h"
#include "transport/fastdds_log.h"
#include "transport/idl_enums.h"
#include "transport/key_expr_filter.h"
#include "transport/participant.h"
#include "transport/qos.h"
#include "transport/reply_filter.h"
#include "transport/topics.h"

namespace parasim::client {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

std::int64_t WallNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Duration_t ToDuration(Clock::duration d) {
  if (d <= Clock::duration::zero()) return Duration_t(0, 0);
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
  return Duration_t(static_cast<std::int32_t>(ns / 1000000000),
                    static_cast<std::uint32_t>(ns % 1000000000));
}

long long Ms(std::chrono::milliseconds d) { return static_cast<long long>(d.count()); }

bool Triggered(dds::Entity* entity, const dds::StatusMask& mask) {
  return entity->get_status_changes().is_active(mask);
}

void AttachStatus(dds::WaitSet& waitset, dds::Entity* entity, const dds::StatusMask& mask) {
  dds::StatusCondition& condition = entity->get_statuscondition();
  condition.set_enabled_statuses(mask);
  waitset.attach_condition(condition);
}

// StatusMask's operator| gives a plain std::bitset; operator<< adds bits and keeps the type.
dds::StatusMask Mask(std::initializer_list<dds::StatusMask> masks) {
  dds::StatusMask out = dds::StatusMask::none();
  for (const dds::StatusMask& m : masks) out << m;
  return out;
}

const dds::StatusMask kReaderStatuses =
    Mask({dds::StatusMask::data_available(), dds::StatusMask::subscription_matched(),
          dds::StatusMask::liveliness_changed()});
const dds::StatusMask kDataAndMatch =
    Mask({dds::StatusMask::data_available(), dds::StatusMask::subscription_matched()});

// Stream traits: the IDL type, its reader profile and the key fields of a sample.
std::string SessionIdOf(const idl::State& s) { return s.session_id().to_string(); }
std::string SessionIdOf(const idl::Event& s) { return s.session_id().to_string(); }
std::string SessionIdOf(const idl::SessionInfo& s) { return s.session_id().to_string(); }
std::string SessionIdOf(const idl::ServerInfo&) { return std::string(); }

dds::Topic* TopicFor(const transport::ParasimTopics& topics, Stream stream) {
  switch (stream) {
    case Stream::kState:
      return topics.state;
    case Stream::kEvents:
      return topics.events;
    case Stream::kInfo:
      return topics.session_info;
    case Stream::kServerInfo:
      return topics.server_info;
  }
  return nullptr;
}

std::string ReaderProfileFor(Stream stream, bool best_effort_state) {
  if (stream == Stream::kState && best_effort_state) {
    return transport::kStateReaderBestEffortProfile;
  }
  return transport::ReaderProfile(detail::TopicOf(stream).role);
}

// The key of a sample as far as liveliness and disposal reports need it.
struct SampleKey {
  std::string server_id;
  std::string session_id;
  bool operator<(const SampleKey& o) const {
    return std::tie(server_id, session_id) < std::tie(o.server_id, o.session_id);
  }
};

// "parasim/<server>/<session>/<stream>", or "parasim/<server>/server": the key_expr() of a
// sample of that stream with those ids.
std::string KeyText(Stream stream, const SampleKey& key) {
  if (stream == Stream::kServerInfo) return "parasim/" + key.server_id + "/server";
  return "parasim/" + key.server_id + "/" + key.session_id + "/" + ToString(stream);
}

// The Client's dispatch thread: runs the tasks posted to it one at a time, in order. Tasks are
// application callbacks; nothing here holds a lock while one runs, so a callback may post again
// or call any Client method. On Shutdown, tasks not yet started are dropped unless must_run
// (CallAsync completions, which are promised to run exactly once); those run even if posted
// after the thread has ended (then on the posting thread).
class Dispatcher {
 public:
  void Start() {
    thread_ = std::thread([this] { Run(); });
    thread_id_ = thread_.get_id();
  }

  void Post(std::function<void()> task, bool must_run = false) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!finished_) {
        if (stopping_ && !must_run) return;
        tasks_.push_back(Task{std::move(task), must_run});
        cv_.notify_one();
        return;
      }
    }
    if (must_run) RunGuarded(task);
  }

  bool OnThread() const { return std::this_thread::get_id() == thread_id_; }

  void Shutdown() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) return;
      stopping_ = true;
      cv_.notify_one();
    }
    if (thread_.joinable()) {
      if (OnThread()) {
        std::fprintf(stderr,
                     "parasim_client: a Client was destroyed from one of its own callbacks; that "
                     "would join its dispatch thread from itself\n");
        std::abort();
      }
      thread_.join();
    }
    std::deque<Task> left;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      finished_ = true;
      left.swap(tasks_);
    }
    for (Task& t : left) {
      if (t.must_run) RunGuarded(t.run);
    }
  }

 private:
  struct Task {
    std::function<void()> run;
    bool must_run = false;
  };

  static void RunGuarded(const std::function<void()>& task) {
    try {
      task();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "parasim_client: a callback threw: %s\n", e.what());
    } catch (...) {
      std::fprintf(stderr, "parasim_client: a callback threw a non-standard exception\n");
    }
  }

  void Run() {
    while (true) {
      Task task;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [&] { return stopping_ || !tasks_.empty(); });
        if (tasks_.empty()) return;  // stopping, nothing left
        task = std::move(tasks_.front());
        tasks_.pop_front();
        if (stopping_ && !task.must_run) continue;
      }
      RunGuarded(task.run);
    }
  }

  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Task> tasks_;
  bool stopping_ = false;
  bool finished_ = false;  // the thread has ended: must_run tasks run on the poster
  std::thread thread_;
  std::thread::id thread_id_;
};

}  // namespace

// =============================================================================================
// Client::Impl: the participant and the client's own endpoints (commands, replies, ServerInfo of
// its server) with the WaitSet thread serving them; the intake thread that reads every
// subscription; the dispatch thread that runs every callback.
//
// Locks, in the order they may be taken: intake_mutex, then a Subscription's mutex, then a pull
// handler's or the dispatcher's; dds_mutex, then `mutex`. No lock is held while application code
// runs, and no internal thread ever waits for the dispatch thread.

struct Client::Impl {
  explicit Impl(ClientOptions opts);
  ~Impl();

  // The command writer and reply reader of one server: publisher and subscriber in its partition
  // parasim/<server_id>. Entities are created under dds_mutex; the match counts are guarded by
  // `mutex`. Links are created on first use (Call to that server, Get) and live as long as the
  // Client: the WaitSet thread reads them through `links` without dds_mutex.
  // Replies are taken on Fast DDS' receive thread, in the reply reader's listener, and handed
  // to the waiting caller: one wake-up per round trip, as a bare DDS reader has, instead of two
  // through a thread of our own.
  struct ServerLink;
  struct ReplyListener : dds::DataReaderListener {
    Impl* impl = nullptr;
    ServerLink* link = nullptr;
    void on_data_available(dds::DataReader* /*reader*/) override;
  };
  struct ServerLink {
    std::string server_id;
    ReplyListener reply_listener;
    dds::Subscriber* subscriber = nullptr;
    dds::Publisher* publisher = nullptr;
    dds::DataReader* reply_reader = nullptr;
    dds::DataWriter* command_writer = nullptr;
    // With DDS Security: why access control refused this client a command writer or a reply
    // reader (the monitor role); empty if it may command. Set once, when the link is made.
    std::string commands_refused;
    int reply_matched = 0;
    int command_matched = 0;
    bool ready() const { return reply_matched > 0 && command_matched > 0; }
  };
  // A command written and not yet answered.
  struct Outgoing {
    ServerLink* link = nullptr;
    std::string request_id;
    idl::Command command;
    CommandKind kind = CommandKind::kList;
    std::string session_id;
    Clock::time_point sent;
  };

  // Stops the three threads and completes every CallAsync still waiting with CANCELLED; the
  // participant stays until the last Subscription goes.
  void Shutdown();
  void Run();
  void HandleReplies(ServerLink& link);
  void HandleMatches(ServerLink& link);
  // CallAsync: registers the call and writes it now if the link is matched, else once it is
  // (HandleMatches). `done` is called exactly once, from an internal thread (never from here),
  // and must not block.
  using Completion = std::function<void(StatusOr<ReplyResult>)>;
  void StartAsync(const std::string& server_id, const CommandRequest& request,
                  std::chrono::milliseconds timeout, Completion done);
  // Writes `command` of the registered async call `request_id`; completes it on failure.
  void WriteAsync(ServerLink& link, const std::string& request_id, const idl::Command& command);
  // Completes the async calls whose deadline has passed; returns the time to the next deadline.
  Clock::duration ExpireAsync();
  // The intake thread: takes the samples of every registered subscription.
  void RunIntake();
  void Register(const std::shared_ptr<Subscription::Impl>& sub);
  void Unregister(const Subscription::Impl* sub);
  ServerLink& LinkFor(const std::string& server_id);  // throws DdsError
  std::vector<ServerLink*> Links() const;
  std::chrono::milliseconds Resolve(std::chrono::milliseconds timeout) const {
    return timeout < std::chrono::milliseconds::zero() ? options.default_timeout : timeout;
  }
  // Waits until `link` is matched both ways (or `deadline`), then writes the command.
  StatusOr<Outgoing> Send(ServerLink& link, const CommandRequest& request,
                          Clock::time_point deadline, std::chrono::milliseconds timeout);
  // Waits for the reply to `out` until `deadline`.
  StatusOr<ReplyResult> Await(Outgoing& out, Clock::time_point deadline,
                              std::chrono::milliseconds timeout);
  StatusOr<ReplyResult> Call(const std::string& server_id, const CommandRequest& request,
                             std::chrono::milliseconds timeout);
  void HandleWatch(bool manual);
  void SetServerState(bool alive, const std::string& reason);

  ClientOptions options;

  // Participant entity creation and deletion (transport::Participant is not thread-safe).
  std::mutex dds_mutex;
  std::uint64_t filtered_topic_count = 0;  // names each subscription's filtered topics; dds_mutex
  std::unique_ptr<transport::Participant> participant;
  transport::ParasimTopics topics;
  // The reply topic seen through the filter client_id = '<client_id>': every reply reader of this
  // Client reads it, so a server's reply writer sends each reply only to the client that asked
  // (docs/transport.md, "Replies reach only the client that asked").
  dds::ContentFilteredTopic* own_replies = nullptr;
  dds::Subscriber* server_subscriber = nullptr;  // partition parasim/<server_id>
  // Two readers of the server's ServerInfo watch its liveliness (see the constructor).
  dds::DataReader* watch_automatic = nullptr;
  dds::DataReader* watch_manual = nullptr;

  dds::WaitSet waitset;
  dds::GuardCondition stop;
  dds::GuardCondition wake;  // a CallAsync deadline to wait for
  std::thread thread;
  // Held while a reply listener takes replies; Shutdown takes it after detaching the listeners.
  std::mutex reply_take_mutex;

  // The intake: one WaitSet over the readers of every live Subscription; intake_mutex guards
  // `intake` and is held while the thread takes samples, so that a Subscription unregistered
  // under it is no longer touched.
  dds::WaitSet intake_waitset;
  dds::GuardCondition intake_stop;
  std::thread intake_thread;
  std::mutex intake_mutex;
  std::vector<std::shared_ptr<Subscription::Impl>> intake;
  bool intake_closed = false;  // under intake_mutex: Shutdown has run

  Dispatcher dispatcher;

  // Everything below is guarded by `mutex`; `cv` signals matches, replies and shutdown.
  struct Pending {
    std::optional<ReplyResult> reply;
    Clock::time_point received;
    // CallAsync only (`done` set): completed by whichever thread resolves it, then erased.
    Completion done;
    ServerLink* link = nullptr;
    CommandKind kind = CommandKind::kList;
    std::string session_id;
    std::chrono::milliseconds timeout{0};
    std::optional<idl::Command> unsent;  // waiting for the link to match
    Clock::time_point sent;
  };
  bool shut_down = false;
  std::multimap<Clock::time_point, std::string> async_deadlines;  // -> request id
  mutable std::mutex mutex;
  std::condition_variable cv;
  std::map<std::string, std::unique_ptr<ServerLink>> links;  // by server id, never erased
  ServerLink* main_link = nullptr;                           // options.server_id's
  std::uint64_t next_request = 0;
  std::map<std::string, Pending> pending;
  ClientStats stats;

  enum class ServerState { kUnknown, kAlive, kLost };
  ServerState server_state = ServerState::kUnknown;
  int automatic_matched = 0;
  int manual_matched = 0;
  std::function<void(const ServerLost&)> on_lost;
  std::function<void(const std::string&)> on_alive;
};

namespace {

Status NoServer(const ClientOptions& options, const std::string& server_id, int reply_matched,
                int command_matched, std::chrono::milliseconds timeout) {
  const std::string where =
      "parasim server with id '" + server_id + "' on domain " + std::to_string(options.domain_id);
  if (reply_matched == 0 && command_matched == 0) {
    return Status(StatusCode::kUnavailable,
                  "no " + where + " (nothing matched in partition parasim/" + server_id +
                      " within " + std::to_string(Ms(timeout)) +
                      " ms; is the server running with that id and domain, and is --loopback "
                      "given to both or neither?)");
  }
  // Half a match: the server is there and discovery is still under way.
  const std::string half = reply_matched > 0
                               ? "its reply writer was found but not its command reader"
                               : "its command reader was found but not its reply writer";
  return Status(StatusCode::kUnavailable,
                where + " not yet matched within " + std::to_string(Ms(timeout)) + " ms: " + half +
                    (options.security.enabled()
                         ? "; DDS Security's discovery can take tens of seconds on a loaded "
                           "machine or a lossy network (docs/security.md): allow a longer timeout"
                         : "; discovery is still under way: allow a longer timeout"));
}

Status NoReply(const std::string& server_id, CommandKind kind, const std::string& session_id,
               const std::string& request_id, std::chrono::milliseconds timeout) {
  return Status(StatusCode::kDeadlineExceeded,
                "no reply from parasim server '" + server_id + "' to " + ToString(kind) +
                    (session_id.empty() ? "" : " " + session_id) + " (request " + request_id +
                    ") within " + std::to_string(Ms(timeout)) + " ms");
}

// A call on a link whose command writer or reply reader access control refused.
Status CommandsRefused(const std::string& server_id, CommandKind kind, const std::string& why) {
  return Status(StatusCode::kPermissionDenied,
                std::string(ToString(kind)) + " not sent to parasim server '" + server_id +
                    "': this client's DDS Security permissions grant it no command writer or "
                    "reply reader (it may only read, as the monitor role; docs/security.md): " +
                    why);
}

Status ShutDown() {
  return Status(StatusCode::kCancelled, "the parasim client was destroyed before the reply came");
}

}  // namespace

static_assert(kMaxDomainId == transport::kMaxDomainId);

Client::Impl::Impl(ClientOptions opts) : options(std::move(opts)) {
  if (Status s = ValidateChunk(options.server_id, "server id"); !s.ok()) {
    throw std::invalid_argument(s.message());
  }
  if (options.client_id.empty()) options.client_id = DefaultClientId();
  if (Status s = ValidateChunk(options.client_id, "client id"); !s.ok()) {
    throw std::invalid_argument(s.message());
  }
  if (options.client_id.size() > kMaxClientIdLength) {
    throw std::invalid_argument("client id '" + options.client_id + "' is " +
                                std::to_string(options.client_id.size()) +
                                " characters long; at most " + std::to_string(kMaxClientIdLength) +
                                " leave room for the request number in a request id");
  }

  transport::ParticipantOptions popts;
  popts.domain_id = options.domain_id;
  popts.profile = options.loopback_only ? transport::kLoopbackParticipantProfile
                                        : transport::kParticipantProfile;
  popts.qos_file = options.qos_file;
  popts.name = options.participant_name.empty() ? "parasim-client " + options.client_id
                                                : options.participant_name;
  if (Status s = CheckSecurityFiles(options.security, "security."); !s.ok()) {
    throw std::invalid_argument(s.message());
  }
  popts.security = options.security;
  popts.receive_buffer_bytes = options.receive_buffer_bytes;
  participant = std::make_unique<transport::Participant>(popts);
  topics = transport::AddParasimTopics(*participant);

  // One filter for every reply reader of this client, of the project's own class that reads
  // client_id from the serialized reply (transport/reply_filter.h). Client ids are
  // key-expression chunks ([A-Za-z0-9_.-]), so quoting them is safe.
  own_replies = participant->AddContentFilteredTopic(
      "parasim_reply_for_" + options.client_id, topics.reply, transport::kClientIdFilterExpression,
      {"'" + options.client_id + "'"}, transport::kClientIdFilterClass);
  main_link = &LinkFor(options.server_id);
  server_subscriber = main_link->subscriber;
  // The server's ServerInfo writer, watched for liveliness. Fast DDS 2.9 asserts every AUTOMATIC
  // writer a reader's participant knows whenever any participant's liveliness message arrives
  // (fixed upstream in Fast-DDS PR #4501, 2024, not in 2.9.1): a killed server goes unnoticed
  // while another parasim server runs, until its participant lease (20 s) expires. A
  // MANUAL_BY_TOPIC reader is tracked per writer and is not affected; it matches only a server
  // whose ServerInfo writer offers MANUAL_BY_TOPIC (and asserts it), and is then preferred. The
  // AUTOMATIC reader matches every server (the profile's QoS).
  watch_automatic = participant->CreateReader(server_subscriber, topics.server_info,
                                              transport::ReaderProfile(transport::Role::kInfo));
  watch_manual = participant->CreateReader(
      server_subscriber, topics.server_info, transport::ReaderProfile(transport::Role::kInfo),
      [](dds::DataReaderQos& qos) { qos.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS; });

  AttachStatus(waitset, watch_automatic, kReaderStatuses);
  AttachStatus(waitset, watch_manual, kReaderStatuses);
  waitset.attach_condition(stop);
  waitset.attach_condition(wake);
  intake_waitset.attach_condition(intake_stop);
  dispatcher.Start();
  intake_thread = std::thread([this] { RunIntake(); });
  thread = std::thread([this] { Run(); });
}

Client::Impl::ServerLink& Client::Impl::LinkFor(const std::string& server_id) {
  std::lock_guard<std::mutex> dds_lock(dds_mutex);
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = links.find(server_id); it != links.end()) return *it->second;
  }
  auto link = std::make_unique<ServerLink>();
  link->server_id = server_id;
  // The reply reader first, then the command writer: the server then learns of the reader no
  // later than of the writer, so its reply writer is matched before our first command arrives
  // (replies are volatile).
  const std::string partition = WriterPartition(ServerKey(server_id, kReplyStream).value());
  link->subscriber = participant->CreateSubscriber({partition});
  try {
    // Replies have no key: the profile's reader keeps all of them (up to 4096) until taken.
    link->reply_reader = participant->CreateReader(
        link->subscriber, own_replies, transport::ReaderProfile(transport::Role::kReply));
    link->publisher = participant->CreatePublisher({partition});
    link->command_writer = participant->CreateWriter(
        link->publisher, topics.command, transport::WriterProfile(transport::Role::kCommand));
  } catch (const transport::DdsError&) {
    // Access control refuses the entities that the permissions document does not grant: a
    // client that may only read (the monitor role) still subscribes; its calls are refused.
    if (!options.security.enabled()) throw;
    link->commands_refused = std::string("access control refused its ") +
                             (link->reply_reader == nullptr ? "reply reader" : "command writer") +
                             " (Fast DDS' log names the rule)";
  }
  ServerLink& out = *link;
  {
    std::lock_guard<std::mutex> lock(mutex);
    links.emplace(server_id, std::move(link));
  }
  if (!out.commands_refused.empty()) return out;
  // Attached after it is in `links`, so that the thread, woken by a match, finds it.
  out.reply_listener.impl = this;
  out.reply_listener.link = &out;
  out.reply_reader->set_listener(&out.reply_listener, dds::StatusMask::data_available());
  AttachStatus(waitset, out.reply_reader, dds::StatusMask::subscription_matched());
  AttachStatus(waitset, out.command_writer, dds::StatusMask::publication_matched());
  return out;
}

std::vector<Client::Impl::ServerLink*> Client::Impl::Links() const {
  std::lock_guard<std::mutex> lock(mutex);
  std::vector<ServerLink*> out;
  out.reserve(links.size());
  for (const auto& [id, link] : links) out.push_back(link.get());
  return out;
}

Client::Impl::~Impl() {
  Shutdown();
  std::lock_guard<std::mutex> lock(dds_mutex);
  participant.reset();  // deletes every entity in reverse creation order
}

void Client::Impl::Shutdown() {
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (shut_down) return;
    shut_down = true;  // a Call waiting now ends with CANCELLED
    cv.notify_all();
  }
  stop.set_trigger_value(true);
  if (thread.joinable()) thread.join();
  for (ServerLink* link : Links()) {
    if (link->reply_reader != nullptr) {
      link->reply_reader->set_listener(nullptr, dds::StatusMask::none());
    }
  }
  { std::lock_guard<std::mutex> wait_for_callback(reply_take_mutex); }
  intake_stop.set_trigger_value(true);
  if (intake_thread.joinable()) intake_thread.join();
  dds::ConditionSeq conditions;
  waitset.get_conditions(conditions);
  for (dds::Condition* c : conditions) waitset.detach_condition(*c);
  std::vector<std::shared_ptr<Subscription::Impl>> registered;  // released unlocked
  {
    std::lock_guard<std::mutex> lock(intake_mutex);
    intake_waitset.get_conditions(conditions);
    for (dds::Condition* c : conditions) intake_waitset.detach_condition(*c);
    registered.swap(intake);  // the Subscriptions keep their readers until they stop
    intake_closed = true;
  }
  registered.clear();
  // Every CallAsync still waiting: CANCELLED, its callback queued as must-run.
  std::vector<Completion> cancelled;
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (auto it = pending.begin(); it != pending.end();) {
      if (it->second.done) {
        cancelled.push_back(std::move(it->second.done));
        it = pending.erase(it);
      } else {
        ++it;
      }
    }
    async_deadlines.clear();
    on_lost = nullptr;
    on_alive = nullptr;
  }
  for (Completion& done : cancelled) done(ShutDown());
  dispatcher.Shutdown();
}

void Client::Impl::Run() {
  dds::ConditionSeq active;
  Clock::duration next = Clock::duration::max();
  while (true) {
    waitset.wait(active, next == Clock::duration::max() ? eprosima::fastrtps::c_TimeInfinite
                                                        : ToDuration(next));
    if (stop.get_trigger_value()) return;
    wake.set_trigger_value(false);
    for (ServerLink* link : Links()) HandleMatches(*link);
    HandleWatch(true);
    HandleWatch(false);
    next = ExpireAsync();
  }
}

void Client::Impl::HandleMatches(ServerLink& link) {
  if (!link.commands_refused.empty()) return;
  if (Triggered(link.reply_reader, dds::StatusMask::subscription_matched()) ||
      Triggered(link.command_writer, dds::StatusMask::publication_matched())) {
    dds::SubscriptionMatchedStatus sub;
    dds::PublicationMatchedStatus pub;
    link.reply_reader->get_subscription_matched_status(sub);
    link.command_writer->get_publication_matched_status(pub);
    // CallAsync commands that waited for this link: written now that it is matched.
    std::vector<std::pair<std::string, idl::Command>> ready;
    {
      std::lock_guard<std::mutex> lock(mutex);
      link.reply_matched = sub.current_count;
      link.command_matched = pub.current_count;
      cv.notify_all();
      if (link.ready()) {
        const Clock::time_point now = Clock::now();
        for (auto& [id, p] : pending) {
          if (p.link != &link || !p.unsent) continue;
          ready.emplace_back(id, std::move(*p.unsent));
          p.unsent.reset();
          p.sent = now;
        }
      }
    }
    for (const auto& [id, command] : ready) WriteAsync(link, id, command);
  }
}

void Client::Impl::ReplyListener::on_data_available(dds::DataReader* /*reader*/) {
  impl->HandleReplies(*link);
}

void Client::Impl::HandleReplies(ServerLink& link) {
  std::lock_guard<std::mutex> take_lock(reply_take_mutex);
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (shut_down) return;
  }
  idl::Reply reply;
  dds::SampleInfo info;
  std::vector<std::pair<Completion, ReplyResult>> completed;  // CallAsync's, run unlocked
  while (link.reply_reader->take_next_sample(&reply, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;  // the server unregistered or disposed an answered request
    const Clock::time_point now = Clock::now();
    std::lock_guard<std::mutex> lock(mutex);
    ++stats.replies_received;
    if (reply.client_id().to_string() != options.client_id) ++stats.replies_for_other_clients;
    const auto it = pending.find(reply.request_id().to_string());
    if (it == pending.end() || it->second.reply.has_value()) {
      ++stats.replies_unmatched;
      continue;
    }
    if (it->second.done) {
      ReplyResult result = detail::FromIdl(reply);
      result.round_trip =
          std::chrono::duration_cast<std::chrono::nanoseconds>(now - it->second.sent);
      completed.emplace_back(std::move(it->second.done), std::move(result));
      pending.erase(it);
      continue;
    }
    it->second.reply = detail::FromIdl(reply);
    it->second.received = now;
    cv.notify_all();
  }
  for (auto& [done, result] : completed) done(std::move(result));
}

void Client::Impl::StartAsync(const std::string& server_id, const CommandRequest& request,
                              std::chrono::milliseconds timeout, Completion done) {
  timeout = Resolve(timeout);
  const Clock::time_point deadline = Clock::now() + timeout;
  if (Status s = ValidateChunk(server_id, "server id"); !s.ok()) {
    done(s);
    return;
  }
  ServerLink* link = nullptr;
  try {
    link = &LinkFor(server_id);
  } catch (const transport::DdsError& e) {
    done(InternalError(e.what()));
    return;
  }
  if (!link->commands_refused.empty()) {
    done(CommandsRefused(link->server_id, request.kind, link->commands_refused));
    return;
  }
  std::string request_id;
  {
    std::lock_guard<std::mutex> lock(mutex);
    request_id = options.client_id + "-" + std::to_string(++next_request);
  }
  StatusOr<idl::Command> command =
      detail::ToIdlCommand(request, request_id, options.client_id, link->server_id, WallNowNs());
  if (!command.ok()) {
    done(command.status());
    return;
  }
  bool write_now = false;
  {
    std::unique_lock<std::mutex> lock(mutex);
    if (shut_down) {
      lock.unlock();
      done(ShutDown());
      return;
    }
    Pending& p = pending[request_id];
    p.done = std::move(done);
    p.link = link;
    p.kind = request.kind;
    p.session_id = request.session_id;
    p.timeout = timeout;
    write_now = link->ready();
    if (write_now) {
      p.sent = Clock::now();
    } else {
      p.unsent = command.value();
    }
    async_deadlines.emplace(deadline, request_id);
  }
  wake.set_trigger_value(true);  // the Client's thread waits for the new deadline too
  if (write_now) WriteAsync(*link, request_id, command.value());
}

void Client::Impl::WriteAsync(ServerLink& link, const std::string& request_id,
                              const idl::Command& command) {
  idl::Command copy = command;  // DataWriter::write takes a non-const pointer
  if (link.command_writer->write(&copy)) return;
  Completion done;
  CommandKind kind = CommandKind::kList;
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = pending.find(request_id);
    if (it == pending.end()) return;  // completed meanwhile (cannot be a reply: not written)
    done = std::move(it->second.done);
    kind = it->second.kind;
    pending.erase(it);
  }
  done(Status(StatusCode::kUnavailable, "DataWriter::write of " + std::string(ToString(kind)) +
                                            " request " + request_id +
                                            " failed (Fast DDS' log says why)"));
}

Clock::duration Client::Impl::ExpireAsync() {
  std::vector<std::pair<Completion, Status>> expired;
  Clock::duration next = Clock::duration::max();
  {
    std::lock_guard<std::mutex> lock(mutex);
    const Clock::time_point now = Clock::now();
    while (!async_deadlines.empty()) {
      const auto first = async_deadlines.begin();
      if (first->first > now) {
        next = first->first - now;
        break;
      }
      const auto it = pending.find(first->second);
      if (it != pending.end() && it->second.done) {
        const Pending& p = it->second;
        Status status =
            p.unsent ? NoServer(options, p.link->server_id, p.link->reply_matched,
                                p.link->command_matched, p.timeout)
                     : NoReply(p.link->server_id, p.kind, p.session_id, it->first, p.timeout);
        if (p.unsent) {
          status = Status(StatusCode::kUnavailable,
                          status.message() + " [" + ToString(p.kind) + " not sent]");
        }
        expired.emplace_back(std::move(it->second.done), std::move(status));
        pending.erase(it);
      }
      async_deadlines.erase(first);
    }
  }
  for (auto& [done, status] : expired) done(std::move(status));
  return next;
}

void Client::Impl::HandleWatch(bool manual) {
  dds::DataReader* reader = manual ? watch_manual : watch_automatic;
  int& matched = manual ? manual_matched : automatic_matched;
  const dds::StatusMask changes = reader->get_status_changes();
  if (changes.is_active(dds::StatusMask::data_available())) {
    idl::ServerInfo sample;
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    }
  }
  if (changes.is_active(dds::StatusMask::subscription_matched())) {
    dds::SubscriptionMatchedStatus status;
    reader->get_subscription_matched_status(status);
    const int before = matched;
    matched = status.current_count;
    if (!manual && status.current_count > before) {
      SetServerState(true, "");
    } else if (!manual && status.current_count == 0 && before > 0) {
      SetServerState(false,
                     "its ServerInfo writer went away (the server shut down, or its participant "
                     "lease expired)");
    }
  }
  if (changes.is_active(dds::StatusMask::liveliness_changed())) {
    dds::LivelinessChangedStatus status;
    reader->get_liveliness_changed_status(status);
    // With a MANUAL_BY_TOPIC server, the AUTOMATIC reader's view is the unreliable one.
    if (!manual && manual_matched > 0) return;
    if (status.not_alive_count_change > 0 && status.alive_count == 0) {
      SetServerState(false,
                     std::string("liveliness lost: its ServerInfo writer did not assert liveliness "
                                 "within the lease (") +
                         (manual ? "MANUAL_BY_TOPIC" : "AUTOMATIC") +
                         "); the server was killed, hangs or is cut off");
    } else if (status.alive_count_change > 0 && automatic_matched > 0) {
      SetServerState(true, "");
    }
  }
}

void Client::Impl::SetServerState(bool alive, const std::string& reason) {
  std::function<void(const ServerLost&)> lost_cb;
  std::function<void(const std::string&)> alive_cb;
  {
    std::lock_guard<std::mutex> lock(mutex);
    const ServerState next = alive ? ServerState::kAlive : ServerState::kLost;
    if (next == server_state) return;
    // Lost only after having been alive: a server that never appeared is not "lost".
    if (!alive && server_state != ServerState::kAlive) return;
    server_state = next;
    lost_cb = on_lost;
    alive_cb = on_alive;
  }
  if (alive && alive_cb) {
    dispatcher.Post([alive_cb, id = options.server_id] { alive_cb(id); });
  }
  if (!alive && lost_cb) {
    dispatcher.Post([lost_cb, lost = ServerLost{options.server_id, reason}] { lost_cb(lost); });
  }
}

// =============================================================================================
// Pull handlers: the samples of one pulled stream, filled by the intake thread, polled by the
// application from any thread.

template <typename Sample>
struct PullHandler<Sample>::Impl {
  explicit Impl(PullOptions o) : options(o) {}

  // Intake thread.
  void Push(std::string key, Sample sample) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++pushed;
      if (options.mode == PullOptions::Mode::kLatest) {
        auto [it, inserted] = latest.try_emplace(key, Entry{});
        if (!inserted && it->second.fresh) {
          ++dropped;  // superseded before anyone took it; keeps its place in `fresh`
        } else {
          it->second.fresh = true;
          fresh.push_back(std::move(key));
        }
        it->second.sample = std::move(sample);
      } else {
        latest[key].sample = sample;
        fifo.push_back(std::move(sample));
        if (fifo.size() > options.capacity) {
          fifo.pop_front();
          ++dropped;
        }
      }
    }
    cv.notify_all();
  }
  // The key's instance went away: it is no longer anyone's latest value.
  // A fresh sample of it leaves untaken: dropped.
  void Forget(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = latest.find(key);
    if (it == latest.end()) return;
    if (options.mode == PullOptions::Mode::kLatest && it->second.fresh) {
      fresh.erase(std::remove(fresh.begin(), fresh.end(), key), fresh.end());
      ++dropped;
    }
    latest.erase(it);
  }
  void Close() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      closed = true;
    }
    cv.notify_all();
  }

  // Under `mutex`.
  std::optional<Sample> PopLocked() {
    if (options.mode == PullOptions::Mode::kFifo) {
      if (fifo.empty()) return std::nullopt;
      Sample out = std::move(fifo.front());
      fifo.pop_front();
      return out;
    }
    if (fresh.empty()) return std::nullopt;
    Entry& e = latest.at(fresh.front());
    fresh.pop_front();
    e.fresh = false;
    return e.sample;
  }
  std::size_t SizeLocked() const {
    return options.mode == PullOptions::Mode::kFifo ? fifo.size() : fresh.size();
  }

  struct Entry {
    Sample sample;
    bool fresh = false;  // kLatest: updated and not yet taken
  };
  const PullOptions options;
  mutable std::mutex mutex;
  std::condition_variable cv;
  std::map<std::string, Entry, std::less<>> latest;  // key -> newest sample of a live instance
  std::deque<std::string> fresh;                     // kLatest: keys to take, oldest update first
  std::deque<Sample> fifo;                           // kFifo: held samples, oldest first
  std::uint64_t pushed = 0;
  std::uint64_t dropped = 0;
  bool closed = false;
};

template <typename Sample>
std::optional<Sample> PullHandler<Sample>::TryPop() {
  if (!impl_) return std::nullopt;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->PopLocked();
}

template <typename Sample>
std::optional<Sample> PullHandler<Sample>::PopFor(std::chrono::milliseconds timeout) {
  if (!impl_) return std::nullopt;
  std::unique_lock<std::mutex> lock(impl_->mutex);
  impl_->cv.wait_for(lock, timeout, [&] { return impl_->closed || impl_->SizeLocked() > 0; });
  return impl_->PopLocked();
}

template <typename Sample>
std::optional<Sample> PullHandler<Sample>::Latest(std::string_view key) const {
  if (!impl_) return std::nullopt;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const auto it = impl_->latest.find(key);
  if (it == impl_->latest.end()) return std::nullopt;
  return it->second.sample;
}

template <typename Sample>
std::vector<Sample> PullHandler<Sample>::LatestAll() const {
  std::vector<Sample> out;
  if (!impl_) return out;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  out.reserve(impl_->latest.size());
  for (const auto& [key, entry] : impl_->latest) out.push_back(entry.sample);
  return out;
}

template <typename Sample>
std::size_t PullHandler<Sample>::size() const {
  if (!impl_) return 0;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->SizeLocked();
}

template <typename Sample>
std::uint64_t PullHandler<Sample>::pushed() const {
  if (!impl_) return 0;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->pushed;
}

template <typename Sample>
std::uint64_t PullHandler<Sample>::dropped() const {
  if (!impl_) return 0;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->dropped;
}

template <typename Sample>
bool PullHandler<Sample>::active() const {
  if (!impl_) return false;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return !impl_->closed;
}

template <typename Sample>
PullOptions PullHandler<Sample>::options() const {
  return impl_ ? impl_->options : PullOptions{};
}

template class PullHandler<StateSample>;
template class PullHandler<EventSample>;
template class PullHandler<SessionInfoSample>;
template class PullHandler<ServerInfoSample>;

// =============================================================================================
// Subscription::Impl: a subscriber with one reader per planned stream, read by the Client's
// intake thread. Each sample goes to its stream's pull handler or, for a called-back stream, to
// the subscription's callback queue, which the dispatch thread empties. Shared (shared_ptr) by
// the Subscription, the intake registry and a dispatch task under way, so that a callback may
// destroy its own Subscription.

struct Subscription::Impl : std::enable_shared_from_this<Subscription::Impl> {
  struct Reader {
    Stream stream;
    dds::DataReader* reader = nullptr;
    std::size_t queue_depth = 1;  // callback queue bound per key: the reader's history depth
    std::map<dds::InstanceHandle_t, SampleKey> instances;  // instance -> key of its samples
    // publication -> the keys of the samples it delivered (one writer carries every session of
    // its server: a writer that dies is reported once for each of them)
    std::map<dds::InstanceHandle_t, std::set<SampleKey>> writers;
    std::set<dds::InstanceHandle_t> lost;  // writers reported not alive
    bool frames = false;  // the state stream through the frame topic (SubscribeOptions)
  };
  using Delivery = std::variant<StateSample, EventSample, SessionInfoSample, ServerInfoSample,
                                SessionGone, WriterLiveliness>;
  struct Queued {
    std::string key;  // the sample's key_expr(); empty for reports, which are not bounded
    Delivery delivery;
  };

  Impl(std::shared_ptr<Client::Impl> c, detail::SubscriptionPlan p, SubscriptionCallbacks cb,
       const PullStreams& pull, SubscribeOptions o)
      : client(std::move(c)), plan(std::move(p)), callbacks(std::move(cb)), options(o) {
    if (pull.state) state_pull = std::make_shared<PullHandler<StateSample>::Impl>(*pull.state);
    if (pull.events) event_pull = std::make_shared<PullHandler<EventSample>::Impl>(*pull.events);
    if (pull.info) info_pull = std::make_shared<PullHandler<SessionInfoSample>::Impl>(*pull.info);
    if (pull.server_info) {
      server_pull = std::make_shared<PullHandler<ServerInfoSample>::Impl>(*pull.server_info);
    }
  }
  ~Impl() { Stop(); }

  void Start();
  void Stop();
  // Intake thread, under intake_mutex.
  void Handle(Reader& r);
  template <typename IdlType>
  void Drain(Reader& r);
  void DrainFrames(Reader& r);
  void Route(Reader& r, StateSample s);
  void Route(Reader& r, EventSample s);
  void Route(Reader& r, SessionInfoSample s);
  void Route(Reader& r, ServerInfoSample s);
  template <typename Sample>
  void RouteTo(const std::shared_ptr<typename PullHandler<Sample>::Impl>& pull, Reader& r,
               Sample s);
  void Gone(Reader& r, const SampleKey& key, bool disposed);
  void HandleLiveliness(Reader& r);
  void Report(Reader& r, const dds::InstanceHandle_t& writer, bool alive);
  void Enqueue(std::string key, Delivery delivery, std::size_t bound);
  // Dispatch thread.
  void RunCallbacks();
  void Deliver(const Delivery& d);
  void ClosePulls();

  std::shared_ptr<Client::Impl> client;
  detail::SubscriptionPlan plan;
  SubscriptionCallbacks callbacks;
  SubscribeOptions options;
  std::shared_ptr<PullHandler<StateSample>::Impl> state_pull;
  std::shared_ptr<PullHandler<EventSample>::Impl> event_pull;
  std::shared_ptr<PullHandler<SessionInfoSample>::Impl> info_pull;
  std::shared_ptr<PullHandler<ServerInfoSample>::Impl> server_pull;

  // Created by Start, deleted by Stop; read by the intake thread only while registered.
  dds::Subscriber* subscriber = nullptr;
  std::vector<dds::ContentFilteredTopic*> filtered_topics;  // deleted after `subscriber`
  std::vector<Reader> readers;
  std::map<std::string, double> next_due;  // max_state_rate_hz: session -> next sim time due

  // The callback queue, guarded by `mutex`; `cv` signals the end of a running callback.
  mutable std::mutex mutex;
  std::condition_variable cv;
  std::list<Queued> queue;
  std::map<std::string, std::deque<std::list<Queued>::iterator>> queued_by_key;
  bool scheduled = false;  // a dispatch task for this subscription is posted or running
  bool running = false;    // a callback of it is running
  std::thread::id running_on;
  bool stopped = false;

  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> delivered{0};
  std::atomic<std::uint64_t> dropped{0};
  std::atomic<std::int32_t> matched{0};
};

void Subscription::Impl::Start() {
  if (plan.streams.empty()) return;  // nothing publishable can match: no reader
  {
    std::lock_guard<std::mutex> lock(client->dds_mutex);
    subscriber = client->participant->CreateSubscriber(plan.partitions);
    for (Stream stream : plan.streams) {
      Reader r;
      r.stream = stream;
      const int depth = stream == Stream::kState ? std::max(1, options.state_history_depth) : 0;
      auto adjust = [depth](dds::DataReaderQos& qos) {
        if (depth > 1) {
          qos.history().depth = depth;
          qos.resource_limits().max_samples_per_instance = depth;
        }
      };
      const std::string profile = ReaderProfileFor(stream, options.best_effort_state);
      if (stream == Stream::kState && options.state_frames) {
        // Every session of the servers in the partitions comes in the frames: the exact filter
        // (SampleMatches) picks this pattern's sessions out of them.
        r.frames = true;
        r.reader = client->participant->CreateReader(
            subscriber, client->topics.state_frame,
            transport::ReaderProfile(transport::Role::kStateFrame));
        r.queue_depth = static_cast<std::size_t>(std::max(1, options.state_history_depth));
        readers.push_back(std::move(r));
        continue;
      }
      if (std::find(plan.filtered.begin(), plan.filtered.end(), stream) != plan.filtered.end()) {
        // The server's writer evaluates the key expression and sends this reader only the
        // sessions it wants (transport/key_expr_filter.h). Key expressions hold no quote.
        dds::ContentFilteredTopic* topic = client->participant->AddContentFilteredTopic(
            std::string(detail::TopicOf(stream).topic) + "_where_" +
                std::to_string(client->filtered_topic_count++),
            TopicFor(client->topics, stream), transport::kKeyExprFilterExpression,
            {"'" + plan.pattern.str() + "'"}, transport::kKeyExprFilterClass);
        filtered_topics.push_back(topic);
        r.reader = client->participant->CreateReader(subscriber, topic, profile, adjust);
      } else {
        r.reader = client->participant->CreateReader(subscriber, TopicFor(client->topics, stream),
                                                     profile, adjust);
      }
      // A busy callback holds as many samples per key as the reader would have.
      const dds::DataReaderQos qos = r.reader->get_qos();
      r.queue_depth = qos.history().kind == dds::KEEP_LAST_HISTORY_QOS
                          ? static_cast<std::size_t>(std::max(1, qos.history().depth))
                          : static_cast<std::size_t>(
                                std::max(1, qos.resource_limits().max_samples_per_instance));
      readers.push_back(std::move(r));
    }
  }
  client->Register(shared_from_this());
}

void Subscription::Impl::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (stopped) return;
    stopped = true;
    queue.clear();
    queued_by_key.clear();
  }
  client->Unregister(this);  // the intake no longer touches `readers`
  ClosePulls();
  {
    // After Stop no callback of this subscription starts; one running on another thread is
    // waited for (on the dispatch thread itself, it is the caller: nothing to wait for).
    std::unique_lock<std::mutex> lock(mutex);
    cv.wait(lock, [&] { return !running || running_on == std::this_thread::get_id(); });
  }
  if (subscriber != nullptr) {
    std::lock_guard<std::mutex> lock(client->dds_mutex);
    try {
      client->participant->DestroySubscriber(subscriber);  // and its readers
      for (dds::ContentFilteredTopic* topic : filtered_topics) {
        client->participant->DestroyContentFilteredTopic(topic);
      }
    } catch (const transport::DdsError& e) {
      std::fprintf(stderr, "parasim_client: %s\n", e.what());
    }
    subscriber = nullptr;
    filtered_topics.clear();
  }
  readers.clear();
}

void Subscription::Impl::ClosePulls() {
  if (state_pull) state_pull->Close();
  if (event_pull) event_pull->Close();
  if (info_pull) info_pull->Close();
  if (server_pull) server_pull->Close();
}

void Client::Impl::Register(const std::shared_ptr<Subscription::Impl>& sub) {
  std::lock_guard<std::mutex> lock(intake_mutex);
  if (intake_closed) return;  // the Client is being destroyed: nothing will read it
  intake.push_back(sub);
  for (Subscription::Impl::Reader& r : sub->readers) {
    AttachStatus(intake_waitset, r.reader, kReaderStatuses);
  }
}

void Client::Impl::Unregister(const Subscription::Impl* sub) {
  std::lock_guard<std::mutex> lock(intake_mutex);
  const auto it =
      std::find_if(intake.begin(), intake.end(), [&](const auto& p) { return p.get() == sub; });
  if (it == intake.end()) return;
  for (const Subscription::Impl::Reader& r : sub->readers) {
    intake_waitset.detach_condition(r.reader->get_statuscondition());
  }
  intake.erase(it);
}

void Client::Impl::RunIntake() {
  dds::ConditionSeq active;
  while (true) {
    intake_waitset.wait(active, eprosima::fastrtps::c_TimeInfinite);
    if (intake_stop.get_trigger_value()) return;
    std::lock_guard<std::mutex> lock(intake_mutex);
    for (const std::shared_ptr<Subscription::Impl>& sub : intake) {
      for (Subscription::Impl::Reader& r : sub->readers) sub->Handle(r);
    }
  }
}

void Subscription::Impl::Handle(Reader& r) {
  const dds::StatusMask changes = r.reader->get_status_changes();
  if (changes.is_active(dds::StatusMask::subscription_matched())) {
    dds::SubscriptionMatchedStatus status;
    r.reader->get_subscription_matched_status(status);
    matched += status.current_count_change;
  }
  if (changes.is_active(dds::StatusMask::data_available())) {
    switch (r.stream) {
      case Stream::kState:
        if (r.frames) {
          DrainFrames(r);
        } else {
          Drain<idl::State>(r);
        }
        break;
      case Stream::kEvents:
        Drain<idl::Event>(r);
        break;
      case Stream::kInfo:
        Drain<idl::SessionInfo>(r);
        break;
      case Stream::kServerInfo:
        Drain<idl::ServerInfo>(r);
        break;
    }
  }
  if (changes.is_active(dds::StatusMask::liveliness_changed())) HandleLiveliness(r);
}

template <typename IdlType>
void Subscription::Impl::Drain(Reader& r) {
  IdlType sample;
  dds::SampleInfo info;
  while (r.reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) {
      // An instance went away: disposed (a deleted session) or no writer left. Fast DDS 2.9 does
      // not fill the key fields here (get_key_value is unsupported): use what its samples said.
      const auto it = r.instances.find(info.instance_handle);
      if (it == r.instances.end()) continue;
      const SampleKey key = it->second;
      r.instances.erase(it);
      Gone(r, key, info.instance_state == dds::NOT_ALIVE_DISPOSED_INSTANCE_STATE);
      continue;
    }
    ++received;
    SampleKey key{sample.server_id().to_string(), SessionIdOf(sample)};
    r.writers[info.publication_handle].insert(key);
    r.lost.erase(info.publication_handle);
    r.instances[info.instance_handle] = key;
    if (!detail::SampleMatches(plan.pattern, key.server_id, key.session_id, r.stream)) continue;
    ++delivered;
    Route(r, detail::FromIdl(sample));
  }
}

void Subscription::Impl::DrainFrames(Reader& r) {
  idl::StateFrame frame;
  dds::SampleInfo info;
  while (r.reader->take_next_sample(&frame, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;  // a server went away: its sessions' info says so
    for (const idl::State& state : frame.states()) {
      ++received;
      if (!detail::SampleMatches(plan.pattern, state.server_id().c_str(),
                                 state.session_id().c_str(), Stream::kState)) {
        continue;
      }
      ++delivered;
      Route(r, detail::FromIdl(state));
    }
  }
}

template <typename Sample>
void Subscription::Impl::RouteTo(const std::shared_ptr<typename PullHandler<Sample>::Impl>& pull,
                                 Reader& r, Sample s) {
  std::string key = s.key_expr();
  if (pull) {
    pull->Push(std::move(key), std::move(s));
  } else {
    Enqueue(std::move(key), std::move(s), r.queue_depth);
  }
}

void Subscription::Impl::Route(Reader& r, StateSample s) {
  if (options.max_state_rate_hz > 0) {
    // Decimation by simulated time, per session: at most one sample per 1/rate seconds.
    const double period = 1.0 / options.max_state_rate_hz;
    const std::string session = s.server_id + "/" + s.session_id;
    const auto it = next_due.find(session);
    if (it != next_due.end() && s.sim_time_s + 1e-9 < it->second &&
        s.sim_time_s >= it->second - 2 * period) {
      return;  // too soon (a reset, going back in time, is delivered)
    }
    next_due[session] = s.sim_time_s + period;
  }
  RouteTo<StateSample>(state_pull, r, std::move(s));
}
void Subscription::Impl::Route(Reader& r, EventSample s) {
  RouteTo<EventSample>(event_pull, r, std::move(s));
}
void Subscription::Impl::Route(Reader& r, SessionInfoSample s) {
  RouteTo<SessionInfoSample>(info_pull, r, std::move(s));
}
void Subscription::Impl::Route(Reader& r, ServerInfoSample s) {
  RouteTo<ServerInfoSample>(server_pull, r, std::move(s));
}

void Subscription::Impl::Gone(Reader& r, const SampleKey& key, bool disposed) {
  if (!detail::SampleMatches(plan.pattern, key.server_id, key.session_id, r.stream)) return;
  const std::string text = KeyText(r.stream, key);
  switch (r.stream) {
    case Stream::kState:
      if (state_pull) state_pull->Forget(text);
      break;
    case Stream::kEvents:
      if (event_pull) event_pull->Forget(text);
      break;
    case Stream::kInfo:
      if (info_pull) info_pull->Forget(text);
      break;
    case Stream::kServerInfo:
      if (server_pull) server_pull->Forget(text);
      break;
  }
  if (r.stream == Stream::kInfo && callbacks.on_session_gone) {
    Enqueue("", SessionGone{key.server_id, key.session_id, disposed}, 0);
  }
}

void Subscription::Impl::HandleLiveliness(Reader& r) {
  dds::LivelinessChangedStatus status;
  r.reader->get_liveliness_changed_status(status);
  if (status.not_alive_count_change > 0) {
    if (status.alive_count == 0) {
      // Every writer of this reader is down (one server killed): the status names only the
      // last one, so report all that were alive.
      for (const auto& [handle, key] : r.writers) Report(r, handle, false);
    } else {
      Report(r, status.last_publication_handle, false);
    }
  } else if (status.alive_count_change > 0) {
    Report(r, status.last_publication_handle, true);
  }
}

void Subscription::Impl::Report(Reader& r, const dds::InstanceHandle_t& writer, bool alive) {
  const auto it = r.writers.find(writer);
  if (it == r.writers.end()) return;  // a writer we never got a sample from
  const bool was_lost = r.lost.count(writer) != 0;
  if (alive == !was_lost) return;  // no change
  if (alive) {
    r.lost.erase(writer);
  } else {
    r.lost.insert(writer);
  }
  if (!callbacks.on_liveliness) return;
  for (const SampleKey& key : it->second) {
    if (!detail::SampleMatches(plan.pattern, key.server_id, key.session_id, r.stream)) continue;
    Enqueue("", WriterLiveliness{key.server_id, key.session_id, r.stream, alive}, 0);
  }
}

void Subscription::Impl::Enqueue(std::string key, Delivery delivery, std::size_t bound) {
  bool post = false;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (stopped) return;
    queue.push_back(Queued{key, std::move(delivery)});
    if (!key.empty()) {
      std::deque<std::list<Queued>::iterator>& of_key = queued_by_key[key];
      of_key.push_back(std::prev(queue.end()));
      if (of_key.size() > bound) {
        // The callback is behind: the oldest sample of this key gives way, as the reader's
        // keep-last history would have made it.
        queue.erase(of_key.front());
        of_key.pop_front();
        ++dropped;
      }
    }
    post = !scheduled;
    scheduled = true;
  }
  if (post) {
    client->dispatcher.Post([self = shared_from_this()] { self->RunCallbacks(); });
  }
}

void Subscription::Impl::RunCallbacks() {
  // A batch, then the task goes to the back of the line: one busy subscription does not keep
  // the others' callbacks waiting for more than a batch.
  constexpr int kBatch = 64;
  for (int n = 0; n < kBatch; ++n) {
    Queued item;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (stopped || queue.empty()) {
        scheduled = false;
        return;
      }
      item = std::move(queue.front());
      queue.pop_front();
      if (!item.key.empty()) {
        const auto it = queued_by_key.find(item.key);
        it->second.pop_front();  // the oldest of its key is the oldest of all
        if (it->second.empty()) queued_by_key.erase(it);
      }
      running = true;
      running_on = std::this_thread::get_id();
    }
    try {
      Deliver(item.delivery);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "parasim_client: a callback of subscription '%s' threw: %s\n",
                   plan.pattern.str().c_str(), e.what());
    } catch (...) {
      std::fprintf(stderr, "parasim_client: a callback of subscription '%s' threw\n",
                   plan.pattern.str().c_str());
    }
    std::lock_guard<std::mutex> lock(mutex);
    running = false;
    cv.notify_all();
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (stopped || queue.empty()) {
      scheduled = false;
      return;
    }
  }
  client->dispatcher.Post([self = shared_from_this()] { self->RunCallbacks(); });
}

void Subscription::Impl::Deliver(const Delivery& d) {
  struct Visitor {
    const SubscriptionCallbacks& cb;
    void operator()(const StateSample& s) const { cb.on_state(s); }
    void operator()(const EventSample& s) const { cb.on_event(s); }
    void operator()(const SessionInfoSample& s) const { cb.on_info(s); }
    void operator()(const ServerInfoSample& s) const { cb.on_server_info(s); }
    void operator()(const SessionGone& g) const { cb.on_session_gone(g); }
    void operator()(const WriterLiveliness& l) const { cb.on_liveliness(l); }
  };
  std::visit(Visitor{callbacks}, d);
}

Subscription::Subscription() = default;
Subscription::Subscription(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
Subscription::~Subscription() {
  if (impl_) impl_->Stop();
}
Subscription::Subscription(Subscription&&) noexcept = default;
Subscription& Subscription::operator=(Subscription&& other) noexcept {
  if (this != &other) {
    if (impl_) impl_->Stop();
    impl_ = std::move(other.impl_);
  }
  return *this;
}

void Subscription::Stop() {
  if (impl_) impl_->Stop();
}

bool Subscription::active() const {
  if (!impl_) return false;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return !impl_->stopped;
}

const std::string& Subscription::key_expr() const {
  static const std::string kEmpty;
  return impl_ ? impl_->plan.pattern.str() : kEmpty;
}

std::vector<Stream> Subscription::streams() const {
  return impl_ ? impl_->plan.streams : std::vector<Stream>{};
}

std::vector<std::string> Subscription::partitions() const {
  return impl_ ? impl_->plan.partitions : std::vector<std::string>{};
}

SubscriptionStats Subscription::stats() const {
  SubscriptionStats s;
  if (!impl_) return s;
  s.received = impl_->received.load();
  s.delivered = impl_->delivered.load();
  s.filtered = s.received - s.delivered;
  s.dropped = impl_->dropped.load();
  if (impl_->state_pull) s.dropped += PullHandler<StateSample>(impl_->state_pull).dropped();
  if (impl_->event_pull) s.dropped += PullHandler<EventSample>(impl_->event_pull).dropped();
  if (impl_->info_pull) s.dropped += PullHandler<SessionInfoSample>(impl_->info_pull).dropped();
  if (impl_->server_pull) {
    s.dropped += PullHandler<ServerInfoSample>(impl_->server_pull).dropped();
  }
  s.matched_writers = impl_->matched.load();
  return s;
}

namespace {

// True if `older` is not after `newer` in a stream's order, (run, seq) (docs/protocol.md): seq
// starts at 1 again when a deleted id is created again, so seq alone would prefer the old run.
template <typename Sample>
bool NotNewer(const Sample& older, const Sample& newer) {
  return std::tie(older.run, older.seq) <= std::tie(newer.run, newer.seq);
}

// The handler of `sub`'s pulled stream `stream` (the member `pull`), or an empty one if there is
// no subscription, the stream is not pulled, or it has no reader.
template <typename Sample>
PullHandler<Sample> HandlerIf(
    const Subscription::Impl* sub,
    std::shared_ptr<typename PullHandler<Sample>::Impl> Subscription::Impl::*pull, Stream stream) {
  if (sub == nullptr || !(sub->*pull)) return PullHandler<Sample>();
  const std::vector<Stream>& streams = sub->plan.streams;
  if (std::find(streams.begin(), streams.end(), stream) == streams.end()) {
    return PullHandler<Sample>();
  }
  return PullHandler<Sample>(sub->*pull);
}

}  // namespace

PullHandler<StateSample> Subscription::states() const {
  return HandlerIf<StateSample>(impl_.get(), &Impl::state_pull, Stream::kState);
}
PullHandler<EventSample> Subscription::events() const {
  return HandlerIf<EventSample>(impl_.get(), &Impl::event_pull, Stream::kEvents);
}
PullHandler<SessionInfoSample> Subscription::infos() const {
  return HandlerIf<SessionInfoSample>(impl_.get(), &Impl::info_pull, Stream::kInfo);
}
PullHandler<ServerInfoSample> Subscription::server_infos() const {
  return HandlerIf<ServerInfoSample>(impl_.get(), &Impl::server_pull, Stream::kServerInfo);
}

// =============================================================================================
// Client

Client::Client(ClientOptions options) : impl_(std::make_shared<Impl>(std::move(options))) {}

Client::~Client() { impl_->Shutdown(); }

const ClientOptions& Client::options() const { return impl_->options; }

StatusOr<Subscription> Client::Subscribe(std::string_view key_expr, SubscriptionCallbacks callbacks,
                                         SubscribeOptions options) {
  return Subscribe(key_expr, std::move(callbacks), PullStreams{}, options);
}

StatusOr<Subscription> Client::Subscribe(std::string_view key_expr, PullStreams pull,
                                         SubscribeOptions options) {
  return Subscribe(key_expr, SubscriptionCallbacks{}, std::move(pull), options);
}

StatusOr<Subscription> Client::Subscribe(std::string_view key_expr, SubscriptionCallbacks callbacks,
                                         PullStreams pull, SubscribeOptions options) {
  const std::string what = "Subscribe('" + std::string(key_expr) + "')";
  struct Wanted {
    Stream stream;
    bool called_back;
    const std::optional<PullOptions>& pulled;
  };
  const Wanted streams[] = {
      {Stream::kState, static_cast<bool>(callbacks.on_state), pull.state},
      {Stream::kEvents, static_cast<bool>(callbacks.on_event), pull.events},
      {Stream::kInfo, static_cast<bool>(callbacks.on_info), pull.info},
      {Stream::kServerInfo, static_cast<bool>(callbacks.on_server_info), pull.server_info},
  };
  std::vector<Stream> wanted;
  for (const Wanted& w : streams) {
    if (w.called_back && w.pulled) {
      return InvalidArgumentError(what + ": the " + ToString(w.stream) +
                                  " stream has a callback and a pull handler; choose one");
    }
    if (w.pulled && w.pulled->mode == PullOptions::Mode::kFifo && w.pulled->capacity == 0) {
      return InvalidArgumentError(what + ": the " + ToString(w.stream) +
                                  " stream's FIFO capacity is 0; give at least 1");
    }
    if (w.called_back || w.pulled) wanted.push_back(w.stream);
  }
  if (wanted.empty()) {
    return InvalidArgumentError(what +
                                ": no callback set and nothing pulled; set on_state, on_event, "
                                "on_info or on_server_info, or a PullStreams member");
  }
  StatusOr<detail::SubscriptionPlan> plan = detail::PlanSubscription(key_expr, wanted);
  if (!plan.ok()) return plan.status();
  if (options.max_state_rate_hz < 0 || !std::isfinite(options.max_state_rate_hz)) {
    return InvalidArgumentError("max_state_rate_hz must be >= 0 (0: every sample)");
  }
  auto impl = std::make_shared<Subscription::Impl>(impl_, std::move(plan).value(),
                                                   std::move(callbacks), pull, options);
  try {
    impl->Start();
  } catch (const transport::DdsError& e) {
    return InternalError(e.what());
  }
  return Subscription(std::move(impl));
}

namespace {

CommandRequest Request(CommandKind kind, const std::string& session_id) {
  CommandRequest r;
  r.kind = kind;
  r.session_id = session_id;
  return r;
}

}  // namespace

StatusOr<GetResult> Client::Get(std::string_view key_expr, std::chrono::milliseconds timeout) {
  // A wildcard server level: the servers found are those whose ServerInfo arrived until every
  // matched ServerInfo writer has delivered and no new one appeared for this long.
  constexpr auto kDiscoveryQuiet = std::chrono::milliseconds(150);
  // Events: after the commands, how long the event reader may stay quiet once it has matched a
  // writer per live session: at least this, and twice the slowest LIST round trip, since a
  // matched writer's history arrives after one heartbeat and acknowledgement exchange, which
  // takes about as long as a command's round trip (seconds on a loaded machine under a
  // sanitizer, where a fixed 50 ms let events be missed).
  constexpr auto kEventsQuietMin = std::chrono::milliseconds(50);
  Clock::duration events_quiet = kEventsQuietMin;

  timeout = impl_->Resolve(timeout);
  const Clock::time_point start = Clock::now();
  const Clock::time_point deadline = start + timeout;
  StatusOr<detail::SubscriptionPlan> planned =
      detail::PlanSubscription(key_expr, std::vector<Stream>(std::begin(detail::kReadableStreams),
                                                             std::end(detail::kReadableStreams)));
  if (!planned.ok()) return planned.status();
  const detail::SubscriptionPlan& plan = planned.value();
  GetResult result;
  if (plan.streams.empty()) {
    result.complete = true;  // no parasim key can match: nothing is missing
    return result;
  }
  const KeyExpr& pattern = plan.pattern;
  auto wants = [&](Stream stream) {
    return std::find(plan.streams.begin(), plan.streams.end(), stream) != plan.streams.end();
  };
  // A server can hold a matching key if parasim/<id>/** meets the pattern.
  auto server_may_match = [&](const std::string& server_id) {
    StatusOr<KeyExpr> all = KeyExpr::Parse(std::string(kKeyRoot) + "/" + server_id + "/**");
    return all.ok() && Intersects(pattern, all.value());
  };
  std::optional<std::string> named_server;
  if (pattern.size() >= 2 && pattern.levels()[0] == kKeyRoot && pattern.levels()[1] != "*" &&
      pattern.levels()[1] != "**") {
    named_server = pattern.levels()[1];
  }

  // Transient-local readers: every server's ServerInfo (discovery), and the events if wanted.
  dds::Subscriber* server_subscriber = nullptr;
  dds::Subscriber* events_subscriber = nullptr;
  dds::DataReader* server_reader = nullptr;
  dds::DataReader* events_reader = nullptr;
  // A GET reply's state is the stream's latest sample itself (run, seq, values, wall time), so
  // states come from the replies. The catalog: LIST says which sessions are live, the streamed
  // SessionInfo (the catalog entry every subscriber has) is what is returned for each where it
  // arrived.
  dds::DataReader* info_reader = nullptr;
  try {
    std::lock_guard<std::mutex> lock(impl_->dds_mutex);
    server_subscriber = impl_->participant->CreateSubscriber(
        {std::string(kKeyRoot) + "/" + (named_server ? *named_server : "*")});
    server_reader = impl_->participant->CreateReader(server_subscriber, impl_->topics.server_info,
                                                     ReaderProfileFor(Stream::kServerInfo, false));
    if (wants(Stream::kEvents) || wants(Stream::kInfo)) {
      events_subscriber = impl_->participant->CreateSubscriber(plan.partitions);
    }
    if (wants(Stream::kEvents)) {
      events_reader = impl_->participant->CreateReader(events_subscriber, impl_->topics.events,
                                                       ReaderProfileFor(Stream::kEvents, false));
    }
    if (wants(Stream::kInfo)) {
      info_reader = impl_->participant->CreateReader(events_subscriber, impl_->topics.session_info,
                                                     ReaderProfileFor(Stream::kInfo, false));
    }
  } catch (const transport::DdsError& e) {
    return InternalError(e.what());
  }
  dds::WaitSet waitset;
  AttachStatus(waitset, server_reader, kDataAndMatch);
  if (events_reader != nullptr) AttachStatus(waitset, events_reader, kDataAndMatch);

  std::map<std::string, ServerInfoSample> servers;
  std::set<dds::InstanceHandle_t> server_writers_delivered;
  using Key = std::pair<std::string, std::string>;
  std::map<Key, SessionInfoSample> streamed_info;
  std::map<Key, std::vector<EventSample>> events;
  int server_matched = 0;
  int events_matched = 0;
  Clock::time_point last_news = start;
  dds::ConditionSeq active;
  auto poll = [&](Clock::duration wait) {
    waitset.wait(active, ToDuration(wait));
    dds::SubscriptionMatchedStatus status;
    server_reader->get_subscription_matched_status(status);
    if (status.current_count != server_matched) {
      server_matched = status.current_count;
      last_news = Clock::now();
    }
    idl::ServerInfo si;
    dds::SampleInfo info;
    while (server_reader->take_next_sample(&si, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      server_writers_delivered.insert(info.publication_handle);
      last_news = Clock::now();
      ServerInfoSample out = detail::FromIdl(si);
      if (!server_may_match(out.server_id)) continue;
      auto it = servers.find(out.server_id);
      if (it == servers.end() || it->second.seq <= out.seq) servers[out.server_id] = std::move(out);
    }
    if (info_reader != nullptr) {
      idl::SessionInfo in;
      while (info_reader->take_next_sample(&in, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        SessionInfoSample out = detail::FromIdl(in);
        Key key{out.server_id, out.session_id};
        auto it = streamed_info.find(key);
        if (it == streamed_info.end() || NotNewer(it->second, out)) {
          streamed_info[key] = std::move(out);
        }
      }
    }
    if (events_reader != nullptr) {
      events_reader->get_subscription_matched_status(status);
      events_matched = status.current_count;
      idl::Event ev;
      while (events_reader->take_next_sample(&ev, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        EventSample out = detail::FromIdl(ev);
        last_news = Clock::now();  // a server's held events come one after the other
        if (!detail::SampleMatches(pattern, out.server_id, out.session_id, Stream::kEvents)) {
          continue;
        }
        events[Key{out.server_id, out.session_id}].push_back(std::move(out));
      }
    }
  };

  // 1. Which servers: the one the expression names, or those discovered.
  std::vector<std::string> asked;
  if (named_server) {
    asked.push_back(*named_server);
  } else {
    while (Clock::now() < deadline) {
      poll(std::min<Clock::duration>(deadline - Clock::now(), kDiscoveryQuiet));
      if (server_matched > 0 &&
          static_cast<int>(server_writers_delivered.size()) >= server_matched &&
          Clock::now() - last_news >= kDiscoveryQuiet) {
        break;
      }
    }
    for (const auto& [id, info] : servers) asked.push_back(id);
  }
  result.servers_asked = asked;

  // 2. LIST every server (all links first, so that their matching proceeds in parallel).
  std::vector<Impl::ServerLink*> links;
  try {
    for (const std::string& id : asked) links.push_back(&impl_->LinkFor(id));
  } catch (const transport::DdsError& e) {
    return InternalError(e.what());
  }
  std::map<std::string, std::string> failed;  // server -> reason
  auto fail = [&](const std::string& server, const Status& status) {
    failed.emplace(server, status.message().empty() ? std::string(StatusCodeName(status.code()))
                                                    : status.message());
  };
  std::vector<std::pair<std::string, StatusOr<Impl::Outgoing>>> lists;
  const Clock::time_point lists_sent = Clock::now();
  for (Impl::ServerLink* link : links) {
    lists.emplace_back(link->server_id,
                       impl_->Send(*link, Request(CommandKind::kList, ""), deadline, timeout));
  }
  std::map<Key, SessionInfoSample> sessions;
  std::size_t event_sessions = 0;
  std::vector<std::pair<std::string, StatusOr<Impl::Outgoing>>> gets;
  for (auto& [server, out] : lists) {
    if (!out.ok()) {
      fail(server, out.status());
      continue;
    }
    StatusOr<ReplyResult> reply = impl_->Await(out.value(), deadline, timeout);
    events_quiet = std::max(events_quiet, 2 * (Clock::now() - lists_sent));
    const Status status = CallStatus(reply);
    if (!status.ok()) {
      fail(server, status);
      continue;
    }
    for (const SessionInfoSample& info : reply->sessions) {
      const std::string session = info.session_id;
      if (detail::SampleMatches(pattern, server, session, Stream::kInfo)) {
        sessions[Key{server, session}] = info;
      }
      if (detail::SampleMatches(pattern, server, session, Stream::kEvents)) ++event_sessions;
      // 3. GET every live session whose state is wanted.
      if (wants(Stream::kState) &&
          detail::SampleMatches(pattern, server, session, Stream::kState)) {
        Impl::ServerLink& link = impl_->LinkFor(server);
        gets.emplace_back(
            server, impl_->Send(link, Request(CommandKind::kGet, session), deadline, timeout));
      }
    }
  }
  std::map<Key, StateSample> states;
  for (auto& [server, out] : gets) {
    if (!out.ok()) {
      fail(server, out.status());
      continue;
    }
    StatusOr<ReplyResult> reply = impl_->Await(out.value(), deadline, timeout);
    if (reply.ok() && reply->code == StatusCode::kNotFound) continue;  // deleted since LIST
    const Status status = CallStatus(reply);
    if (!status.ok()) {
      fail(server, status);
      continue;
    }
    if (reply->result_state) {
      states[Key{server, reply->result_state->session_id}] = *reply->result_state;
    }
    for (const SessionInfoSample& info : reply->sessions) {
      Key key{server, info.session_id};
      if (sessions.count(key) != 0 && NotNewer(sessions[key], info)) sessions[key] = info;
    }
  }

  // 4. What the transient-local readers hold: ServerInfo of every server asked, the events.
  auto all_servers_in = [&] {
    for (const std::string& id : asked) {
      if (servers.count(id) == 0) return false;
    }
    return true;
  };
  // One event writer per live session (docs/transport.md).
  auto events_done = [&] {
    return events_reader == nullptr || (events_matched >= static_cast<int>(event_sessions) &&
                                        Clock::now() - last_news >= events_quiet);
  };
  // The streamed copy of each catalog entry: usually here already (the answers came after it);
  // waited for at most 200 ms, else the reply's copy is returned.
  const Clock::time_point stream_deadline = Clock::now() + std::chrono::milliseconds(200);
  auto streams_done = [&] {
    if (Clock::now() >= stream_deadline) return true;
    if (info_reader != nullptr) {
      for (const auto& [key, in] : sessions) {
        if (streamed_info.count(key) == 0) return false;
      }
    }
    return true;
  };
  poll(Clock::duration::zero());
  last_news = Clock::now();
  while (Clock::now() < deadline &&
         !((!wants(Stream::kServerInfo) || all_servers_in()) && events_done() && streams_done())) {
    poll(std::min<Clock::duration>(deadline - Clock::now(), events_quiet));
  }

  {
    dds::ConditionSeq conditions;
    waitset.get_conditions(conditions);
    for (dds::Condition* c : conditions) waitset.detach_condition(*c);
    std::lock_guard<std::mutex> lock(impl_->dds_mutex);
    try {
      impl_->participant->DestroySubscriber(server_subscriber);
      if (events_subscriber != nullptr) impl_->participant->DestroySubscriber(events_subscriber);
    } catch (const transport::DdsError& e) {
      std::fprintf(stderr, "parasim_client: %s\n", e.what());
    }
  }

  for (auto& [key, s] : states) result.states.push_back(std::move(s));
  for (auto& [key, list] : events) {
    std::sort(list.begin(), list.end(), [](const EventSample& a, const EventSample& b) {
      return std::tie(a.run, a.seq) < std::tie(b.run, b.seq);
    });
    for (EventSample& e : list) result.events.push_back(std::move(e));
  }
  if (wants(Stream::kInfo)) {
    for (auto& [key, s] : sessions) {
      const auto it = streamed_info.find(key);
      if (it != streamed_info.end()) s = std::move(it->second);
      result.sessions.push_back(std::move(s));
    }
  }
  if (wants(Stream::kServerInfo)) {
    for (auto& [id, s] : servers) {
      if (detail::SampleMatches(pattern, id, "", Stream::kServerInfo)) {
        result.servers.push_back(std::move(s));
      }
    }
  }
  for (auto& [server, reason] : failed) result.unanswered.push_back({server, reason});
  result.complete = !asked.empty() && failed.empty();
  result.matched_writers = server_matched + events_matched;
  result.elapsed = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start);
  return result;
}

Status Client::WaitForServer(std::chrono::milliseconds timeout) {
  timeout = impl_->Resolve(timeout);
  Impl::ServerLink& link = *impl_->main_link;
  if (!link.commands_refused.empty()) {
    return Status(StatusCode::kPermissionDenied,
                  "this client cannot command parasim server '" + link.server_id +
                      "' (its DDS Security permissions grant no command writer or reply "
                      "reader), so it never matches one: " +
                      link.commands_refused);
  }
  std::unique_lock<std::mutex> lock(impl_->mutex);
  const bool matched = impl_->cv.wait_for(lock, timeout, [&] { return link.ready(); });
  if (matched) return OkStatus();
  return NoServer(impl_->options, link.server_id, link.reply_matched, link.command_matched,
                  timeout);
}

StatusOr<Client::Impl::Outgoing> Client::Impl::Send(ServerLink& link, const CommandRequest& request,
                                                    Clock::time_point deadline,
                                                    std::chrono::milliseconds timeout) {
  if (!link.commands_refused.empty()) {
    return CommandsRefused(link.server_id, request.kind, link.commands_refused);
  }
  Outgoing out;
  out.link = &link;
  out.kind = request.kind;
  out.session_id = request.session_id;
  {
    std::lock_guard<std::mutex> lock(mutex);
    out.request_id = options.client_id + "-" + std::to_string(++next_request);
  }
  StatusOr<idl::Command> command =
      detail::ToIdlCommand(request, out.request_id, options.client_id, link.server_id, WallNowNs());
  if (!command.ok()) return command.status();
  out.command = std::move(command).value();
  {
    std::unique_lock<std::mutex> lock(mutex);
    if (!cv.wait_until(lock, deadline, [&] { return link.ready() || shut_down; })) {
      const Status s =
          NoServer(options, link.server_id, link.reply_matched, link.command_matched, timeout);
      return Status(StatusCode::kUnavailable,
                    s.message() + " [" + ToString(request.kind) + " not sent]");
    }
    if (shut_down) return ShutDown();
    pending.emplace(out.request_id, Pending{});
  }
  out.sent = Clock::now();
  // Flow control: a full queue of unacknowledged commands makes write fail after the profile's
  // short blocking time (Fast DDS 2.9 does not end that wait when acknowledgements arrive, so
  // a long one stalls every full queue by its whole length); wait for the server's
  // acknowledgements instead, which ends as soon as they come, and write again, until the
  // call's deadline.
  ReturnCode_t written = link.command_writer->write(&out.command, dds::HANDLE_NIL);
  while (written == ReturnCode_t::RETCODE_TIMEOUT && Clock::now() < deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - Clock::now());
    (void)link.command_writer->wait_for_acknowledgments(
        eprosima::fastrtps::Duration_t(static_cast<int32_t>(left.count() / 1000000000),
                                       static_cast<uint32_t>(left.count() % 1000000000)));
    written = link.command_writer->write(&out.command, dds::HANDLE_NIL);
  }
  if (written != ReturnCode_t::RETCODE_OK) {
    std::lock_guard<std::mutex> lock(mutex);
    pending.erase(out.request_id);
    return Status(StatusCode::kUnavailable,
                  "DataWriter::write of " + std::string(ToString(request.kind)) + " request " +
                      out.request_id + " returned RETCODE_" + transport::RetcodeName(written) +
                      (written == ReturnCode_t::RETCODE_TIMEOUT
                           ? ": the queue of unacknowledged commands stayed full (the server "
                             "does not keep up, or no longer answers)"
                           : " (Fast DDS' log says why)"));
  }
  return out;
}

StatusOr<ReplyResult> Client::Impl::Await(Outgoing& out, Clock::time_point deadline,
                                          std::chrono::milliseconds timeout) {
  Pending done;
  bool answered = false;
  bool cancelled = false;
  {
    std::unique_lock<std::mutex> lock(mutex);
    answered = cv.wait_until(
        lock, deadline, [&] { return pending[out.request_id].reply.has_value() || shut_down; });
    done = std::move(pending[out.request_id]);
    pending.erase(out.request_id);
    cancelled = shut_down && !done.reply.has_value();
  }
  if (cancelled) return ShutDown();
  if (!answered) {
    return NoReply(out.link->server_id, out.kind, out.session_id, out.request_id, timeout);
  }
  ReplyResult reply = std::move(*done.reply);
  reply.round_trip = std::chrono::duration_cast<std::chrono::nanoseconds>(done.received - out.sent);
  return reply;
}

StatusOr<ReplyResult> Client::Impl::Call(const std::string& server_id,
                                         const CommandRequest& request,
                                         std::chrono::milliseconds timeout) {
  timeout = Resolve(timeout);
  const Clock::time_point deadline = Clock::now() + timeout;
  if (Status s = ValidateChunk(server_id, "server id"); !s.ok()) return s;
  ServerLink* link = nullptr;
  try {
    link = &LinkFor(server_id);
  } catch (const transport::DdsError& e) {
    return InternalError(e.what());
  }
  StatusOr<Outgoing> out = Send(*link, request, deadline, timeout);
  if (!out.ok()) return out.status();
  return Await(out.value(), deadline, timeout);
}

StatusOr<ReplyResult> Client::Call(const CommandRequest& request,
                                   std::chrono::milliseconds timeout) {
  return impl_->Call(impl_->options.server_id, request, timeout);
}

StatusOr<ReplyResult> Client::CallServer(const std::string& server_id,
                                         const CommandRequest& request,
                                         std::chrono::milliseconds timeout) {
  return impl_->Call(server_id, request, timeout);
}

std::future<StatusOr<ReplyResult>> Client::CallAsync(const CommandRequest& request,
                                                     std::chrono::milliseconds timeout) {
  // The promise is set by whichever internal thread resolves the call (its reply, its deadline,
  // the Client's shutdown), never through the dispatch thread: a slow callback does not delay
  // a future.
  auto promise = std::make_shared<std::promise<StatusOr<ReplyResult>>>();
  std::future<StatusOr<ReplyResult>> future = promise->get_future();
  impl_->StartAsync(
      impl_->options.server_id, request, timeout,
      [promise](StatusOr<ReplyResult> result) { promise->set_value(std::move(result)); });
  return future;
}

void Client::CallAsync(const CommandRequest& request,
                       std::function<void(StatusOr<ReplyResult>)> on_done,
                       std::chrono::milliseconds timeout) {
  // Completed on the dispatch thread, as must-run: it runs even if the Client is destroyed
  // first (with CANCELLED), exactly once.
  std::weak_ptr<Impl> weak = impl_;
  auto callback = std::make_shared<std::function<void(StatusOr<ReplyResult>)>>(std::move(on_done));
  impl_->StartAsync(impl_->options.server_id, request, timeout,
                    [weak, callback](StatusOr<ReplyResult> result) {
                      std::shared_ptr<Impl> impl = weak.lock();
                      auto run = [callback, result = std::move(result)]() mutable {
                        if (*callback) (*callback)(std::move(result));
                      };
                      if (impl) {
                        impl->dispatcher.Post(std::move(run), /*must_run=*/true);
                      } else {
                        run();
                      }
                    });
}

ClientStats Client::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

Status CallStatus(const StatusOr<ReplyResult>& result) {
  if (!result.ok()) return result.status();
  return result->status();
}

StatusOr<ReplyResult> Client::Create(const CreateRequest& request,
                                     std::chrono::milliseconds timeout) {
  CommandRequest r = Request(CommandKind::kCreate, request.session_id);
  r.mission_name = request.mission_name;
  r.mission_yaml = request.mission_yaml;
  r.model = request.model;
  r.clock_mode = request.clock_mode;
  r.time_scale = request.time_scale;
  r.stream_rate_hz = request.stream_rate_hz;
  r.campaign_yaml = request.campaign_yaml;
  return Call(r, timeout);
}

StatusOr<ReplyResult> Client::Start(const std::string& id, std::chrono::milliseconds timeout) {
  return Call(Request(CommandKind::kStart, id), timeout);
}
StatusOr<ReplyResult> Client::Pause(const std::string& id, std::chrono::milliseconds timeout) {
  return Call(Request(CommandKind::kPause, id), timeout);
}
StatusOr<ReplyResult> Client::Resume(const std::string& id, std::chrono::milliseconds timeout) {
  return Call(Request(CommandKind::kResume, id), timeout);
}

StatusOr<ReplyResult> Client::Step(const std::string& id, std::uint32_t samples,
                                   std::chrono::milliseconds timeout) {
  CommandRequest r = Request(CommandKind::kStep, id);
  r.step_samples = samples;
  return Call(r, timeout);
}

StatusOr<ReplyResult> Client::StepFor(const std::string& id, double duration_s,
                                      std::chrono::milliseconds timeout) {
  CommandRequest r = Request(CommandKind::kStep, id);
  r.step_duration_s = duration_s;
  return Call(r, timeout);
}

StatusOr<ReplyResult> Client::RunUntilTime(const std::string& id, double sim_time_s,
                                           std::chrono::milliseconds timeout) {
  CommandRequest r = Request(CommandKind::kRunUntil, id);
  r.until_kind = UntilKind::kSimTime;
  r.until_sim_time_s = sim_time_s;
  return Call(r, timeout);
}

StatusOr<ReplyResult> Client::RunUntilAltitude(const std::string& id, double altitude_m,
                                               std::chrono::milliseconds timeout) {
  CommandRequest r = Request(CommandKind::kRunUntil, id);
  r.until_kind = UntilKind::kAltitude;
  r.until_altitude_m = altitude_m;
  return Call(r, timeout);
}

StatusOr<ReplyResult> Client::RunUntilEvent(const std::string& id, const std::string& event,
                                            std::chrono::milliseconds timeout) {
  CommandRequest r = Request(CommandKind::kRunUntil, id);
  r.until_kind = UntilKind::kEvent;
  r.until_event = event;
  return Call(r, timeout);
}

StatusOr<ReplyResult> Client::Deploy(const std::string& id, const std::string& parachute,
                                     std::chrono::milliseconds timeout) {
  CommandRequest r = Request(CommandKind::kDeploy, id);
  r.parachute_name = parachute;
  return Call(r, timeout);
}

StatusOr<ReplyResult> Client::Disreef(const std::string& id, const std::string& parachute,
                                      std::chrono::milliseconds timeout) {
  CommandRequest r = Request(CommandKind::kDisreef, id);
  r.parachute_name = parachute;
  return Call(r, timeout);
}

StatusOr<ReplyResult> Client::Release(const std::string& id, const std::string& parachute,
                                      std::chrono::milliseconds timeout) {
  CommandRequest r = Request(CommandKind::kRelease, id);
  r.parachute_name = parachute;
  return Call(r, timeout);
}

StatusOr<ReplyResult> Client::CutBridle(const std::string& id, const std::string& parachute,
                                        std::uint16_t count, std::chrono::milliseconds timeout) {
  CommandRequest r = Request(CommandKind::kCutBridle, id);
  r.parachute_name = parachute;
  r.bridle_count = count;
  return Call(r, timeout);
}

StatusOr<ReplyResult> Client::Set(const std::string& id, const std::string& key,
                                  const std::string& value, std::chrono::milliseconds timeout) {
  CommandRequest r = Request(CommandKind::kSet, id);
  r.set_key = key;
  r.set_value = value;
  return Call(r, timeout);
}

namespace {

std::string FormatDouble(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

}  // namespace

StatusOr<ReplyResult> Client::SetTimeScale(const std::string& id, double time_scale,
                                           std::chrono::milliseconds timeout) {
  // The range is the server's (limits in its configuration): it answers INVALID_ARGUMENT with
  // it. What no server accepts is refused here.
  if (!(time_scale > 0) || !std::isfinite(time_scale)) {
    return InvalidArgumentError("time_scale " + FormatDouble(time_scale) +
                                " is out of range; allowed: a finite number > 0 within the "
                                "server's limits (by default 0.1 to 100)");
  }
  return Set(id, "time_scale", FormatDouble(time_scale), timeout);
}

StatusOr<ReplyResult> Client::SetStreamRate(const std::string& id, double stream_rate_hz,
                                            std::chrono::milliseconds timeout) {
  if (!(stream_rate_hz > 0) || !std::isfinite(stream_rate_hz)) {
    return InvalidArgumentError("stream_rate_hz " + FormatDouble(stream_rate_hz) +
                                " is out of range; allowed: a finite number > 0 up to the "
                                "server's limit (by default 1000 Hz)");
  }
  return Set(id, "stream_rate_hz", FormatDouble(stream_rate_hz), timeout);
}

StatusOr<ReplyResult> Client::SetWind(const std::string& id, double north_m_s, double east_m_s,
                                      std::chrono::milliseconds timeout) {
  if (!std::isfinite(north_m_s) || !std::isfinite(east_m_s)) {
    return InvalidArgumentError("wind (" + FormatDouble(north_m_s) + ", " + FormatDouble(east_m_s) +
                                ") m/s: both components must be finite numbers");
  }
  if (std::hypot(north_m_s, east_m_s) > protocol::kMaxWindSpeed_m_s) {
    const std::string bound = std::to_string(static_cast<int>(protocol::kMaxWindSpeed_m_s));
    return InvalidArgumentError("wind (" + FormatDouble(north_m_s) + ", " + FormatDouble(east_m_s) +
                                ") m/s: its speed is above " + bound +
                                " m/s; allowed: a speed of 0 to " + bound + " m/s");
  }
  return Set(id, "wind", FormatDouble(north_m_s) + "," + FormatDouble(east_m_s), timeout);
}

StatusOr<ReplyResult> Client::Reset(const std::string& id, std::chrono::milliseconds timeout) {
  return Call(Request(CommandKind::kReset, id), timeout);
}
StatusOr<ReplyResult> Client::Delete(const std::string& id, std::chrono::milliseconds timeout) {
  return Call(Request(CommandKind::kDelete, id), timeout);
}
StatusOr<ReplyResult> Client::List(std::chrono::milliseconds timeout) {
  return Call(Request(CommandKind::kList, ""), timeout);
}
StatusOr<ReplyResult> Client::GetSession(const std::string& id, std::chrono::milliseconds timeout) {
  return Call(Request(CommandKind::kGet, id), timeout);
}
StatusOr<ReplyResult> Client::Checkpoint(const std::string& id, std::chrono::milliseconds timeout) {
  return Call(Request(CommandKind::kCheckpoint, id), timeout);
}
StatusOr<ReplyResult> Client::Restore(const RestoreRequest& request,
                                      std::chrono::milliseconds timeout) {
  CommandRequest r = Request(CommandKind::kRestore, request.session_id);
  r.restore_run = request.restore_run;
  r.mission_name = request.mission_name;
  r.mission_yaml = request.mission_yaml;
  return Call(r, timeout);
}

StatusOr<ReplyResult> Client::Fire(const std::string& id, const std::string& channel,
                                   std::chrono::milliseconds timeout) {
  CommandRequest r = Request(CommandKind::kFire, id);
  r.pyro_channel = channel;
  return Call(r, timeout);
}

// ---- SensorReader ------------------------------------------------------------------------------

namespace {

// A reader of one session's samples on a stream whose partition holds every session of the
// server (SensorReader, CampaignProgressReader): its own subscriber, destroyed with it.
template <typename IdlSample>
struct OneSessionReader {
  std::shared_ptr<Client::Impl> client;  // keeps the participant
  std::string server_id;
  std::string session_id;
  dds::Subscriber* subscriber = nullptr;
  dds::DataReader* reader = nullptr;
  IdlSample sample;  // reused by every take

  OneSessionReader() = default;
  OneSessionReader(const OneSessionReader&) = delete;
  OneSessionReader& operator=(const OneSessionReader&) = delete;
  ~OneSessionReader() {
    if (!client || !client->participant) return;
    std::lock_guard<std::mutex> lock(client->dds_mutex);
    if (reader) client->participant->DestroyReader(reader);
    if (subscriber) client->participant->DestroySubscriber(subscriber);
  }

  // Opens the reader of session `session` of `owner`'s server on `topic` with `role`'s QoS, with
  // a subscriber of its own in the server's partition.
  void Open(std::shared_ptr<Client::Impl> owner, const std::string& session, dds::Topic* topic,
            transport::Role role) {
    client = std::move(owner);
    server_id = client->options.server_id;
    session_id = session;
    std::lock_guard<std::mutex> lock(client->dds_mutex);
    subscriber = client->participant->CreateSubscriber({std::string(kKeyRoot) + "/" + server_id});
    reader = client->participant->CreateReader(subscriber, topic, transport::ReaderProfile(role));
  }

  // Takes every sample waiting and hands each valid one of this session to `use`; the other
  // sessions' samples of the partition are dropped.
  template <typename Use>
  void TakeEach(Use&& use) {
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (sample.server_id().to_string() != server_id ||
          sample.session_id().to_string() != session_id) {
        continue;
      }
      use(sample);
    }
  }
};

}  // namespace

struct SensorReader::Impl : OneSessionReader<idl::SensorSample> {};

SensorReader::SensorReader() = default;
SensorReader::~SensorReader() = default;
SensorReader::SensorReader(SensorReader&&) noexcept = default;
SensorReader& SensorReader::operator=(SensorReader&&) noexcept = default;
SensorReader::SensorReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

std::vector<SensorReading> SensorReader::Take() {
  std::vector<SensorReading> out;
  if (!impl_ || !impl_->reader) return out;
  impl_->TakeEach([&](const idl::SensorSample& in) {
    SensorReading r;
    r.server_id = impl_->server_id;
    r.session_id = impl_->session_id;
    r.sensor_name = in.sensor_name().to_string();
    r.run = in.run();
    r.seq = in.seq();
    r.sim_time_s = in.sim_time_s();
    r.wall_time_ns = in.wall_time_ns();
    const auto kind = transport::FromIdl(in.kind());
    if (!kind) return;  // a newer server's kind
    r.kind = *kind;
    r.specific_force_m_s2[0] = in.specific_force_x_m_s2();
    r.specific_force_m_s2[1] = in.specific_force_y_m_s2();
    r.specific_force_m_s2[2] = in.specific_force_z_m_s2();
    r.angular_rate_rad_s[0] = in.angular_rate_x_rad_s();
    r.angular_rate_rad_s[1] = in.angular_rate_y_rad_s();
    r.angular_rate_rad_s[2] = in.angular_rate_z_rad_s();
    r.saturated = in.saturated();
    r.pressure_Pa = in.pressure_Pa();
    r.pressure_altitude_m = in.pressure_altitude_m();
    r.fix_time_s = in.fix_time_s();
    r.north_m = in.north_m();
    r.east_m = in.east_m();
    r.altitude_m = in.altitude_m();
    r.v_north_m_s = in.v_north_m_s();
    r.v_east_m_s = in.v_east_m_s();
    r.v_down_m_s = in.v_down_m_s();
    out.push_back(std::move(r));
  });
  return out;
}

namespace {

// Until `reader` has matched a writer, or DEADLINE_EXCEEDED naming the stream and the server.
Status WaitForMatchedWriter(dds::DataReader* reader, const std::string& stream,
                            const std::string& server_id, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (true) {
    dds::SubscriptionMatchedStatus status;
    reader->get_subscription_matched_status(status);
    if (status.current_count > 0) return OkStatus();
    if (Clock::now() >= deadline) {
      return Status(StatusCode::kDeadlineExceeded,
                    "no " + stream + " writer of server '" + server_id + "' matched in time");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace

Status SensorReader::WaitForWriter(std::chrono::milliseconds timeout) {
  if (!impl_ || !impl_->reader) return FailedPreconditionError("the sensor reader is not open");
  return WaitForMatchedWriter(impl_->reader, "sensors", impl_->server_id, timeout);
}

SensorReader Client::OpenSensors(const std::string& session_id) {
  auto impl = std::make_unique<SensorReader::Impl>();
  impl->Open(impl_, session_id, impl_->topics.sensors, transport::Role::kSensors);
  return SensorReader(std::move(impl));
}

// ---- Campaign sessions ------------------------------------------------------------------------

std::optional<RunFinished> ParseRunFinished(const EventSample& event) {
  if (event.kind != EventKind::kRunFinished) return std::nullopt;
  RunFinished r;
  r.ground_time_s = event.sim_time_s;
  r.touchdown_airspeed_m_s = event.airspeed_m_s;
  r.peak_load_factor_g = event.load_factor_g;
  const std::string& m = event.message;
  // key=value pairs separated by single spaces; status= takes the rest of the message.
  bool have_run = false;
  for (std::size_t at = 0; at < m.size();) {
    const std::size_t eq = m.find('=', at);
    if (eq == std::string::npos) return std::nullopt;
    const std::string key = m.substr(at, eq - at);
    if (key == "status") {
      r.status = m.substr(eq + 1);
      break;
    }
    const std::size_t end = std::min(m.find(' ', eq), m.size());
    const std::string value = m.substr(eq + 1, end - eq - 1);
    char* stop = nullptr;
    const double v = std::strtod(value.c_str(), &stop);
    if (value.empty() || *stop != '\0') return std::nullopt;
    if (key == "run") {
      r.run = static_cast<long>(v);
      have_run = true;
    } else if (key == "ground_north_m") {
      r.ground_north_m = v;
    } else if (key == "ground_east_m") {
      r.ground_east_m = v;
    } else if (key == "touchdown_v_down_m_s") {
      r.touchdown_v_down_m_s = v;
    } else if (key == "anomalies") {
      r.anomalies = static_cast<int>(v);
    }  // keys of a newer server: skipped
    at = end + 1;
  }
  if (!have_run) return std::nullopt;
  return r;
}

struct CampaignProgressReader::Impl : OneSessionReader<idl::CampaignProgress> {};

CampaignProgressReader::CampaignProgressReader() = default;
CampaignProgressReader::~CampaignProgressReader() = default;
CampaignProgressReader::CampaignProgressReader(CampaignProgressReader&&) noexcept = default;
CampaignProgressReader& CampaignProgressReader::operator=(CampaignProgressReader&&) noexcept =
    default;
CampaignProgressReader::CampaignProgressReader(std::unique_ptr<Impl> impl)
    : impl_(std::move(impl)) {}

std::vector<CampaignProgressSample> CampaignProgressReader::Take() {
  std::vector<CampaignProgressSample> out;
  if (!impl_ || !impl_->reader) return out;
  impl_->TakeEach([&](const idl::CampaignProgress& in) {
    const auto status = transport::FromIdl(in.status());
    if (!status) return;  // a newer server's status
    CampaignProgressSample p;
    p.server_id = impl_->server_id;
    p.session_id = impl_->session_id;
    p.run = in.run();
    p.seq = in.seq();
    p.wall_time_ns = in.wall_time_ns();
    p.status = *status;
    p.fault_reason = in.fault_reason().to_string();
    p.mission_name = in.mission_name().to_string();
    p.runs_total = in.runs_total();
    p.runs_done = in.runs_done();
    p.runs_not_ok = in.runs_not_ok();
    p.runs_on_ground = in.runs_on_ground();
    p.current_run = in.current_run();
    p.ground_north_mean_m = in.ground_north_mean_m();
    p.ground_north_sigma_m = in.ground_north_sigma_m();
    p.ground_east_mean_m = in.ground_east_mean_m();
    p.ground_east_sigma_m = in.ground_east_sigma_m();
    p.touchdown_airspeed_mean_m_s = in.touchdown_airspeed_mean_m_s();
    p.touchdown_airspeed_sigma_m_s = in.touchdown_airspeed_sigma_m_s();
    p.touchdown_v_down_mean_m_s = in.touchdown_v_down_mean_m_s();
    p.touchdown_v_down_sigma_m_s = in.touchdown_v_down_sigma_m_s();
    p.ellipse_semi_major_m = in.ellipse_semi_major_m();
    p.ellipse_semi_minor_m = in.ellipse_semi_minor_m();
    p.ellipse_orientation_deg = in.ellipse_orientation_deg();
    p.elapsed_wall_s = in.elapsed_wall_s();
    out.push_back(std::move(p));
  });
  return out;
}

Status CampaignProgressReader::WaitForWriter(std::chrono::milliseconds timeout) {
  if (!impl_ || !impl_->reader) return FailedPreconditionError("the progress reader is not open");
  return WaitForMatchedWriter(impl_->reader, "progress", impl_->server_id, timeout);
}

CampaignProgressReader Client::OpenCampaignProgress(const std::string& session_id) {
  auto impl = std::make_unique<CampaignProgressReader::Impl>();
  impl->Open(impl_, session_id, impl_->topics.campaign_progress, transport::Role::kInfo);
  return CampaignProgressReader(std::move(impl));
}

void Client::OnServerLost(std::function<void(const ServerLost&)> on_lost,
                          std::function<void(const std::string&)> on_alive) {
  // A server already seen alive is reported to the new on_alive at once: otherwise a watch set
  // up just after discovery (a race with the Client's thread) would never hear of it. Decided
  // under the lock that SetServerState takes, so the callback runs exactly once either way.
  std::function<void(const std::string&)> alive_now;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->on_lost = std::move(on_lost);
    impl_->on_alive = std::move(on_alive);
    if (impl_->on_alive && impl_->server_state == Impl::ServerState::kAlive) {
      alive_now = impl_->on_alive;
    }
  }
  if (alive_now) alive_now(impl_->options.server_id);
}

bool Client::ServerAlive() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->server_state == Impl::ServerState::kAlive;
}

void SetDdsLogging(DdsLogging level) {
  switch (level) {
    case DdsLogging::kSilent:
      transport::SilenceFastDdsLog();
      return;
    case DdsLogging::kErrors:
      transport::RouteFastDdsLog(transport::StderrDdsLogSink(), transport::DdsLogLevel::kError);
      return;
    case DdsLogging::kWarnings:
      transport::RouteFastDdsLog(transport::StderrDdsLogSink(), transport::DdsLogLevel::kWarning);
      return;
  }
}

}  // namespace parasim::client
