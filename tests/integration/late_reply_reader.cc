// A client whose reply reader comes late, run as a separate process by server_resources_test:
// with raw DDS it writes one LIST while it has no reply reader at all, waits DELAY_MS, and only
// then creates its reply reader, as a peer would whose reader the server's reply writer matches
// seconds after the server took its command (discovery matches each side on its own; with DDS
// Security, on a loaded machine, the gap can be seconds). It prints every reply addressed to it
// within 20 s of the reader, one a line, and then the count:
//   REPLY <request_id> <code>
//   REPLIES <n>
//
//   late_reply_reader DOMAIN SERVER_ID CLIENT_ID DELAY_MS
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <thread>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "parasim.h"  // generated from idl/parasim.idl

#include "common/key_expr.h"
#include "transport/fastdds_log.h"
#include "transport/participant.h"
#include "transport/qos.h"
#include "transport/topics.h"

namespace {

namespace dds = eprosima::fastdds::dds;
namespace transport = parasim::transport;
namespace idl = parasim::idl;

int Run(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s DOMAIN SERVER_ID CLIENT_ID DELAY_MS\n", argv[0]);
    return 2;
  }
  transport::RouteFastDdsLog(transport::StderrDdsLogSink(), transport::DdsLogLevel::kError);
  transport::ParticipantOptions options;
  options.domain_id = std::atoi(argv[1]);
  options.profile = transport::kLoopbackParticipantProfile;
  options.name = "late_reply_reader";
  const std::string server_id = argv[2], client_id = argv[3];
  const int delay_ms = std::atoi(argv[4]);

  transport::Participant participant(options);
  const transport::ParasimTopics topics = transport::AddParasimTopics(participant);
  const std::vector<std::string> partitions = {std::string(parasim::kKeyRoot) + "/" + server_id};
  dds::Publisher* publisher = participant.CreatePublisher(partitions);
  dds::DataWriter* commands = participant.CreateWriter(
      publisher, topics.command, transport::WriterProfile(transport::Role::kCommand));
  const auto matched_by = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  dds::PublicationMatchedStatus pub;
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    commands->get_publication_matched_status(pub);
  } while (pub.current_count < 1 && std::chrono::steady_clock::now() < matched_by);
  if (pub.current_count < 1) {
    std::fprintf(stderr, "late_reply_reader: no server's command reader within 20 s\n");
    return 1;
  }
  idl::Command c;
  c.request_id(client_id + "-list");
  c.client_id(client_id);
  c.server_id(server_id);
  c.kind(idl::LIST);
  if (!commands->write(&c)) {
    std::fprintf(stderr, "late_reply_reader: the LIST was not written\n");
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));

  dds::Subscriber* subscriber = participant.CreateSubscriber(partitions);
  dds::DataReader* replies = participant.CreateReader(
      subscriber, topics.reply, transport::ReaderProfile(transport::Role::kReply));
  int count = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < until) {
    idl::Reply r;
    dds::SampleInfo info;
    if (replies->take_next_sample(&r, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || r.client_id().to_string() != client_id) continue;
      std::printf("REPLY %s %d\n", r.request_id().c_str(), static_cast<int>(r.code()));
      std::fflush(stdout);
      ++count;
      continue;
    }
    // One reply is owed; a little longer shows a duplicate, should there be one.
    if (count > 0 && std::chrono::steady_clock::now() > until - std::chrono::seconds(18)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::printf("REPLIES %d\n", count);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "late_reply_reader: %s\n", e.what());
    return 1;
  }
}
