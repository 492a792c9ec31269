#include "client/subscription_plan.h"

#include <algorithm>

namespace parasim::client::detail {

const transport::TopicSpec& TopicOf(Stream stream) {
  switch (stream) {
    case Stream::kState:
      return transport::kStateTopic;
    case Stream::kEvents:
      return transport::kEventsTopic;
    case Stream::kInfo:
      return transport::kSessionInfoTopic;
    case Stream::kServerInfo:
      return transport::kServerInfoTopic;
  }
  return transport::kStateTopic;
}

StatusOr<SubscriptionPlan> PlanSubscription(std::string_view key_expr,
                                            const std::vector<Stream>& wanted) {
  StatusOr<KeyExpr> parsed = KeyExpr::Parse(key_expr);
  if (!parsed.ok()) return parsed.status();
  SubscriptionPlan plan{std::move(parsed).value(), {}, {}, {}};
  plan.partitions = ReaderPartitions(plan.pattern);
  if (plan.partitions.empty()) return plan;
  for (Stream stream : kReadableStreams) {
    if (std::find(wanted.begin(), wanted.end(), stream) == wanted.end()) continue;
    if (!transport::TopicMayMatch(plan.pattern, TopicOf(stream))) continue;
    plan.streams.push_back(stream);
    if (NeedsKeyFilter(plan.pattern, plan.partitions, stream)) plan.filtered.push_back(stream);
  }
  return plan;
}

bool NeedsKeyFilter(const KeyExpr& pattern, const std::vector<std::string>& partitions,
                    Stream stream) {
  const transport::TopicSpec& spec = TopicOf(stream);
  if (!spec.per_session) return false;
  for (const std::string& partition : partitions) {
    // Every key of the stream a partition lets through: "parasim/srv1" lets through
    // parasim/srv1/*/<stream>, "parasim/*" parasim/*/*/<stream>, "*" */*/*/<stream> (a
    // partition pattern is one or two levels, each a chunk or '*').
    std::string shape = partition == "*" ? "*/*" : partition;
    shape += "/*/";
    shape += spec.stream;
    const StatusOr<KeyExpr> delivered = KeyExpr::Parse(shape);
    if (!delivered.ok() || !Includes(pattern, delivered.value())) return true;
  }
  return false;
}

bool SampleMatches(const KeyExpr& pattern, std::string_view server_id, std::string_view session_id,
                   Stream stream) {
  return stream == Stream::kServerInfo
             ? MatchesServerKey(pattern, server_id, TopicOf(stream).stream)
             : MatchesSessionKey(pattern, server_id, session_id, TopicOf(stream).stream);
}

}  // namespace parasim::client::detail
