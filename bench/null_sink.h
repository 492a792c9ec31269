// A session-manager sink that drops everything: for benchmarks that measure the engine and the
// scheduler in-process, without the transport.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "session/session_manager.h"

namespace parasim::bench {

struct NullSink : session::ManagerSink {
  void OnState(const std::string&, uint32_t, const std::vector<std::string>&, const sim::Sample&,
               uint64_t, int64_t) override {}
  void OnEvent(const session::SessionInfoView&, const session::SessionEvent&, int64_t) override {}
  void OnInfo(const session::SessionInfoView&, int64_t) override {}
  void OnDeleted(const std::string&, int64_t) override {}
};

}  // namespace parasim::bench
