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
  SubscriptionPlan plan{std::move(parsed).value(), {}, {}};
  plan.partitions = ReaderPartitions(plan.pattern);
  if (plan.partitions.empty()) return plan;
  for (Stream stream : kReadableStreams) {
    if (std::find(wanted.begin(), wanted.end(), stream) == wanted.end()) continue;
    if (transport::TopicMayMatch(plan.pattern, TopicOf(stream))) plan.streams.push_back(stream);
  }
  return plan;
}

bool SampleMatches(const KeyExpr& pattern, std::string_view server_id, std::string_view session_id,
                   Stream stream) {
  const StatusOr<KeyExpr> key = stream == Stream::kServerInfo
                                    ? ServerKey(server_id, TopicOf(stream).stream)
                                    : SessionKey(server_id, session_id, TopicOf(stream).stream);
  return key.ok() && Matches(pattern, key.value());
}

}  // namespace parasim::client::detail
