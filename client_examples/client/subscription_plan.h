// The client's key-expression handling, without DDS: which streams a key expression needs a
// reader on, in which DDS partitions, and the exact per-sample filter (docs/transport.md, "Why the
// client filters"). Internal to parasim_client; unit-tested in tests/client.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "common/key_expr.h"
#include "common/status.h"
#include "parasim/client/parasim_client.h"
#include "transport/topics.h"

namespace parasim::client::detail {

/// The streams a subscription may read, in a fixed order.
inline constexpr Stream kReadableStreams[] = {Stream::kState, Stream::kEvents, Stream::kInfo,
                                              Stream::kServerInfo};

/// The transport's topic table entry of a stream.
const transport::TopicSpec& TopicOf(Stream stream);

struct SubscriptionPlan {
  KeyExpr pattern;
  /// ReaderPartitions(pattern): the subscriber's partition list; empty if no key can match.
  std::vector<std::string> partitions;
  /// The streams that get a reader: wanted by the caller and TopicMayMatch(pattern, topic).
  /// Empty if `partitions` is empty (no publishable key can match).
  std::vector<Stream> streams;
  /// Of those, the per-session streams whose reader reads through the key-expression content
  /// filter (transport/key_expr_filter.h): the pattern wants only some of the sessions of the
  /// servers its partitions reach. A pattern that takes every session of them
  /// (parasim/srv1/*/state, parasim/**) needs no filter, and the writers then evaluate none.
  std::vector<Stream> filtered;
};

/// Whether a reader of per-session `stream` in `partitions` (ReaderPartitions(pattern)) receives
/// samples `pattern` does not match: some session of a server those partitions reach is not
/// included. False for a server-level stream.
bool NeedsKeyFilter(const KeyExpr& pattern, const std::vector<std::string>& partitions,
                    Stream stream);

/// Parses `key_expr` (INVALID_ARGUMENT with KeyExpr::Parse's message) and decides the readers
/// for the streams in `wanted` (the streams the caller has a callback for).
StatusOr<SubscriptionPlan> PlanSubscription(std::string_view key_expr,
                                            const std::vector<Stream>& wanted);

/// The exact filter: Matches(pattern, key of the sample), the key being rebuilt from the sample's
/// key fields (SessionKey for per-session streams, ServerKey for kServerInfo, which ignores
/// `session_id`), without allocating (MatchesSessionKey). False if an id is not a valid key level
/// (such a sample has no key).
bool SampleMatches(const KeyExpr& pattern, std::string_view server_id, std::string_view session_id,
                   Stream stream);

}  // namespace parasim::client::detail
