#include "fusion/live/server.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cctype>
#include <chrono>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "fusion/live/subscriptions.hpp"

namespace fusion::live {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {

constexpr std::size_t kMaxHttpRequestBytes = 64 * 1024;

std::string percentDecode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out.push_back(static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16)));
      i += 2;
    } else {
      out.push_back(s[i] == '+' ? ' ' : s[i]);
    }
  }
  return out;
}

// The target's path and its `token` query parameter.
void splitTarget(const std::string& target, std::string* path, std::string* token) {
  const auto q = target.find('?');
  *path = target.substr(0, q);
  token->clear();
  if (q == std::string::npos) return;
  const std::string query = target.substr(q + 1);
  std::size_t start = 0;
  while (start <= query.size()) {
    auto end = query.find('&', start);
    if (end == std::string::npos) end = query.size();
    const std::string kv = query.substr(start, end - start);
    if (kv.rfind("token=", 0) == 0) *token = percentDecode(kv.substr(6));
    start = end + 1;
  }
}

bool sameToken(const std::string& a, const std::string& b) {  // in constant time
  if (a.size() != b.size()) return false;
  unsigned char d = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    d |= static_cast<unsigned char>(a[i] ^ b[i]);
  return d == 0;
}

}  // namespace

struct Server::Impl : std::enable_shared_from_this<Server::Impl> {
  struct Client;

  ServerOptions options;
  std::vector<Channel> channels;
  std::map<std::string, Asset> assets;
  std::function<void(const std::string&)> warn;
  std::string server_info, advertise;

  asio::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  asio::steady_timer retry{ioc};
  std::thread thread;
  uint16_t bound_port = 0;
  std::atomic<bool> running{false};

  mutable std::mutex mutex;  // clients and the figures below
  std::vector<std::shared_ptr<Client>> clients;
  std::map<uint32_t, int> wanted_count;  // channel -> subscribed clients
  std::vector<std::atomic<int>> wanted;  // by channel index (ids are 1..n)
  uint64_t next_client = 1, connections = 0, http_requests = 0, frames_sent = 0, bytes_sent = 0,
           dropped = 0;
  std::size_t peak_queue = 0;
  std::map<std::string, uint64_t> refused, closed;

  Impl(ServerOptions o, std::vector<Channel> c, std::map<std::string, Asset> a,
       std::function<void(const std::string&)> w)
      : options(std::move(o)),
        channels(std::move(c)),
        assets(std::move(a)),
        warn(std::move(w)),
        wanted(channels.size() + 1) {
    server_info =
        serverInfoJson(options.name, {"time"}, options.metadata,
                       std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(
                                          std::chrono::system_clock::now().time_since_epoch())
                                          .count()));
    advertise = advertiseJson(channels);
  }

  bool channelExists(uint32_t id) const {
    for (const auto& c : channels)
      if (c.id == id) return true;
    return false;
  }
  std::atomic<int>* wantedSlot(uint32_t id) {
    for (std::size_t i = 0; i < channels.size(); ++i)
      if (channels[i].id == id) return &wanted[i];
    return nullptr;
  }
  void count(std::map<std::string, uint64_t>& m, const std::string& reason) {
    std::lock_guard<std::mutex> l(mutex);
    ++m[reason];
  }

  // ---- one WebSocket client ----
  struct Client : std::enable_shared_from_this<Client> {
    std::shared_ptr<Impl> server;
    websocket::stream<beast::tcp_stream> ws;
    beast::flat_buffer in;
    uint64_t id;
    std::mutex m;  // queue, subs, writing, figures
    SendQueue queue;
    Subscriptions subs;
    bool writing = false, open = true;
    uint64_t sent = 0, dropped = 0;

    Client(std::shared_ptr<Impl> s, beast::tcp_stream&& stream, uint64_t client_id)
        : server(std::move(s)),
          ws(std::move(stream)),
          id(client_id),
          queue(server->options.queue) {}

    // From any thread. False when the client must be closed (control overflow).
    void offer(Frame f) {
      bool overflow = false;
      {
        std::lock_guard<std::mutex> l(m);
        if (!open) return;
        const auto r = queue.push(std::move(f));
        dropped += r.dropped;
        if (r.dropped) {
          std::lock_guard<std::mutex> g(server->mutex);
          server->dropped += r.dropped;
          server->peak_queue = std::max(server->peak_queue, queue.peakBytes());
        }
        overflow = r.overflow;
        if (!overflow && !writing) {
          writing = true;
          asio::post(ws.get_executor(), [self = shared_from_this()] { self->pump(); });
        }
      }
      if (overflow)
        asio::post(ws.get_executor(),
                   [self = shared_from_this()] { self->close("control_overflow"); });
    }
    void offerData(uint32_t channel, uint64_t t_ns,
                   const std::shared_ptr<const std::string>& payload) {
      uint32_t sub = 0;
      {
        std::lock_guard<std::mutex> l(m);
        if (!subs.find(channel, &sub)) return;
      }
      offer(Frame{true, true, messageDataHeader(sub, t_ns), payload});
    }
    void control(std::string text) { offer(Frame{false, false, std::move(text), nullptr}); }

    // On the server's thread: writes the queued frames one at a time.
    void pump() {
      const Frame* f = nullptr;
      {
        std::lock_guard<std::mutex> l(m);
        if (!open) {
          writing = false;
          return;
        }
        f = queue.next();
        if (!f) {
          writing = false;
          return;
        }
        std::lock_guard<std::mutex> g(server->mutex);
        server->peak_queue = std::max(server->peak_queue, queue.peakBytes());
      }
      ws.binary(f->binary);
      std::array<asio::const_buffer, 2> buffers = {
          asio::buffer(f->head), f->payload ? asio::buffer(*f->payload) : asio::const_buffer()};
      const std::size_t size = f->size();
      ws.async_write(buffers, [self = shared_from_this(), size](beast::error_code ec, std::size_t) {
        {
          std::lock_guard<std::mutex> l(self->m);
          self->queue.done();
          ++self->sent;
        }
        {
          std::lock_guard<std::mutex> g(self->server->mutex);
          ++self->server->frames_sent;
          self->server->bytes_sent += size;
        }
        // A write fails when the connection does (a reset, or the stream failing it itself
        // after a bad frame, its close frame then on its way): the read side ends it.
        if (ec) return self->close("write_failed", /*socket_done=*/true);
        self->pump();
      });
    }

    void start() {
      control(server->server_info);
      control(server->advertise);
      read();
    }
    // Reads a message in pieces, so that one larger than max_request_bytes is refused after
    // that many bytes (Beast's own limit fails the connection through a teardown that resets
    // it when the client is still sending, and the client never sees the close frame).
    void read() {
      ws.async_read_some(in, 64 * 1024,
                         [self = shared_from_this()](beast::error_code ec, std::size_t) {
                           if (ec) {
                             if (ec == websocket::error::closed)
                               return self->close("client_closed", true);
                             return self->close("read_failed");
                           }
                           if (self->in.size() > self->server->options.max_request_bytes)
                             return self->tooBig();
                           if (self->ws.is_message_done()) {
                             self->handle();
                             self->in.consume(self->in.size());
                           }
                           self->read();
                         });
    }
    // A message past the limit: a close handshake with 1009 (the close reads and drops the rest).
    void tooBig() {
      server->count(server->refused, "message_too_big");
      in.consume(in.size());
      const std::string why = "message larger than " +
                              std::to_string(server->options.max_request_bytes / 1024) + " KiB";
      close("message_too_big", /*socket_done=*/true);
      ws.async_close(websocket::close_reason(websocket::close_code::too_big, why),
                     [self = shared_from_this()](beast::error_code) {});
    }
    void handle() {
      if (ws.got_binary()) {
        server->count(server->refused, "client_publish");
        control(statusJson(StatusLevel::kError,
                           "binary messages are refused: this server is read-only (no "
                           "clientPublish, no services)"));
        return;
      }
      const std::string text = beast::buffers_to_string(in.data());
      ClientRequest r;
      Refusal why;
      if (!parseClientRequest(text, &r, &why)) {
        server->count(server->refused, why.reason);
        control(statusJson(StatusLevel::kError, why.text));
        return;
      }
      std::vector<Refusal> refusals;
      {
        std::lock_guard<std::mutex> l(m);
        const auto before = subs.channels();
        refusals = subs.apply(r, [this](uint32_t c) { return server->channelExists(c); });
        adjustWanted(before, subs.channels());
      }
      for (const auto& x : refusals) {
        server->count(server->refused, x.reason);
        control(statusJson(StatusLevel::kError, x.text));
      }
    }
    // Under m.
    void adjustWanted(const std::vector<uint32_t>& before, const std::vector<uint32_t>& after) {
      for (const uint32_t c : before)
        if (!std::binary_search(after.begin(), after.end(), c))
          if (auto* w = server->wantedSlot(c)) w->fetch_sub(1);
      for (const uint32_t c : after)
        if (!std::binary_search(before.begin(), before.end(), c))
          if (auto* w = server->wantedSlot(c)) w->fetch_add(1);
    }

    // On the server's thread. socket_done: the stream closed the connection itself.
    void close(const std::string& reason, bool socket_done = false) {
      {
        std::lock_guard<std::mutex> l(m);
        if (!open) return;
        open = false;
        adjustWanted(subs.channels(), {});
      }
      if (reason == "control_overflow")
        server->warn("live_view: client " + std::to_string(id) +
                     " closed: it sent requests and read none of the " +
                     std::to_string(server->options.queue.max_control) + " replies");
      beast::error_code ignored;
      auto& socket = beast::get_lowest_layer(ws).socket();
      if (!socket_done) {
        socket.shutdown(tcp::socket::shutdown_both, ignored);
        socket.close(ignored);
      }
      std::lock_guard<std::mutex> g(server->mutex);
      ++server->closed[reason];
      auto& list = server->clients;
      list.erase(std::remove(list.begin(), list.end(), shared_from_this()), list.end());
    }
    ClientFigures figures() {
      std::lock_guard<std::mutex> l(m);
      return {id, sent, dropped, queue.frames(), queue.bytes()};
    }
  };

  // ---- one HTTP connection, until it is a client or answered ----
  struct Http : std::enable_shared_from_this<Http> {
    std::shared_ptr<Impl> server;
    beast::tcp_stream stream;
    beast::flat_buffer buffer;
    std::optional<http::request_parser<http::string_body>> parser;
    http::response<http::string_body> response;

    Http(std::shared_ptr<Impl> s, tcp::socket&& socket)
        : server(std::move(s)), stream(std::move(socket)) {}

    void start() {
      parser.emplace();
      parser->header_limit(static_cast<std::uint32_t>(kMaxHttpRequestBytes));
      parser->body_limit(kMaxHttpRequestBytes);
      stream.expires_after(std::chrono::milliseconds(
          static_cast<int64_t>(server->options.handshake_timeout_s * 1000)));
      http::async_read(
          stream, buffer, *parser,
          [self = shared_from_this()](beast::error_code ec, std::size_t) { self->onRequest(ec); });
    }
    void reply(http::status status, const std::string& content_type, std::string body,
               bool head_only = false) {
      response = {};
      response.version(11);
      response.result(status);
      response.set(http::field::server, server->options.name);
      response.set(http::field::content_type, content_type);
      response.set(http::field::cache_control, "no-store");
      response.set("X-Content-Type-Options", "nosniff");
      response.keep_alive(false);
      response.body() = head_only ? std::string() : std::move(body);
      response.prepare_payload();
      http::async_write(stream, response,
                        [self = shared_from_this()](beast::error_code, std::size_t) {
                          beast::error_code ignored;
                          self->stream.socket().shutdown(tcp::socket::shutdown_send, ignored);
                        });
    }
    void refuse(http::status status, const std::string& reason, const std::string& text) {
      server->count(server->refused, reason);
      reply(status, "text/plain; charset=utf-8", text + "\n");
    }
    void onRequest(beast::error_code ec) {
      if (ec == http::error::end_of_stream || ec == beast::error::timeout) {
        server->count(server->refused,
                      ec == beast::error::timeout ? "request_timeout" : "no_request");
        return;
      }
      if (ec == http::error::header_limit || ec == http::error::body_limit)
        return refuse(http::status::payload_too_large, "request_too_large",
                      "request larger than 64 KiB");
      if (ec) return refuse(http::status::bad_request, "bad_request", "not an HTTP request");
      const auto& req = parser->get();
      std::string path, token;
      splitTarget(std::string(req.target()), &path, &token);
      if (!server->options.token.empty() && !sameToken(token, server->options.token))
        return refuse(http::status::unauthorized, "bad_token",
                      "this live view needs its token: add ?token=<token> to the URL");
      if (websocket::is_upgrade(req)) return upgrade(req);
      if (req.method() != http::verb::get && req.method() != http::verb::head)
        return refuse(http::status::method_not_allowed, "bad_method",
                      "only GET and HEAD: this server is read-only");
      const std::string file = path == "/" ? "/index.html" : path;
      const auto it = server->assets.find(file);
      if (it == server->assets.end())
        return refuse(http::status::not_found, "not_found", "no such page: " + path.substr(0, 200));
      {
        std::lock_guard<std::mutex> l(server->mutex);
        ++server->http_requests;
      }
      reply(http::status::ok, it->second.content_type, it->second.body,
            req.method() == http::verb::head);
    }
    void upgrade(const http::request<http::string_body>& req) {
      const std::string protocol =
          selectSubprotocol(std::string(req[http::field::sec_websocket_protocol]));
      if (protocol.empty())
        return refuse(http::status::bad_request, "no_subprotocol",
                      std::string("the WebSocket must offer the subprotocol ") + kSubprotocol);
      std::shared_ptr<Client> client;
      {
        std::lock_guard<std::mutex> l(server->mutex);
        if (server->clients.size() < server->options.max_clients) {
          client = std::make_shared<Client>(server, std::move(stream), server->next_client++);
          server->clients.push_back(client);
          ++server->connections;
        }
      }
      if (!client)
        return refuse(
            http::status::service_unavailable, "too_many_clients",
            "too many clients (max_clients " + std::to_string(server->options.max_clients) + ")");
      beast::get_lowest_layer(client->ws).expires_never();
      client->ws.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
      client->ws.read_message_max(0);  // none: read() applies max_request_bytes itself
      client->ws.set_option(websocket::stream_base::decorator(
          [protocol, name = server->options.name](websocket::response_type& res) {
            res.set(http::field::server, name);
            res.set(http::field::sec_websocket_protocol, protocol);
          }));
      client->ws.async_accept(req, [client, self = shared_from_this()](beast::error_code ec) {
        if (ec) return client->close("handshake_failed");
        client->start();
      });
    }
  };

  void accept() {
    acceptor.async_accept([self = shared_from_this()](beast::error_code ec, tcp::socket socket) {
      if (!self->running) return;
      if (ec) {
        // Out of file descriptors, say: wait a little instead of spinning.
        self->count(self->refused, "accept_failed");
        self->retry.expires_after(std::chrono::milliseconds(100));
        self->retry.async_wait([self](beast::error_code) {
          if (self->running) self->accept();
        });
        return;
      }
      std::make_shared<Http>(self, std::move(socket))->start();
      self->accept();
    });
  }

  template <class F>
  void eachClient(F&& f) {
    std::vector<std::shared_ptr<Client>> list;
    {
      std::lock_guard<std::mutex> l(mutex);
      list = clients;
    }
    for (auto& c : list)
      f(*c);
  }
};

Server::Server(ServerOptions options, std::vector<Channel> channels,
               std::map<std::string, Asset> assets, std::function<void(const std::string&)> warn)
    : impl_(std::make_shared<Impl>(std::move(options), std::move(channels), std::move(assets),
                                   std::move(warn))) {}

Server::~Server() {
  stop();
}

void Server::start() {
  Impl& s = *impl_;
  beast::error_code ec;
  const auto address = asio::ip::make_address(s.options.bind, ec);
  const std::string where = s.options.bind + ":" + std::to_string(s.options.port);
  if (ec) throw std::runtime_error("cannot listen on " + where + ": not an IP address");
  const tcp::endpoint ep(address, s.options.port);
  s.acceptor.open(ep.protocol(), ec);
  if (!ec) s.acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(ep, ec);
  if (!ec) s.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("cannot listen on " + where + ": " + ec.message());
  s.bound_port = s.acceptor.local_endpoint().port();
  s.running = true;
  s.accept();
  s.thread = std::thread([impl = impl_] { impl->ioc.run(); });
}

void Server::stop() {
  Impl& s = *impl_;
  if (!s.running.exchange(false)) return;
  asio::post(s.ioc, [impl = impl_] {
    beast::error_code ignored;
    impl->acceptor.close(ignored);
    impl->retry.cancel();
    impl->eachClient([](Impl::Client& c) { c.close("server_stopped"); });
  });
  // Gives the closes a moment, then ends the loop whatever is pending.
  asio::post(s.ioc, [impl = impl_] { impl->ioc.stop(); });
  if (s.thread.joinable()) s.thread.join();
  std::lock_guard<std::mutex> l(s.mutex);
  s.clients.clear();
}

uint16_t Server::port() const {
  return impl_->bound_port;
}

bool Server::wanted(uint32_t channel) const {
  auto* w = impl_->wantedSlot(channel);
  return w && w->load(std::memory_order_relaxed) > 0;
}

void Server::publish(uint32_t channel, uint64_t t_ns, std::shared_ptr<const std::string> payload) {
  if (!wanted(channel)) return;
  impl_->eachClient([&](Impl::Client& c) { c.offerData(channel, t_ns, payload); });
}

void Server::publishEach(uint32_t channel, uint64_t t_ns,
                         const std::function<std::string(const ClientFigures&)>& make) {
  if (!wanted(channel)) return;
  impl_->eachClient([&](Impl::Client& c) {
    c.offerData(channel, t_ns, std::make_shared<const std::string>(make(c.figures())));
  });
}

void Server::time(uint64_t t_ns) {
  impl_->eachClient([&](Impl::Client& c) { c.offer(Frame{true, true, timeFrame(t_ns), nullptr}); });
}

void Server::status(StatusLevel level, const std::string& message) {
  const std::string text = statusJson(level, message);
  impl_->eachClient([&](Impl::Client& c) { c.offer(Frame{false, true, text, nullptr}); });
}

ServerStats Server::stats() const {
  ServerStats st;
  std::vector<std::shared_ptr<Impl::Client>> list;
  {
    std::lock_guard<std::mutex> l(impl_->mutex);
    st.clients = impl_->clients.size();
    st.connections = impl_->connections;
    st.http_requests = impl_->http_requests;
    st.refused = impl_->refused;
    st.closed = impl_->closed;
    st.frames_sent = impl_->frames_sent;
    st.bytes_sent = impl_->bytes_sent;
    st.dropped = impl_->dropped;
    st.peak_client_queue_bytes = impl_->peak_queue;
    list = impl_->clients;
  }
  for (auto& c : list)
    st.queued_bytes += c->figures().queued_bytes;
  return st;
}

}  // namespace fusion::live
