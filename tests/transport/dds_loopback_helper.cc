// Writer side of dds_loopback_test, run as a separate process by the test.
//
//   dds_loopback_helper DOMAIN SAMPLES SERVER/SESSION...
//
// For each SERVER it creates a publisher in partition parasim/SERVER with one State writer
// (profile parasim.state.writer: reliable, transient-local, keep-last 1), as parasim-server has
// it; each of the SERVER's SESSIONs is an instance of that writer. It writes SAMPLES samples of
// every session (seq 1..SAMPLES, from MakeState), prints "READY" on stdout and then keeps the
// writers alive until its stdin reaches end of file (the test closes the pipe), or for 120 s at
// most. It then tears down cleanly, so no shared-memory segment is left behind.
#include <poll.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <string>
#include <vector>

#include <fastdds/dds/publisher/DataWriter.hpp>

#include "common/key_expr.h"
#include "state_fixture.h"
#include "transport/fastdds_log.h"
#include "transport/participant.h"
#include "transport/qos.h"
#include "transport/topics.h"

namespace {

using parasim::KeyExpr;

// Blocks until stdin is closed (or reads something, which is ignored) or `timeout_ms` passes.
void WaitForStdinClosed(int timeout_ms) {
  char buffer[64];
  while (true) {
    pollfd fd{STDIN_FILENO, POLLIN, 0};
    const int ready = poll(&fd, 1, timeout_ms);
    if (ready <= 0) return;  // timeout or error
    const ssize_t n = read(STDIN_FILENO, buffer, sizeof buffer);
    if (n <= 0) return;  // end of file
  }
}

int Run(int argc, char** argv) {
  namespace transport = parasim::transport;
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s DOMAIN SAMPLES SERVER/SESSION...\n", argv[0]);
    return 2;
  }
  transport::RouteFastDdsLog(transport::StderrDdsLogSink(), transport::DdsLogLevel::kWarning);

  transport::ParticipantOptions options;
  options.domain_id = std::atoi(argv[1]);
  options.profile = transport::kLoopbackParticipantProfile;
  options.name = "dds_loopback_helper";
  const unsigned long long samples = std::strtoull(argv[2], nullptr, 10);

  transport::Participant participant(options);
  const transport::ParasimTopics topics = transport::AddParasimTopics(participant);

  struct Stream {
    std::string server;
    std::string session;
    eprosima::fastdds::dds::DataWriter* writer;
  };
  std::vector<Stream> streams;
  std::map<std::string, eprosima::fastdds::dds::DataWriter*> writers;  // one per server
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    const std::size_t slash = arg.find('/');
    if (slash == std::string::npos) {
      std::fprintf(stderr, "dds_loopback_helper: '%s' is not SERVER/SESSION\n", argv[i]);
      return 2;
    }
    Stream s{arg.substr(0, slash), arg.substr(slash + 1), nullptr};
    const KeyExpr key = parasim::SessionKey(s.server, s.session, parasim::kStateStream).value();
    eprosima::fastdds::dds::DataWriter*& writer = writers[s.server];
    if (writer == nullptr) {
      auto* publisher = participant.CreatePublisher({parasim::WriterPartition(key)});
      writer = participant.CreateWriter(publisher, topics.state,
                                        transport::WriterProfile(transport::Role::kState));
    }
    s.writer = writer;
    streams.push_back(s);
  }

  for (unsigned long long seq = 1; seq <= samples; ++seq) {
    for (const Stream& s : streams) {
      parasim::idl::State state = parasim::transport::testing::MakeState(s.server, s.session, seq);
      if (!s.writer->write(&state)) {
        std::fprintf(stderr, "dds_loopback_helper: write %s/%s seq %llu failed\n", s.server.c_str(),
                     s.session.c_str(), seq);
        return 1;
      }
    }
  }

  // READY once every sample has reached the network.
  for (const auto& [server, writer] : writers) {
    writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 200000000));
  }
  std::printf("READY\n");
  std::fflush(stdout);
  WaitForStdinClosed(120000);
  return 0;  // participant's destructor tears everything down
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const int rc = Run(argc, argv);
    parasim::transport::FlushFastDdsLog();
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_loopback_helper: %s\n", e.what());
    return 1;
  }
}
