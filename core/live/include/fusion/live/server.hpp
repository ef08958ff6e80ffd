#pragma once
// A Foxglove WebSocket server (protocol.hpp) and a small HTTP file server on one port, on one
// thread of its own (Boost.Beast over Boost.Asio). The vehicle's threads only hand it frames:
// publish() copies a reference to the payload into each subscribed client's bounded queue
// (send_queue.hpp) and returns; the sockets are written by the server's thread alone, so a slow,
// stalled or hostile client costs the vehicle neither time nor unbounded memory: it loses
// frames, counted.
//
// HTTP: GET of an asset's path (and "/" for "/index.html") serves it; a WebSocket upgrade on
// any path that offers the subprotocol foxglove.websocket.v1 (or foxglove.sdk.v1) becomes a
// client. With a token, both need `?token=<token>` in the URL (401 otherwise). Refused with a
// reason, each counted: a connection beyond max_clients (503), an upgrade without the
// subprotocol (400), a request that is not HTTP or larger than 64 KiB (400, 413), a client
// message larger than max_request_bytes (closed with 1009, "message too big"), binary or
// unsupported requests (a status message: the server is read-only).
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fusion/live/protocol.hpp"
#include "fusion/live/send_queue.hpp"

namespace fusion::live {

struct ServerOptions {
  std::string name = "fusion live_view";
  std::string bind = "127.0.0.1";
  uint16_t port = 8765;  // 0: any free port (port() tells which)
  std::string token;     // "": none
  std::size_t max_clients = 16;
  SendQueueLimits queue;
  std::size_t max_request_bytes = 1u << 20;  // the largest message a client may send
  double handshake_timeout_s = 10;           // to send a whole HTTP request
  std::map<std::string, std::string> metadata;
};

struct Asset {
  std::string content_type;
  std::string body;
};

/// One client's own figures (the per-client channel's message is made from them).
struct ClientFigures {
  uint64_t id = 0;
  uint64_t sent = 0, dropped = 0;
  std::size_t queued_frames = 0, queued_bytes = 0;
};

struct ServerStats {
  std::size_t clients = 0;
  uint64_t connections = 0;                 // WebSocket clients accepted
  uint64_t http_requests = 0;               // files served
  std::map<std::string, uint64_t> refused;  // connections and requests refused, by reason
  std::map<std::string, uint64_t> closed;   // clients gone, by reason
  uint64_t frames_sent = 0, bytes_sent = 0;
  uint64_t dropped = 0;                     // data frames dropped for slow clients
  std::size_t queued_bytes = 0;             // now, over every client
  std::size_t peak_client_queue_bytes = 0;  // the largest one client's queue ever held
};

class Server {
 public:
  /// `warn` is called (from the server's thread) for what an operator should know: a port that
  /// cannot be accepted on, a client closed for overflowing.
  Server(ServerOptions options, std::vector<Channel> channels, std::map<std::string, Asset> assets,
         std::function<void(const std::string&)> warn);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Listens and starts the server's thread. Throws std::runtime_error naming the address and
  /// the system's reason (a port in use, an address this host does not have).
  void start();
  /// Closes every client and joins the thread.
  void stop();
  uint16_t port() const;

  /// True while some client is subscribed to `channel` (a cheap check before serializing).
  bool wanted(uint32_t channel) const;
  /// Queues the payload for every client subscribed to `channel`, stamped t_ns.
  void publish(uint32_t channel, uint64_t t_ns, std::shared_ptr<const std::string> payload);
  /// Queues, for every client subscribed to `channel`, the payload `make` gives for its figures.
  void publishEach(uint32_t channel, uint64_t t_ns,
                   const std::function<std::string(const ClientFigures&)>& make);
  /// A time frame to every client (the `time` capability).
  void time(uint64_t t_ns);
  /// A status message to every client (droppable for a client that is behind).
  void status(StatusLevel level, const std::string& message);
  ServerStats stats() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace fusion::live
