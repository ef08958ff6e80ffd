#pragma once
// One client's subscriptions (subscription id -> channel), as its subscribe and unsubscribe
// requests change them. Pure: the server holds one per connection.
#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include "fusion/live/protocol.hpp"

namespace fusion::live {

class Subscriptions {
 public:
  /// Applies a request against the advertised channels (`exists`). What cannot be applied is
  /// refused, one Refusal each (unknown_channel, subscription_id_in_use,
  /// channel_already_subscribed, unknown_subscription); the rest of the request is applied.
  std::vector<Refusal> apply(const ClientRequest& request,
                             const std::function<bool(uint32_t channel)>& exists);
  /// The subscription id this client has for `channel`.
  bool find(uint32_t channel, uint32_t* subscription_id) const;
  std::vector<uint32_t> channels() const;
  std::size_t size() const { return by_id_.size(); }

 private:
  std::map<uint32_t, uint32_t> by_id_;       // subscription id -> channel
  std::map<uint32_t, uint32_t> by_channel_;  // channel -> subscription id
};

}  // namespace fusion::live
