// Fast DDS' own log output. By default Fast DDS prints warnings and errors to stdout/stderr with
// ANSI colour codes from its logging thread; a server routes them into its own log instead.
#pragma once

#include <functional>
#include <string_view>

namespace parasim::transport {

enum class DdsLogLevel { kError, kWarning, kInfo };

/// Receives one Fast DDS log entry: its level, its category (e.g. "RTPS_TRANSPORT_SHM",
/// "XMLPARSER") and the message text, without colour codes. Called on Fast DDS' logging thread:
/// it must be thread-safe and must not call back into Fast DDS.
using DdsLogSink =
    std::function<void(DdsLogLevel level, std::string_view category, std::string_view message)>;

/// Replaces every Fast DDS log consumer by `sink` and lets entries up to `verbosity` through
/// (kError: errors only; kWarning: errors and warnings; kInfo: everything the library was built
/// to log). The warning "INCOMPATIBLE QOS ...: Different Partitions" is dropped: partitions are
/// how parasim separates sessions, so every reader logs it once per session it does not want.
/// The shared-memory warning "Buffer is being invalidated" (a slow reader's port ring overflowed;
/// reliability repairs it) is passed on as kInfo, so only a kInfo verbosity shows it.
/// Safe to call again; the last call wins.
void RouteFastDdsLog(DdsLogSink sink, DdsLogLevel verbosity = DdsLogLevel::kWarning);

/// Drops every Fast DDS log entry.
void SilenceFastDdsLog();

/// A sink that writes "fastdds <level> [<category>] <message>" lines to stderr, without colours.
DdsLogSink StderrDdsLogSink();

/// Waits until every entry queued so far has reached the sink.
void FlushFastDdsLog();

}  // namespace parasim::transport
