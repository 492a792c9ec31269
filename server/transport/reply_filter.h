#pragma once
// Replies reach only the client that asked: a content filter on Reply.client_id that reads the
// field straight from the serialized sample.
//
// Fast DDS' built-in DDS-SQL filter deserialises every sample into a dynamic type before it
// compares one string, about half a millisecond per reply on this project's machines: more than
// the whole round trip of a lockstep STEP. This filter reads the two leading strings of the CDR
// encoding instead (request_id, then client_id: the order is fixed by idl/parasim.idl, and
// checked by tests/transport/reply_filter_test.cc).
//
// The filter is a custom filter class (DDS 1.4, 2.2.2.3.3 "ContentFilteredTopic"; Fast DDS'
// IContentFilterFactory). A reader created on a topic with this class announces the class, the
// expression and the parameter in discovery; a writer whose participant has the same class
// registered filters on its side, so that replies for other clients are never sent. Every
// parasim Participant registers it (transport/participant.cc); a writer without it (another
// vendor's) sends everything and the reader filters.

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace eprosima::fastdds::dds {
struct IContentFilterFactory;
}

namespace parasim::transport {

/// The filter class name announced in discovery.
inline constexpr char kClientIdFilterClass[] = "PARASIM_CLIENT_ID";
/// The one expression the class accepts; %0 is the client id, quoted ('id') or not.
inline constexpr char kClientIdFilterExpression[] = "client_id = %0";

/// Whether the CDR-encoded Reply (encapsulation header included) in `data` names `client_id` as
/// its client. A payload that does not parse (truncated, unknown encapsulation) is not accepted.
bool ReplyIsForClient(const std::uint8_t* data, std::size_t size, std::string_view client_id);

/// The first two strings of a CDR-encoded sample of a @final type that begins with two strings
/// (encapsulation header included), as views into `data` without their terminating NUL: Reply's
/// request_id and client_id, State's, Event's and SessionInfo's server_id and session_id. False
/// if the payload does not parse that far (truncated, unknown encapsulation, a string without
/// its NUL).
bool LeadingStrings(const std::uint8_t* data, std::size_t size, std::string_view* first,
                    std::string_view* second);

/// The factory of kClientIdFilterClass; one per process, never destroyed (participants hold a
/// pointer to it until they are deleted).
eprosima::fastdds::dds::IContentFilterFactory& ClientIdFilterFactory();

}  // namespace parasim::transport
