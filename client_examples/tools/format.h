// Text and JSON output shared by parasim-ctl, parasim-monitor and parasim-lockstep: one line per
// sample or reply, human-readable or JSON (one object a line, for scripts and tests). Uses only
// parasim_client.h (no DDS).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "parasim/client/parasim_client.h"

namespace parasim::tools {

/// Builds one JSON object (or array) on a single line. Numbers are written in their shortest
/// round-trip form; NaN and infinities as null. Keys and values are escaped.
class Json {
 public:
  Json& Begin();  // {
  Json& End();    // }
  Json& BeginArray(std::string_view key);
  Json& BeginArray();  // an anonymous array (inside an array)
  Json& EndArray();
  Json& BeginObject(std::string_view key);
  Json& Key(std::string_view key);
  Json& Str(std::string_view key, std::string_view value);
  Json& Num(std::string_view key, double value);
  Json& Int(std::string_view key, std::int64_t value);
  Json& Uint(std::string_view key, std::uint64_t value);
  Json& Bool(std::string_view key, bool value);
  Json& Raw(std::string_view key, std::string_view json);  // an already-built JSON value
  Json& RawElement(std::string_view json);                 // an array element
  const std::string& str() const { return out_; }

  static std::string Quote(std::string_view text);
  static std::string Number(double value);

 private:
  void Separate();
  std::string out_;
  std::vector<bool> first_;  // per open container: no element written yet
};

/// JSON objects of the samples: every field, plus "key" (the key expression) and "stream".
std::string ToJson(const client::StateSample& s);
std::string ToJson(const client::EventSample& s);
std::string ToJson(const client::SessionInfoSample& s);
std::string ToJson(const client::ServerInfoSample& s);
std::string ToJson(const client::CampaignProgressSample& s);
/// {"ok":..,"code":"OK","message":..,"request_id":..,"server_id":..,"session_id":..,
///  "round_trip_us":..,"state":{..} (if any),"sessions":[..]}
std::string ToJson(const client::ReplyResult& r);
/// {"ok":false,"code":"UNAVAILABLE","message":..,"client_error":true}: a failure of the client
/// itself (no server, timeout, bad request), not an answer of the server.
std::string ToJson(const Status& status);

/// One line per sample: key expression, seq, sim time, then the main fields.
std::string ToLine(const client::StateSample& s);
std::string ToLine(const client::EventSample& s);
std::string ToLine(const client::SessionInfoSample& s);
std::string ToLine(const client::ServerInfoSample& s);
std::string ToLine(const client::CampaignProgressSample& s);

/// "drogue OPEN/1 main1 INFLATING/0" (name, status, reefing stage). An INFLATING or OPEN
/// parachute with any canopy field non-zero (an SM2 session's; SM1 leaves them all 0) adds its
/// total angle of attack and pitch: "drogue OPEN/0 alpha=12.3deg pitch=-75.4deg". The sample
/// does not name its model, its values do; SM1 lines stay as they were.
std::string ParachuteSummary(const std::vector<client::ParachuteState>& chutes);

/// `view` with "ESC[K" (erase to the end of the line) before every newline and at its end: a
/// view redrawn from the top of the screen then leaves nothing of a longer earlier line.
std::string ClearingLineEnds(const std::string& view);

/// Exit codes of the programs (docs/clients.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitServerError = 1;  // the server answered with an error code
inline constexpr int kExitUsage = 2;        // bad usage: options, key expression, input file
inline constexpr int kExitNoServer = 3;     // no server, timeout, DDS unavailable

/// The exit code for a failed client call: INVALID_ARGUMENT (the request could not be built)
/// is bad usage, anything else (UNAVAILABLE, DEADLINE_EXCEEDED, INTERNAL) is "no server".
int ExitCodeFor(const Status& client_error);

/// The DDS Security files of a tool (--security-dir DIR): SecurityFilesInDir(DIR), DIR being the
/// flag's value or else $PARASIM_SECURITY_DIR; no files (security off) if neither is set.
SecurityFiles SecurityFilesForTool(const std::string& security_dir_flag);
/// The help text of --security-dir.
inline constexpr char kSecurityDirHelp[] =
    "DDS Security: this client's identity folder (identity_ca.pem, cert.pem, key.pem, "
    "permissions_ca.pem, governance.p7s, permissions.p7s; scripts/make-security-demo.sh DIR makes "
    "DIR/operator, DIR/monitor, DIR/hil); default $PARASIM_SECURITY_DIR, else security off "
    "(docs/security.md)";

}  // namespace parasim::tools
