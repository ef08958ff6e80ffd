#include "fusion/live/protocol.hpp"

#include <nlohmann/json.hpp>
#include <sstream>

namespace fusion::live {

using nlohmann::json;

namespace {
// Invalid UTF-8 in a topic or a message is replaced, never thrown (nlohmann's default).
std::string dump(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

void putLe(std::string& out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i)
    out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

// A u32 field of a request: an integer in 0..2^32-1.
bool u32Field(const json& o, const char* key, uint32_t* out) {
  const auto it = o.find(key);
  if (it == o.end() || !it->is_number_integer()) return false;
  if (it->is_number_unsigned()) {
    const auto v = it->get<uint64_t>();
    if (v > 0xFFFFFFFFu) return false;
    *out = static_cast<uint32_t>(v);
    return true;
  }
  const auto v = it->get<int64_t>();
  if (v < 0 || v > 0xFFFFFFFFll) return false;
  *out = static_cast<uint32_t>(v);
  return true;
}
}  // namespace

std::string selectSubprotocol(const std::string& offered) {
  // A comma-separated list (RFC 6455 4.1), tokens trimmed.
  std::vector<std::string> tokens;
  std::stringstream s(offered);
  for (std::string t; std::getline(s, t, ',');) {
    const auto a = t.find_first_not_of(" \t");
    const auto b = t.find_last_not_of(" \t");
    if (a != std::string::npos) tokens.push_back(t.substr(a, b - a + 1));
  }
  for (const char* want : {kSubprotocol, kSdkSubprotocol})
    for (const auto& t : tokens)
      if (t == want) return t;
  return "";
}

std::string serverInfoJson(const std::string& name, const std::vector<std::string>& capabilities,
                           const std::map<std::string, std::string>& metadata,
                           const std::string& session_id) {
  json j = {{"op", "serverInfo"},           {"name", name},
            {"capabilities", capabilities}, {"supportedEncodings", json::array()},
            {"metadata", metadata},         {"sessionId", session_id}};
  return dump(j);
}

std::string advertiseJson(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const auto& c : channels)
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  return dump({{"op", "advertise"}, {"channels", list}});
}

std::string statusJson(StatusLevel level, const std::string& message) {
  return dump({{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}});
}

std::string messageDataHeader(uint32_t subscription_id, uint64_t t_ns) {
  std::string h;
  h.reserve(13);
  h.push_back(static_cast<char>(kOpMessageData));
  putLe(h, subscription_id, 4);
  putLe(h, t_ns, 8);
  return h;
}

std::string timeFrame(uint64_t t_ns) {
  std::string h;
  h.push_back(static_cast<char>(kOpTime));
  putLe(h, t_ns, 8);
  return h;
}

bool parseClientRequest(const std::string& text, ClientRequest* out, Refusal* why) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) {
    *why = {"malformed_json", "not JSON: a text message must be one JSON object"};
    return false;
  }
  if (!j.is_object()) {
    *why = {"not_an_object", "a text message must be a JSON object with an \"op\""};
    return false;
  }
  const auto op = j.find("op");
  if (op == j.end() || !op->is_string()) {
    *why = {"no_op", "the message has no string \"op\""};
    return false;
  }
  const std::string name = op->get<std::string>();
  *out = ClientRequest{};
  if (name == "subscribe") {
    out->kind = ClientRequest::Kind::kSubscribe;
    const auto subs = j.find("subscriptions");
    if (subs == j.end() || !subs->is_array()) {
      *why = {"bad_field", "subscribe: \"subscriptions\" must be an array of {id, channelId}"};
      return false;
    }
    for (const auto& s : *subs) {
      Subscription sub;
      if (!s.is_object() || !u32Field(s, "id", &sub.id) ||
          !u32Field(s, "channelId", &sub.channel)) {
        *why = {"bad_field",
                "subscribe: each subscription needs an \"id\" and a \"channelId\", integers in "
                "0..4294967295"};
        return false;
      }
      out->subscribe.push_back(sub);
    }
    return true;
  }
  if (name == "unsubscribe") {
    out->kind = ClientRequest::Kind::kUnsubscribe;
    const auto ids = j.find("subscriptionIds");
    if (ids == j.end() || !ids->is_array()) {
      *why = {"bad_field", "unsubscribe: \"subscriptionIds\" must be an array of integers"};
      return false;
    }
    for (const auto& v : *ids) {
      json holder = {{"id", v}};
      uint32_t id = 0;
      if (!u32Field(holder, "id", &id)) {
        *why = {"bad_field", "unsubscribe: subscription ids are integers in 0..4294967295"};
        return false;
      }
      out->unsubscribe.push_back(id);
    }
    return true;
  }
  static const char* kUnsupported[] = {"advertise",
                                       "unadvertise",
                                       "getParameters",
                                       "setParameters",
                                       "subscribeParameterUpdates",
                                       "unsubscribeParameterUpdates",
                                       "subscribeConnectionGraph",
                                       "unsubscribeConnectionGraph",
                                       "fetchAsset"};
  for (const char* u : kUnsupported)
    if (name == u) {
      *why = {"unsupported_op",
              "'" + name +
                  "' is not supported: this server is read-only (no clientPublish, parameters, "
                  "services, connection graph or assets)"};
      return false;
    }
  *why = {"unknown_op", "unknown op '" + name.substr(0, 64) + "'"};
  return false;
}

}  // namespace fusion::live
