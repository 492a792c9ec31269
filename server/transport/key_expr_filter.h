#pragma once
// A subscriber's key expression, evaluated by the server's writer: a content filter on the
// per-session streams (State, Event, SessionInfo) that keeps the samples whose key
// parasim/<server_id>/<session_id>/<stream> matches the expression (Zenoh's semantics, Matches
// in common/key_expr.h).
//
// Every session of a server is an instance of one writer per stream, in the server's partition
// (docs/transport.md), so the partition no longer tells sessions apart. A reader that wants some
// of a server's sessions reads through a ContentFilteredTopic of this class: the reader announces
// the class, the expression and its parameter (the key expression) in discovery, and a Fast DDS
// writer whose participant has the class registered (every parasim Participant does) evaluates
// it before it sends, so that samples of other sessions are not even sent to that reader. The
// filter reads server_id and session_id straight from the serialized sample (they lead every
// per-session type, idl/parasim.idl); Fast DDS' DDS-SQL filter would deserialise every sample
// into a dynamic type first (transport/reply_filter.h). A writer that does not know the class
// (another vendor's) sends everything, and the reader filters (Fast DDS evaluates the filter on
// the reader's side too; the client library checks every sample once more).

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/key_expr.h"

namespace eprosima::fastdds::dds {
struct IContentFilterFactory;
}

namespace parasim::transport {

/// The filter class name announced in discovery.
inline constexpr char kKeyExprFilterClass[] = "PARASIM_KEY_EXPR";
/// The one expression the class accepts; %0 is the key expression, quoted ('...') or not.
inline constexpr char kKeyExprFilterExpression[] = "key_expr MATCHES %0";

/// Whether the CDR-encoded sample in `data` (encapsulation header included), of a type that
/// begins with server_id and session_id, has a key parasim/<server_id>/<session_id>/<stream>
/// that `pattern` matches. A payload that does not parse, or whose ids are no identifiers, is
/// not accepted.
bool SampleKeyMatches(const std::uint8_t* data, std::size_t size, const KeyExpr& pattern,
                      std::string_view stream);

/// The stream (last key level) of a registered per-session type name ("parasim::idl::State" ->
/// "state"); empty for any other type.
std::string_view StreamOfTypeName(std::string_view type_name);

/// The factory of kKeyExprFilterClass; one per process, never destroyed (participants hold a
/// pointer to it until they are deleted).
eprosima::fastdds::dds::IContentFilterFactory& KeyExprFilterFactory();

}  // namespace parasim::transport
