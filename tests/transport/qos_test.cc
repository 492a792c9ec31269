// The QoS XML parses into the values docs/transport.md promises, and Fast DDS' log is routed.
#include "transport/qos.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <string>
#include <vector>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <gtest/gtest.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "test_utilities/test_domain.h"
#include "transport/dds_error.h"
#include "transport/fastdds_log.h"
#include "transport/participant.h"

namespace parasim::transport {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

int TestDomain() { return parasim::testing::ClaimTestDomain(); }

struct Expected {
  Role role;
  fdds::ReliabilityQosPolicyKind reliability;
  fdds::DurabilityQosPolicyKind durability;
  int depth;                            // keep-last depth; 0: keep-all
  int max_instances = 0;                // 0: no instance limit
  int max_samples = 0;                  // keep-all: the bounded queue
  bool reader_keep_all = false;         // a keep-last writer, a keep-all reader of max_samples
  bool writer_transient_local = false;  // the writer TRANSIENT_LOCAL, the reader `durability`
};

const Expected kExpected[] = {
    {Role::kState, fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS, 1},
    {Role::kEvents, fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS, 32},
    {Role::kInfo, fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS, 1},
    // Commands: a keyless, bounded keep-all queue with flow control (see the QoS file).
    {Role::kCommand, fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 0, 1, 256},
    // Replies: keyless, the writer keeps the last 4096 (never blocks), readers keep all of them;
    // the writer transient-local so that it never drops a reply on acknowledgement (a Fast DDS
    // 2.9 deadlock, docs/transport.md), the readers volatile (no reply older than the client).
    {Role::kReply, fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 4096, 1, 4096,
     true, true},
};

class QosTest : public ::testing::Test {
 protected:
  void SetUp() override {
    RouteFastDdsLog(StderrDdsLogSink(), DdsLogLevel::kWarning);
    ParticipantOptions options;
    options.domain_id = TestDomain();
    options.profile = kLoopbackParticipantProfile;
    participant_ = std::make_unique<Participant>(options);
  }
  std::unique_ptr<Participant> participant_;
};

TEST_F(QosTest, ProfileNamesFollowTheRole) {
  EXPECT_EQ(WriterProfile(Role::kState), "parasim.state.writer");
  EXPECT_EQ(ReaderProfile(Role::kReply), "parasim.reply.reader");
  EXPECT_EQ(ReaderProfile(Role::kInfo), "parasim.info.reader");
}

TEST_F(QosTest, WriterAndReaderProfilesHaveTheDocumentedValues) {
  fdds::Publisher* publisher = participant_->CreatePublisher({"parasim/qos_test"});
  fdds::Subscriber* subscriber = participant_->CreateSubscriber({"parasim/qos_test"});
  for (const Expected& e : kExpected) {
    SCOPED_TRACE(RoleName(e.role));
    fdds::DataWriterQos w;
    ASSERT_EQ(publisher->get_datawriter_qos_from_profile(WriterProfile(e.role), w),
              ReturnCode_t::RETCODE_OK);
    EXPECT_EQ(w.reliability().kind, e.reliability);
    EXPECT_EQ(w.durability().kind,
              e.writer_transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : e.durability);
    if (e.depth > 0) {
      EXPECT_EQ(w.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
      EXPECT_EQ(w.history().depth, e.depth);
      EXPECT_EQ(w.resource_limits().max_samples_per_instance, e.depth);
    } else {
      EXPECT_EQ(w.history().kind, fdds::KEEP_ALL_HISTORY_QOS);
      EXPECT_EQ(w.resource_limits().max_samples, e.max_samples);
    }
    EXPECT_EQ(w.resource_limits().max_instances, e.max_instances);
    // Late joiners are repaired within about 100 ms instead of Fast DDS' default 3 s; commands
    // and replies are acknowledged every 10 ms, so that a fast lockstep client never fills its
    // queue and no reply is overwritten before it arrives, and a full command queue fails a
    // write after 5 ms (the client then waits for the acknowledgements and writes again).
    const bool request_reply = e.role == Role::kCommand || e.role == Role::kReply;
    EXPECT_EQ(w.reliable_writer_qos().times.heartbeatPeriod.seconds, 0);
    EXPECT_EQ(w.reliable_writer_qos().times.heartbeatPeriod.nanosec,
              request_reply ? 10000000u : 100000000u);
    // The state stream keeps one sample: a heartbeat in each sample's datagram would only make
    // every reader send an acknowledgement back per sample.
    EXPECT_EQ(w.reliable_writer_qos().disable_heartbeat_piggyback, e.role == Role::kState);
    if (e.role == Role::kCommand) {
      EXPECT_EQ(w.reliability().max_blocking_time.seconds, 0);
      EXPECT_EQ(w.reliability().max_blocking_time.nanosec, 5000000u);
    }

    fdds::DataReaderQos r;
    ASSERT_EQ(subscriber->get_datareader_qos_from_profile(ReaderProfile(e.role), r),
              ReturnCode_t::RETCODE_OK);
    EXPECT_EQ(r.reliability().kind, e.reliability);
    EXPECT_EQ(r.durability().kind, e.durability);
    if (e.depth > 0 && !e.reader_keep_all) {
      EXPECT_EQ(r.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
      EXPECT_EQ(r.history().depth, e.depth);
    } else {
      EXPECT_EQ(r.history().kind, fdds::KEEP_ALL_HISTORY_QOS);
      EXPECT_EQ(r.resource_limits().max_samples, e.max_samples);
    }
    EXPECT_EQ(r.resource_limits().max_instances, e.max_instances);
  }
  fdds::DataReaderQos best_effort;
  ASSERT_EQ(subscriber->get_datareader_qos_from_profile(kStateReaderBestEffortProfile, best_effort),
            ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(best_effort.reliability().kind, fdds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(best_effort.durability().kind, fdds::VOLATILE_DURABILITY_QOS);
}

TEST_F(QosTest, LoopbackParticipantStaysOnTheHost) {
  fdds::DomainParticipantQos qos;
  ASSERT_EQ(fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
                kLoopbackParticipantProfile, qos),
            ReturnCode_t::RETCODE_OK);
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  // UDPv4 on 127.0.0.1 only: no shared memory, which delayed discovery of short-lived clients
  // by seconds (config/qos/parasim_qos.xml says why).
  ASSERT_EQ(qos.transport().user_transports.size(), 1u);
  auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      qos.transport().user_transports[0]);
  ASSERT_NE(udp, nullptr);
  EXPECT_EQ(udp->interfaceWhiteList, std::vector<std::string>{"127.0.0.1"});
  for (const auto& transport : qos.transport().user_transports) {
    EXPECT_EQ(
        std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(transport),
        nullptr);
  }
  const auto& peers = qos.wire_protocol().builtin.initialPeersList;
  ASSERT_EQ(peers.size(), 1u);
  EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::ip_to_string(*peers.begin()), "127.0.0.1");
}

TEST_F(QosTest, UnknownProfileNamesTheCall) {
  fdds::Publisher* publisher = participant_->CreatePublisher({"parasim/qos_test"});
  try {
    participant_->CreateWriter(publisher, nullptr, "parasim.nope.writer");
    FAIL() << "no exception";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("CreateWriter"), std::string::npos) << e.what();
  }
  ParticipantOptions options;
  options.domain_id = TestDomain();
  options.profile = "parasim.nope";
  try {
    Participant p(options);
    FAIL() << "no exception";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("get_participant_qos_from_profile('parasim.nope')"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(participant_->CreatePublisher({}), DdsError);
}

// The shared-memory transport's "Buffer is being invalidated" warning (a slow reader's ring
// overflowed; reliability repairs it) reaches the sink only at kInfo, as info; any other warning
// of that category stays a warning.
TEST_F(QosTest, SharedMemoryBufferReclaimedIsInfoNotWarning) {
  for (const DdsLogLevel verbosity : {DdsLogLevel::kWarning, DdsLogLevel::kInfo}) {
    std::mutex mutex;
    std::vector<std::pair<DdsLogLevel, std::string>> lines;
    RouteFastDdsLog(
        [&](DdsLogLevel level, std::string_view, std::string_view message) {
          std::lock_guard<std::mutex> lock(mutex);
          lines.emplace_back(level, std::string(message));
        },
        verbosity);
    EPROSIMA_LOG_WARNING(RTPS_TRANSPORT_SHM,
                         "Buffer is being invalidated, segment_size may be insufficient");
    EPROSIMA_LOG_WARNING(RTPS_TRANSPORT_SHM, "some other shared-memory trouble");
    FlushFastDdsLog();
    RouteFastDdsLog(StderrDdsLogSink(), DdsLogLevel::kWarning);
    std::lock_guard<std::mutex> lock(mutex);
    int reclaimed = 0, other = 0;
    for (const auto& [level, message] : lines) {
      if (message.find("Buffer is being invalidated") != std::string::npos) {
        ++reclaimed;
        EXPECT_EQ(level, DdsLogLevel::kInfo);
      } else if (message.find("some other") != std::string::npos) {
        ++other;
        EXPECT_EQ(level, DdsLogLevel::kWarning);
      }
    }
    EXPECT_EQ(reclaimed, verbosity == DdsLogLevel::kInfo ? 1 : 0);
    EXPECT_EQ(other, 1);
  }
}

TEST_F(QosTest, BrokenXmlThrowsAndFastDdsLogIsRoutedWithoutColours) {
  std::mutex mutex;
  std::vector<std::string> lines;
  RouteFastDdsLog(
      [&](DdsLogLevel, std::string_view category, std::string_view message) {
        std::lock_guard<std::mutex> lock(mutex);
        lines.push_back(std::string(category) + ": " + std::string(message));
      },
      DdsLogLevel::kWarning);
  const std::string path =
      ::testing::TempDir() + "parasim_broken_qos_" + std::to_string(getpid()) + ".xml";
  {
    std::ofstream out(path);
    out << "<dds><profiles><data_writer profile_name=\"x\"><qos><reliability><kind>SOMETIMES"
           "</kind></reliability></qos></data_writer></profiles></dds>\n";
  }
  EXPECT_THROW(LoadQosProfiles(path), DdsError);
  FlushFastDdsLog();
  std::remove(path.c_str());
  RouteFastDdsLog(StderrDdsLogSink(), DdsLogLevel::kWarning);

  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_FALSE(lines.empty()) << "Fast DDS logged nothing about the broken file";
  for (const std::string& line : lines) {
    EXPECT_EQ(line.find('\x1b'), std::string::npos) << line;
  }
  EXPECT_THROW(LoadQosProfiles("/nonexistent/parasim_qos.xml"), DdsError);
}

}  // namespace
}  // namespace parasim::transport
