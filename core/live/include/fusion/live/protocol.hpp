#pragma once
// The Foxglove WebSocket protocol, v1 (foxglove/ws-protocol docs/spec.md), as a server speaks
// it: the JSON messages it sends (serverInfo, advertise, status), its binary frames (message
// data, time), and the client's requests it understands (subscribe, unsubscribe). Pure: no
// sockets; server.hpp carries these over a WebSocket.
//
// This server is read-only: it offers no clientPublish, parameters, services or assets, and a
// client's request for any of them is refused with a status message naming the operation.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace fusion::live {

/// The subprotocols a client may offer, in the order this server prefers them.
inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";
inline constexpr const char* kSdkSubprotocol = "foxglove.sdk.v1";
/// The subprotocol to answer a client's Sec-WebSocket-Protocol header with ("" when it offers
/// none this server speaks).
std::string selectSubprotocol(const std::string& offered);

/// One channel as advertised: a topic with its message encoding and schema.
struct Channel {
  uint32_t id = 0;
  std::string topic;
  std::string encoding;         // cdr, json
  std::string schema_name;      // sensor_msgs/msg/Imu, fusion/msg/NavState
  std::string schema;           // the schema text
  std::string schema_encoding;  // ros2msg, ros2idl, jsonschema
};

enum class StatusLevel : int { kInfo = 0, kWarning = 1, kError = 2 };

std::string serverInfoJson(const std::string& name, const std::vector<std::string>& capabilities,
                           const std::map<std::string, std::string>& metadata,
                           const std::string& session_id);
std::string advertiseJson(const std::vector<Channel>& channels);
std::string statusJson(StatusLevel level, const std::string& message);

/// Binary opcodes (server to client).
inline constexpr uint8_t kOpMessageData = 0x01;
inline constexpr uint8_t kOpTime = 0x02;
/// The 13 bytes before a message's payload: opcode 1, subscription id (u32 LE), receive time
/// (u64 LE, ns).
std::string messageDataHeader(uint32_t subscription_id, uint64_t t_ns);
/// A whole time frame: opcode 2, time (u64 LE, ns).
std::string timeFrame(uint64_t t_ns);

/// A client's request, parsed.
struct Subscription {
  uint32_t id = 0;
  uint32_t channel = 0;
};
struct ClientRequest {
  enum class Kind { kSubscribe, kUnsubscribe } kind = Kind::kSubscribe;
  std::vector<Subscription> subscribe;
  std::vector<uint32_t> unsubscribe;
};
/// Why a client's message was refused: the reason's counter name and the text for its status
/// message.
struct Refusal {
  std::string reason;  // malformed_json, not_an_object, no_op, unknown_op, unsupported_op,
                       // bad_field
  std::string text;
};
/// Parses a client's text message. False, with *why, for anything else than a well-formed
/// subscribe or unsubscribe.
bool parseClientRequest(const std::string& text, ClientRequest* out, Refusal* why);

}  // namespace fusion::live
