#include "fusion/live/subscriptions.hpp"

#include <string>

namespace fusion::live {

std::vector<Refusal> Subscriptions::apply(const ClientRequest& request,
                                          const std::function<bool(uint32_t)>& exists) {
  std::vector<Refusal> out;
  if (request.kind == ClientRequest::Kind::kSubscribe) {
    for (const auto& s : request.subscribe) {
      if (!exists(s.channel)) {
        out.push_back({"unknown_channel",
                       "subscribe: no channel " + std::to_string(s.channel) + " is advertised"});
      } else if (by_id_.count(s.id)) {
        out.push_back({"subscription_id_in_use", "subscribe: subscription id " +
                                                     std::to_string(s.id) +
                                                     " is in use (unsubscribe it first)"});
      } else if (by_channel_.count(s.channel)) {
        out.push_back(
            {"channel_already_subscribed", "subscribe: channel " + std::to_string(s.channel) +
                                               " is subscribed already, as subscription " +
                                               std::to_string(by_channel_.at(s.channel))});
      } else {
        by_id_[s.id] = s.channel;
        by_channel_[s.channel] = s.id;
      }
    }
    return out;
  }
  for (const uint32_t id : request.unsubscribe) {
    const auto it = by_id_.find(id);
    if (it == by_id_.end()) {
      out.push_back({"unknown_subscription", "unsubscribe: no subscription " + std::to_string(id)});
      continue;
    }
    by_channel_.erase(it->second);
    by_id_.erase(it);
  }
  return out;
}

bool Subscriptions::find(uint32_t channel, uint32_t* subscription_id) const {
  const auto it = by_channel_.find(channel);
  if (it == by_channel_.end()) return false;
  *subscription_id = it->second;
  return true;
}

std::vector<uint32_t> Subscriptions::channels() const {
  std::vector<uint32_t> out;
  for (const auto& [c, id] : by_channel_)
    out.push_back(c);
  return out;
}

}  // namespace fusion::live
