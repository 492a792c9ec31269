// A client that floods a server with commands, run as a separate process by
// server_resources_test: it writes COUNT commands of KIND back to back with raw DDS (no client
// library, no waiting for replies, as a careless or hostile peer would), then collects the
// replies addressed to it for up to 60 s and prints
//   SENT <n> REPLIES <n> UNIQUE <n> DUPLICATES <n> RETRIES <n> CODES <code>=<n>...
// With kind `health` it sends nothing and prints the server's next ServerHealth sample:
//   HEALTH sessions <n> done <n> refused <n> rss <bytes> publishers <n>
// With kind `malformed` it first writes COUNT payloads that are no Command at all (a bad CDR
// encapsulation, a sample cut short, as a buggy or hostile peer might), then one LIST, and
// prints the replies as above: the LIST must be answered.
// With kind `misaddressed OTHER_ID` its writer and reader sit in the partitions of both servers,
// SERVER_ID's and OTHER_ID's, so that each server receives every command: it writes COUNT
// commands addressed to SERVER_ID that no server can run (a number that is not finite), then
// a LIST to each server, and prints every reply it gets until both LISTs are answered, one a line:
//   REPLY <server_id> <request_id> <code>
// A server answers in the order it takes the commands, so once its LIST is answered, any reply
// it gave to the commands before has arrived.
//
// With kind `silent SECONDS` its reply reader never reads: reliable, keep-all with room for 16
// replies, so that once those are held it acknowledges nothing more (a client hung in its
// reply handler, or a hostile one). It writes COUNT LISTs, holds the reader for SECONDS and
// prints SILENT <sent> HELD <replies held>.
//
//   command_flood DOMAIN SERVER_ID CLIENT_ID COUNT [list|get SESSION|health|malformed|
//                                                   misaddressed OTHER_ID|silent SECONDS]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "parasim.h"  // generated from idl/parasim.idl
#include "parasimPubSubTypes.h"

#include "common/key_expr.h"
#include "transport/fastdds_log.h"
#include "transport/participant.h"
#include "transport/qos.h"
#include "transport/topics.h"

namespace {

namespace dds = eprosima::fastdds::dds;
namespace transport = parasim::transport;
namespace idl = parasim::idl;
using eprosima::fastrtps::rtps::SerializedPayload_t;

// The command topic's type name with a type support that writes the bytes it is given
// (std::vector<uint8_t>) as the payload, encapsulation included: what no generated type support
// would write. DDS matches it with the server's reader by name (parasim announces no type
// objects, transport/participant.cc).
class RawCommandType : public dds::TopicDataType {
 public:
  RawCommandType() {
    setName("parasim::idl::Command");
    m_typeSize = 4096;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const auto& bytes = *static_cast<const std::vector<uint8_t>*>(data);
    if (bytes.size() > payload->max_size) return false;
    std::copy(bytes.begin(), bytes.end(), payload->data);
    payload->length = static_cast<uint32_t>(bytes.size());
    payload->encapsulation = CDR_LE;
    return true;
  }
  bool deserialize(SerializedPayload_t* /*payload*/, void* /*data*/) override { return false; }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return
        [data] { return static_cast<uint32_t>(static_cast<std::vector<uint8_t>*>(data)->size()); };
  }
  void* createData() override { return new std::vector<uint8_t>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<uint8_t>*>(data); }
  bool getKey(void* /*data*/, eprosima::fastrtps::rtps::InstanceHandle_t* /*handle*/,
              bool /*force_md5*/) override {
    return false;
  }
};

// A LIST as the generated type support serializes it.
std::vector<uint8_t> ListPayload(const std::string& server_id, const std::string& client_id,
                                 const std::string& request_id) {
  idl::Command c;
  c.request_id(request_id);
  c.client_id(client_id);
  c.server_id(server_id);
  c.kind(idl::LIST);
  idl::CommandPubSubType type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&c)());
  type.serialize(&c, &payload);
  return std::vector<uint8_t>(payload.data, payload.data + payload.length);
}

int Run(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s DOMAIN SERVER_ID CLIENT_ID COUNT [list|get SESSION]\n",
                 argv[0]);
    return 2;
  }
  transport::RouteFastDdsLog(transport::StderrDdsLogSink(), transport::DdsLogLevel::kError);
  transport::ParticipantOptions options;
  options.domain_id = std::atoi(argv[1]);
  options.profile = transport::kLoopbackParticipantProfile;
  options.name = "command_flood";
  const std::string server_id = argv[2], client_id = argv[3];
  const long count = std::atol(argv[4]);
  const std::string kind = argc > 5 ? argv[5] : "list";
  const std::string session = argc > 6 ? argv[6] : "";

  transport::Participant participant(options);
  // Malformed: the command topic with the raw type, registered first (AddParasimTopics then
  // finds the type name taken and keeps it for the command topic).
  if (kind == "malformed")
    participant.AddTopic("parasim_command", std::make_unique<RawCommandType>());
  const transport::ParasimTopics topics = transport::AddParasimTopics(participant);
  const std::string partition = std::string(parasim::kKeyRoot) + "/" + server_id;
  std::vector<std::string> partitions = {partition};
  const std::string other_id = kind == "misaddressed" ? session : "";
  if (!other_id.empty()) partitions.push_back(std::string(parasim::kKeyRoot) + "/" + other_id);
  dds::Subscriber* subscriber = participant.CreateSubscriber(partitions);
  dds::DataReader* replies = participant.CreateReader(
      subscriber, topics.reply, transport::ReaderProfile(transport::Role::kReply),
      [&kind](dds::DataReaderQos& qos) {
        // Keep every reply of the burst until it is counted; silent: room for 16, never read.
        qos.history().kind = dds::KEEP_ALL_HISTORY_QOS;
        const int32_t room = kind == "silent" ? 16 : 0;
        qos.resource_limits().max_samples = room;
        qos.resource_limits().max_samples_per_instance = room;
        if (room > 0) qos.resource_limits().allocated_samples = room;
      });
  dds::Publisher* publisher = participant.CreatePublisher(partitions);
  dds::DataWriter* commands = participant.CreateWriter(
      publisher, topics.command, transport::WriterProfile(transport::Role::kCommand));

  // Both matched with the server before the first write (the topics are volatile).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    dds::PublicationMatchedStatus pub;
    dds::SubscriptionMatchedStatus sub;
    commands->get_publication_matched_status(pub);
    replies->get_subscription_matched_status(sub);
    const int servers = static_cast<int>(partitions.size());
    if (pub.current_count >= servers && sub.current_count >= servers) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  if (kind == "health") {
    dds::DataReader* health = participant.CreateReader(
        subscriber, topics.health, transport::ReaderProfile(transport::Role::kInfo));
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    uint64_t first_seq = 0;
    while (std::chrono::steady_clock::now() < until) {
      idl::ServerHealth h;
      dds::SampleInfo info;
      if (health->take_next_sample(&h, &info) == ReturnCode_t::RETCODE_OK && info.valid_data) {
        // The durable one may be up to a second old: wait for the next.
        if (first_seq == 0) {
          first_seq = h.seq();
          continue;
        }
        std::printf("HEALTH sessions %u done %llu refused %llu rss %llu publishers %u\n",
                    h.session_count(), static_cast<unsigned long long>(h.commands_done()),
                    static_cast<unsigned long long>(h.commands_refused()),
                    static_cast<unsigned long long>(h.resident_bytes()), h.session_publishers());
        std::fflush(stdout);
        return 0;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::fprintf(stderr, "command_flood: no ServerHealth within 10 s\n");
    return 1;
  }

  if (kind == "misaddressed") {
    auto command = [&](const std::string& to, const std::string& request_id, double time_scale) {
      idl::Command c;
      c.request_id(request_id);
      c.client_id(client_id);
      c.server_id(to);
      c.kind(idl::LIST);
      c.time_scale(time_scale);
      if (!commands->write(&c))
        std::fprintf(stderr, "command_flood: %s not written\n", request_id.c_str());
    };
    for (long i = 0; i < count; ++i) {
      command(server_id, client_id + "-bad-" + std::to_string(i), std::nan(""));
    }
    command(server_id, client_id + "-list-" + server_id, 0);
    command(other_id, client_id + "-list-" + other_id, 0);
    std::set<std::string> lists;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (lists.size() < 2 && std::chrono::steady_clock::now() < until) {
      idl::Reply reply;
      dds::SampleInfo info;
      bool any = false;
      while (replies->take_next_sample(&reply, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data || reply.client_id().to_string() != client_id) continue;
        any = true;
        const std::string request = reply.request_id().to_string();
        if (request.find("-list-") != std::string::npos) lists.insert(request);
        std::printf("REPLY %s %s %d\n", reply.server_id().c_str(), request.c_str(),
                    static_cast<int>(reply.code()));
      }
      if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::fflush(stdout);
    return lists.size() == 2 ? 0 : 1;
  }

  if (kind == "silent") {
    long sent = 0;
    for (long i = 0; i < count; ++i) {
      idl::Command c;
      c.request_id(client_id + "-" + std::to_string(i));
      c.client_id(client_id);
      c.server_id(server_id);
      c.kind(idl::LIST);
      for (int attempt = 0; attempt < 100; ++attempt) {  // flow control, as below
        if (commands->write(&c)) {
          ++sent;
          break;
        }
        (void)commands->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
      }
    }
    std::printf("WRITTEN %ld\n", sent);
    std::fflush(stdout);
    std::this_thread::sleep_for(std::chrono::seconds(std::atoi(session.c_str())));
    // Counted without taking.
    const uint64_t held = replies->get_unread_count();
    std::printf("SILENT %ld HELD %llu\n", sent, static_cast<unsigned long long>(held));
    std::fflush(stdout);
    return 0;
  }

  long sent = 0, retries = 0;
  if (kind == "malformed") {
    std::vector<uint8_t> valid = ListPayload(server_id, client_id, client_id + "-list");
    std::vector<std::vector<uint8_t>> bad;
    for (long i = 0; i < count; ++i) {
      std::vector<uint8_t> b = valid;
      if (i % 2 == 0) {
        b[0] = 0x01;  // the first byte of the encapsulation must be 0
      } else {
        b.resize(b.size() / 2);  // cut short in the middle of the strings
      }
      bad.push_back(b);
    }
    for (std::vector<uint8_t>& b : bad) {
      if (commands->write(&b)) std::printf("WROTE %zu bytes\n", b.size());
    }
    (void)commands->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
    if (commands->write(&valid)) ++sent;
  }
  for (long i = 0; kind != "malformed" && i < count; ++i) {
    idl::Command c;
    c.request_id(client_id + "-" + std::to_string(i));
    c.client_id(client_id);
    c.server_id(server_id);
    c.kind(kind == "get" ? idl::GET : idl::LIST);
    c.session_id(session);
    // A full queue (flow control) makes write give up after its blocking time: wait for the
    // server's acknowledgements and retry, as the client library does; the retries are counted.
    for (int attempt = 0; attempt < 100; ++attempt) {
      if (commands->write(&c)) {
        ++sent;
        break;
      }
      ++retries;
      (void)commands->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
    }
  }

  std::set<std::string> seen;
  long total = 0, duplicates = 0;
  std::map<int, long> codes;
  const auto collect_until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (static_cast<long>(seen.size()) < sent &&
         std::chrono::steady_clock::now() < collect_until) {
    idl::Reply reply;
    dds::SampleInfo info;
    bool any = false;
    while (replies->take_next_sample(&reply, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || reply.client_id().to_string() != client_id) continue;
      any = true;
      ++total;
      ++codes[static_cast<int>(reply.code())];
      if (!seen.insert(reply.request_id().to_string()).second) ++duplicates;
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::printf("SENT %ld REPLIES %ld UNIQUE %zu DUPLICATES %ld RETRIES %ld CODES", sent, total,
              seen.size(), duplicates, retries);
  for (const auto& [code, n] : codes) std::printf(" %d=%ld", code, n);
  std::printf("\n");
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const int rc = Run(argc, argv);
    transport::FlushFastDdsLog();
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "command_flood: %s\n", e.what());
    return 1;
  }
}
