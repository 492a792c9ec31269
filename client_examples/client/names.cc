// Enumerator names, key expressions of samples and the default client id: the parts of the
// public API that need no DDS.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <string>

#include "parasim/client/parasim_client.h"

namespace parasim::client {

const char* ToString(ParachuteStatus value) {
  const char* name = protocol::IdlName(value);
  return name ? name : "UNKNOWN";
}

const char* ToString(ClockMode value) {
  const char* name = protocol::IdlName(value);
  return name ? name : "UNKNOWN";
}

const char* ToString(SessionStatus value) {
  const char* name = protocol::IdlName(value);
  return name ? name : "UNKNOWN";
}

const char* ToString(EventKind value) {
  const char* name = protocol::IdlName(value);
  return name ? name : "UNKNOWN";
}

const char* ToString(CommandKind value) {
  const char* name = protocol::IdlName(value);
  return name ? name : "UNKNOWN";
}

const char* ToString(UntilKind value) {
  const char* name = protocol::IdlName(value);
  return name ? name : "UNKNOWN";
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

std::string SensorReading::key_expr() const {
  return SessionKeyText(server_id, session_id, "sensors") + "/" + sensor_name;
}
std::string CampaignProgressSample::key_expr() const {
  return SessionKeyText(server_id, session_id, "progress");
}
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
