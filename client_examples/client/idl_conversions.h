// Conversions between the generated IDL types (parasim.h, fastddsgen) and the plain structs of
// parasim_client.h: the only code of the client that sees both. Internal to parasim_client (the
// tests use it too); including it pulls in the generated header and Fast CDR.
#pragma once

#include <cstdint>
#include <string>

#include "common/status.h"
#include "parasim.h"
#include "parasim/client/parasim_client.h"

namespace parasim::client::detail {

StateSample FromIdl(const idl::State& in);
EventSample FromIdl(const idl::Event& in);
SessionInfoSample FromIdl(const idl::SessionInfo& in);
ServerInfoSample FromIdl(const idl::ServerInfo& in);
ReplyResult FromIdl(const idl::Reply& in);

/// The other way, for tests and fake servers. Strings longer than their IDL bound are truncated
/// by the generated fixed_string (these are samples we made ourselves).
idl::State ToIdl(const StateSample& in);
idl::Event ToIdl(const EventSample& in);
idl::SessionInfo ToIdl(const SessionInfoSample& in);
idl::ServerInfo ToIdl(const ServerInfoSample& in);
idl::Reply ToIdl(const ReplyResult& in);

/// The wire Command for `request`. INVALID_ARGUMENT, naming the field, if an id is not a valid
/// key level (session_id may be empty), or a string is longer than its IDL bound (the generated
/// type would truncate it silently), or a number is out of its wire range.
StatusOr<idl::Command> ToIdlCommand(const CommandRequest& request, const std::string& request_id,
                                    const std::string& client_id, const std::string& server_id,
                                    std::int64_t wall_time_ns);

/// The reverse of ToIdlCommand (for fake servers and tests): the request part of a Command.
CommandRequest FromIdlCommand(const idl::Command& in);

/// idl::ReplyCode and parasim::StatusCode have the same enumerators in the same order; a code
/// beyond the known ones (from a newer server) becomes kInternal.
StatusCode FromIdl(idl::ReplyCode code);
idl::ReplyCode ToIdl(StatusCode code);

}  // namespace parasim::client::detail
