#include "transport/fastdds_log.h"

#include <cstdio>
#include <memory>
#include <string>
#include <utility>

#include <fastdds/dds/log/Log.hpp>

namespace parasim::transport {
namespace {

namespace dds = eprosima::fastdds::dds;

DdsLogLevel FromKind(dds::Log::Kind kind) {
  switch (kind) {
    case dds::Log::Kind::Error:
      return DdsLogLevel::kError;
    case dds::Log::Kind::Warning:
      return DdsLogLevel::kWarning;
    case dds::Log::Kind::Info:
      return DdsLogLevel::kInfo;
  }
  return DdsLogLevel::kError;
}

dds::Log::Kind ToKind(DdsLogLevel level) {
  switch (level) {
    case DdsLogLevel::kError:
      return dds::Log::Kind::Error;
    case DdsLogLevel::kWarning:
      return dds::Log::Kind::Warning;
    case DdsLogLevel::kInfo:
      return dds::Log::Kind::Info;
  }
  return dds::Log::Kind::Error;
}

// Fast DDS warns "INCOMPATIBLE QOS (topic: ...): Different Partitions" for every reader/writer
// pair whose partitions differ. parasim separates sessions by partition, so this is the normal
// case (one line per session per reader), not a QoS problem.
bool IsPartitionMismatch(const dds::Log::Entry& entry, std::string_view category) {
  return entry.kind == dds::Log::Kind::Warning && category == "RTPS_EDP" &&
         entry.message.find("Different Partitions") != std::string::npos;
}

// The shared-memory transport warns "Buffer is being invalidated, segment_size may be
// insufficient" whenever a reader's port ring overflows and the oldest buffer is reclaimed: a
// slow reader of a fast stream (a display of an as-fast-as-possible session) makes the server log
// it thousands of times in seconds. Reliability repairs the lost samples (a keep-last-1 reader
// wants only the newest anyway), and a 4 MiB segment did not stop it, so it is not a warning
// here: it is passed on as info, seen only at kInfo.
bool IsShmBufferReclaimed(const dds::Log::Entry& entry, std::string_view category) {
  return entry.kind == dds::Log::Kind::Warning && category == "RTPS_TRANSPORT_SHM" &&
         entry.message.find("Buffer is being invalidated") != std::string::npos;
}

class SinkConsumer final : public dds::LogConsumer {
 public:
  SinkConsumer(DdsLogSink sink, DdsLogLevel verbosity)
      : sink_(std::move(sink)), verbosity_(verbosity) {}

  void Consume(const dds::Log::Entry& entry) override {
    const char* category = entry.context.category != nullptr ? entry.context.category : "";
    if (IsPartitionMismatch(entry, category)) return;
    if (IsShmBufferReclaimed(entry, category)) {
      if (verbosity_ == DdsLogLevel::kInfo) sink_(DdsLogLevel::kInfo, category, entry.message);
      return;
    }
    sink_(FromKind(entry.kind), category, entry.message);
  }

 private:
  DdsLogSink sink_;
  DdsLogLevel verbosity_;
};

const char* LevelName(DdsLogLevel level) {
  switch (level) {
    case DdsLogLevel::kError:
      return "error";
    case DdsLogLevel::kWarning:
      return "warning";
    case DdsLogLevel::kInfo:
      return "info";
  }
  return "?";
}

}  // namespace

void RouteFastDdsLog(DdsLogSink sink, DdsLogLevel verbosity) {
  dds::Log::ClearConsumers();
  dds::Log::RegisterConsumer(std::make_unique<SinkConsumer>(std::move(sink), verbosity));
  dds::Log::SetVerbosity(ToKind(verbosity));
}

void SilenceFastDdsLog() {
  // With no consumer, entries are dequeued and dropped; errors cannot be filtered by verbosity.
  dds::Log::ClearConsumers();
  dds::Log::SetVerbosity(dds::Log::Kind::Error);
}

DdsLogSink StderrDdsLogSink() {
  return [](DdsLogLevel level, std::string_view category, std::string_view message) {
    std::string line = "fastdds ";
    line.append(LevelName(level)).append(" [").append(category).append("] ").append(message);
    line.push_back('\n');
    std::fwrite(line.data(), 1, line.size(), stderr);
  };
}

void FlushFastDdsLog() { dds::Log::Flush(); }

}  // namespace parasim::transport
