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
  StatusOr<transport::KeyExpr> parsed = transport::KeyExpr::Parse(key_expr);
  if (!parsed.ok()) return parsed.status();
  SubscriptionPlan plan{std::move(parsed).value(), {}, {}};
  plan.partitions = transport::ReaderPartitions(plan.pattern);
  if (plan.partitions.empty()) return plan;
  for (Stream stream : kReadableStreams) {
    if (std::find(wanted.begin(), wanted.end(), stream) == wanted.end()) continue;
    if (transport::TopicMayMatch(plan.pattern, TopicOf(stream))) plan.streams.push_back(stream);
  }
  return plan;
}

bool SampleMatches(const transport::KeyExpr& pattern, std::string_view server_id,
                   std::string_view session_id, Stream stream) {
  const StatusOr<transport::KeyExpr> key =
      stream == Stream::kServerInfo
          ? transport::ServerKey(server_id, TopicOf(stream).stream)
          : transport::SessionKey(server_id, session_id, TopicOf(stream).stream);
  return key.ok() && transport::Matches(pattern, key.value());
}

}  // namespace parasim::client::detail
