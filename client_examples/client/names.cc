// Enumerator names, key expressions of samples and the default client id: the parts of the
// public API that need no DDS.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <string>

#include "client/parasim_client.h"

namespace parasim::client {

const char* ToString(ParachuteStatus value) {
  switch (value) {
    case ParachuteStatus::kStowed:
      return "STOWED";
    case ParachuteStatus::kInflating:
      return "INFLATING";
    case ParachuteStatus::kOpen:
      return "OPEN";
    case ParachuteStatus::kReleased:
      return "RELEASED";
  }
  return "UNKNOWN";
}

const char* ToString(ClockMode value) {
  switch (value) {
    case ClockMode::kRealTime:
      return "REAL_TIME";
    case ClockMode::kAsFastAsPossible:
      return "AS_FAST_AS_POSSIBLE";
    case ClockMode::kLockstep:
      return "LOCKSTEP";
  }
  return "UNKNOWN";
}

const char* ToString(SessionStatus value) {
  switch (value) {
    case SessionStatus::kCreated:
      return "CREATED";
    case SessionStatus::kRunning:
      return "RUNNING";
    case SessionStatus::kPaused:
      return "PAUSED";
    case SessionStatus::kFinished:
      return "FINISHED";
    case SessionStatus::kFaulted:
      return "FAULTED";
  }
  return "UNKNOWN";
}

const char* ToString(EventKind value) {
  switch (value) {
    case EventKind::kTimelineEvent:
      return "TIMELINE_EVENT";
    case EventKind::kParachuteDeployed:
      return "PARACHUTE_DEPLOYED";
    case EventKind::kParachuteLineStretch:
      return "PARACHUTE_LINE_STRETCH";
    case EventKind::kParachuteInflated:
      return "PARACHUTE_INFLATED";
    case EventKind::kParachuteDisreefed:
      return "PARACHUTE_DISREEFED";
    case EventKind::kParachuteReleased:
      return "PARACHUTE_RELEASED";
    case EventKind::kBridleCut:
      return "BRIDLE_CUT";
    case EventKind::kPeakLoad:
      return "PEAK_LOAD";
    case EventKind::kTouchdown:
      return "TOUCHDOWN";
    case EventKind::kSessionStatusChanged:
      return "SESSION_STATUS_CHANGED";
    case EventKind::kSessionFault:
      return "SESSION_FAULT";
    case EventKind::kCommandApplied:
      return "COMMAND_APPLIED";
  }
  return "UNKNOWN";
}

const char* ToString(CommandKind value) {
  switch (value) {
    case CommandKind::kCreate:
      return "CREATE";
    case CommandKind::kStart:
      return "START";
    case CommandKind::kPause:
      return "PAUSE";
    case CommandKind::kResume:
      return "RESUME";
    case CommandKind::kStep:
      return "STEP";
    case CommandKind::kRunUntil:
      return "RUN_UNTIL";
    case CommandKind::kDeploy:
      return "DEPLOY";
    case CommandKind::kDisreef:
      return "DISREEF";
    case CommandKind::kRelease:
      return "RELEASE";
    case CommandKind::kCutBridle:
      return "CUT_BRIDLE";
    case CommandKind::kSet:
      return "SET";
    case CommandKind::kReset:
      return "RESET";
    case CommandKind::kDelete:
      return "DELETE";
    case CommandKind::kList:
      return "LIST";
    case CommandKind::kGet:
      return "GET";
  }
  return "UNKNOWN";
}

const char* ToString(UntilKind value) {
  switch (value) {
    case UntilKind::kSimTime:
      return "UNTIL_SIM_TIME";
    case UntilKind::kAltitude:
      return "UNTIL_ALTITUDE";
    case UntilKind::kEvent:
      return "UNTIL_EVENT";
  }
  return "UNKNOWN";
}

const char* ToString(Stream value) {
  switch (value) {
    case Stream::kState:
      return "state";
    case Stream::kEvents:
      return "events";
    case Stream::kInfo:
      return "info";
    case Stream::kServerInfo:
      return "server";
  }
  return "unknown";
}

std::optional<ClockMode> ParseClockMode(std::string_view text) {
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "realtime" || lower == "real_time" || lower == "real-time") {
    return ClockMode::kRealTime;
  }
  if (lower == "afap" || lower == "as_fast_as_possible" || lower == "as-fast-as-possible") {
    return ClockMode::kAsFastAsPossible;
  }
  if (lower == "lockstep") return ClockMode::kLockstep;
  return std::nullopt;
}

namespace {

std::string SessionKeyText(const std::string& server, const std::string& session,
                           const char* stream) {
  return "parasim/" + server + "/" + session + "/" + stream;
}

}  // namespace

std::string StateSample::key_expr() const { return SessionKeyText(server_id, session_id, "state"); }
std::string EventSample::key_expr() const {
  return SessionKeyText(server_id, session_id, "events");
}
std::string SessionInfoSample::key_expr() const {
  return SessionKeyText(server_id, session_id, "info");
}
std::string ServerInfoSample::key_expr() const { return "parasim/" + server_id + "/server"; }

std::string DefaultClientId(std::string_view prefix) {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  std::string id(prefix);
  id += "-";
  id += host[0] != '\0' ? host : "host";
  // Host names may hold characters a key level may not (and be long): keep the pid whole.
  const std::string pid = "-" + std::to_string(static_cast<long>(getpid()));
  for (char& c : id) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
    if (!ok) c = '-';
  }
  if (id.size() + pid.size() > kMaxClientIdLength) id.resize(kMaxClientIdLength - pid.size());
  return id + pid;
}

}  // namespace parasim::client
