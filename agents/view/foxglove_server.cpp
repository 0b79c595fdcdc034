// SPDX-License-Identifier: Apache-2.0
// The one translation unit that includes Boost.Beast (see foxglove_server.hpp).
//
// Threads: the callers' (Advertise, Unadvertise, Publish) only push onto the
// CommandInbox, and post a Flush when the I/O thread sleeps; every other
// piece of state (the ServerState, the sessions) belongs to the I/O thread,
// which polls the inbox every kPollPeriod while messages flow, applies each
// batch and wakes the writers. A session writes one frame at a time, the
// front of its client's queue, and pops it once written.
#include "foxglove_server.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <condition_variable>
#include <future>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>
#include <variant>

#include "command_inbox.hpp"
#include "listen_address.hpp"
#include "server_state.hpp"

namespace shoal::view {
namespace detail {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using Request = http::request<http::string_body>;

constexpr auto kHttpTimeout = std::chrono::seconds(30);  // a silent HTTP connection
constexpr auto kCloseGrace = std::chrono::seconds(1);    // a close frame to go out
constexpr auto kStopWait = std::chrono::seconds(3);      // the I/O thread to run dry
constexpr auto kAcceptRetry = std::chrono::milliseconds(100);
// The inbox is polled this often while messages flow (a frame is at most
// this late), and left asleep after kIdlePolls polls that found nothing.
constexpr auto kPollPeriod = std::chrono::milliseconds(1);
constexpr int kIdlePolls = 200;
constexpr std::size_t kMaxClientMessage = std::size_t{1} << 20;
constexpr std::uint64_t kHttpBodyLimit = std::uint64_t{64} << 10;

std::string Remote(const tcp::socket& socket) {
  beast::error_code ec;
  const auto e = socket.remote_endpoint(ec);
  return ec ? std::string("?") : FormatListen(e.address().to_string(), e.port());
}

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace

class WsSession;
class HttpSession;

/// The server: the acceptor, the I/O thread and what it owns.
class ServerCore {
 public:
  ServerCore(const std::string& address, std::uint16_t port, std::string name, Page page,
             ServerOptions options);
  ~ServerCore();
  ServerCore(const ServerCore&) = delete;
  ServerCore& operator=(const ServerCore&) = delete;

  // The callers' side (any thread).
  std::uint16_t port() const noexcept { return port_; }
  std::uint32_t Advertise(const ChannelSpec& spec);
  void Unadvertise(std::uint32_t channel) { Push(UnadvertiseCommand{channel}); }
  void Publish(std::uint32_t channel, std::uint64_t log_time_ns,
               std::span<const std::byte> payload);
  void SetApiHandler(ApiHandler handler);
  std::uint64_t dropped() const noexcept {
    return refused_.load(std::memory_order_relaxed) +
           state_dropped_.load(std::memory_order_relaxed);
  }
  std::vector<ClientStats> clients();

  // The sessions' side (I/O thread).
  net::io_context& io() noexcept { return ioc_; }
  ServerState& state() noexcept { return state_; }
  const std::string& name() const noexcept { return name_; }
  std::uint64_t NextClientId() noexcept { return next_client_++; }
  HttpReply Route(std::string_view method, std::string_view target);
  void Join(const std::shared_ptr<WsSession>& s);
  void Leave(std::uint64_t id);

 private:
  void Listen(const std::string& address, std::uint16_t port);
  void Accept();
  void Run();
  void Push(Command command);
  void Flush();
  void Shutdown();

  // Destroyed last: everything below may hold its sockets or handlers.
  net::io_context ioc_;
  tcp::acceptor acceptor_;
  net::steady_timer accept_retry_;
  std::optional<net::executor_work_guard<net::io_context::executor_type>> work_;
  std::uint16_t port_ = 0;
  const std::string name_;
  const Page page_;

  // The I/O thread's.
  ServerState state_;
  std::map<std::uint64_t, std::shared_ptr<WsSession>> sessions_;
  std::vector<std::weak_ptr<HttpSession>> http_;
  std::vector<Command> batch_;
  net::steady_timer poll_;
  int idle_polls_ = 0;
  std::uint64_t next_client_ = 1;
  bool stopping_ = false;  // Shutdown() ran

  CommandInbox inbox_;
  std::atomic<std::uint32_t> next_channel_{1};
  std::atomic<std::uint64_t> refused_{0};        // publishes the full inbox refused
  std::atomic<std::uint64_t> state_dropped_{0};  // state_.dropped(), after each batch

  std::mutex api_mu_;
  ApiHandler api_;  // api_mu_

  std::mutex done_mu_;
  std::condition_variable done_cv_;
  bool done_ = false;  // done_mu_: the I/O thread's run() returned
  std::thread thread_;
};

/// One WebSocket client, from the handshake to the end of the connection.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(ServerCore& core, beast::tcp_stream&& stream, std::uint64_t id, std::string remote)
      : core_(core),
        ws_(std::move(stream)),
        close_deadline_(core.io()),
        id_(id),
        remote_(std::move(remote)) {}

  std::uint64_t id() const noexcept { return id_; }
  const std::string& remote() const noexcept { return remote_; }

  void Start(const Request& req);
  /// Writes the front frame of the client's queue unless a write is in
  /// flight (its completion writes the next).
  void WriteNext();
  /// Sends a close frame and ends the connection (cut after kCloseGrace).
  void Close(std::uint16_t code, const std::string& reason);

 private:
  void Read();
  void OnRead(beast::error_code ec);
  void OnWrite(beast::error_code ec);
  void Cut();
  void Finish(beast::error_code ec);

  ServerCore& core_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer in_;
  net::steady_timer close_deadline_;
  const std::uint64_t id_;
  const std::string remote_;
  OutgoingFrame in_flight_;  // the frame being written: its buffers live here
  bool writing_ = false;
  bool closing_ = false;  // the client is out of the state: no more frames
  bool finished_ = false;
};

void WsSession::Start(const Request& req) {
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(
      websocket::stream_base::decorator([name = core_.name()](websocket::response_type& res) {
        res.set(http::field::sec_websocket_protocol, kSubprotocol);
        res.set(http::field::server, name);
      }));
  ws_.read_message_max(kMaxClientMessage);
  ws_.auto_fragment(false);  // one frame per message
  ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) {
    if (ec) {
      spdlog::debug("view server: WebSocket handshake with {} failed: {}", self->remote_,
                    ec.message());
      return;
    }
    self->core_.Join(self);
    self->Read();
  });
}

void WsSession::WriteNext() {
  if (writing_ || closing_) return;
  const OutgoingQueue* queue = core_.state().queue(id_);
  if (queue == nullptr || queue->empty()) return;
  writing_ = true;
  in_flight_ = queue->front();
  ws_.binary(in_flight_.binary);
  const std::array<net::const_buffer, 2> buffers{
      net::buffer(in_flight_.header.data(), in_flight_.header_size),
      net::buffer(*in_flight_.payload)};
  ws_.async_write(buffers, [self = shared_from_this()](beast::error_code ec, std::size_t) {
    self->OnWrite(ec);
  });
}

void WsSession::OnWrite(beast::error_code ec) {
  writing_ = false;
  in_flight_ = {};
  if (OutgoingQueue* queue = core_.state().queue(id_)) queue->Pop();  // gone once closing
  if (ec) {
    Finish(ec);
    return;
  }
  WriteNext();
}

void WsSession::Read() {
  ws_.async_read(
      in_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRead(ec); });
}

void WsSession::OnRead(beast::error_code ec) {
  if (ec) {
    Finish(ec);
    return;
  }
  // After our close frame only the client's close matters: read on until it.
  if (!closing_) {
    const auto violation =
        core_.state().Receive(id_, ws_.got_binary(), beast::buffers_to_string(in_.data()));
    if (violation) {
      spdlog::warn("view server: client {} ({}): closing ({}): {}", id_, remote_,
                   violation->close_code, violation->reason);
      Close(violation->close_code, violation->reason);
    } else {
      WriteNext();  // a status or a latched message may be queued
    }
  }
  in_.consume(in_.size());
  Read();
}

void WsSession::Close(std::uint16_t code, const std::string& reason) {
  if (closing_) return;
  closing_ = true;
  core_.state().Disconnect(id_);
  // A client that does not read cannot take the close frame either: cut it
  // off after the grace period.
  close_deadline_.expires_after(kCloseGrace);
  close_deadline_.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (!ec) self->Cut();
  });
  ws_.async_close(websocket::close_reason(static_cast<websocket::close_code>(code), reason),
                  [self = shared_from_this()](beast::error_code ec) {
                    if (ec) self->Cut();
                  });
}

void WsSession::Cut() {
  beast::error_code ignored;
  beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
  beast::get_lowest_layer(ws_).socket().close(ignored);
}

void WsSession::Finish(beast::error_code ec) {
  if (finished_) return;
  finished_ = true;
  close_deadline_.cancel();
  Cut();
  core_.Leave(id_);
  const bool clean = ec == websocket::error::closed || ec == net::error::operation_aborted;
  spdlog::info("view server: client {} ({}) gone{}{}", id_, remote_, clean ? "" : ": ",
               clean ? "" : ec.message());
}

/// One plain HTTP connection: requests until it closes, or its upgrade to a
/// WebSocket session.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(ServerCore& core, tcp::socket&& socket)
      : core_(core), remote_(Remote(socket)), stream_(std::move(socket)) {}

  void Read();
  void Cut() {
    if (upgraded_) return;  // the stream is the WebSocket session's now
    beast::error_code ignored;
    stream_.socket().close(ignored);
  }

 private:
  void OnRead(beast::error_code ec);
  void Upgrade(Request req);
  void Reply(const Request& req, HttpReply reply);

  ServerCore& core_;
  const std::string remote_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  bool upgraded_ = false;
};

void HttpSession::Read() {
  parser_.emplace();
  parser_->body_limit(kHttpBodyLimit);
  stream_.expires_after(kHttpTimeout);
  http::async_read(
      stream_, buffer_, *parser_,
      [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRead(ec); });
}

void HttpSession::OnRead(beast::error_code ec) {
  if (ec) {
    if (ec != http::error::end_of_stream && ec != beast::error::timeout &&
        ec != net::error::operation_aborted) {
      spdlog::debug("view server: HTTP from {}: {}", remote_, ec.message());
    }
    Cut();
    return;
  }
  Request req = parser_->release();
  if (websocket::is_upgrade(req)) {
    Upgrade(std::move(req));
    return;
  }
  HttpReply reply = core_.Route(req.method_string(), req.target());
  Reply(req, std::move(reply));
}

void HttpSession::Upgrade(Request req) {
  if (!OffersSubprotocol(req[http::field::sec_websocket_protocol])) {
    req.keep_alive(false);
    Reply(req, {400, "text/plain; charset=utf-8",
                fmt::format("a WebSocket client must offer the subprotocol {}\n", kSubprotocol)});
    return;
  }
  stream_.expires_never();  // the WebSocket stream keeps its own time-outs
  upgraded_ = true;
  auto ws = std::make_shared<WsSession>(core_, std::move(stream_), core_.NextClientId(), remote_);
  ws->Start(req);
}

void HttpSession::Reply(const Request& req, HttpReply reply) {
  auto res = std::make_shared<http::response<http::string_body>>(
      static_cast<http::status>(reply.status), req.version());
  res->set(http::field::server, core_.name());
  res->set(http::field::content_type, reply.content_type);
  res->set(http::field::cache_control, "no-cache");
  if (reply.status == 405) res->set(http::field::allow, "GET, HEAD");
  res->keep_alive(req.keep_alive());
  if (req.method() == http::verb::head) {
    res->content_length(reply.body.size());  // the size a GET would have, no body
  } else {
    res->body() = std::move(reply.body);
    res->prepare_payload();
  }
  http::async_write(stream_, *res,
                    [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
                      if (ec || res->need_eof()) {
                        beast::error_code ignored;
                        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                        return;
                      }
                      self->Read();
                    });
}

ServerCore::ServerCore(const std::string& address, std::uint16_t port, std::string name, Page page,
                       ServerOptions options)
    : acceptor_(ioc_),
      accept_retry_(ioc_),
      work_(net::make_work_guard(ioc_)),
      name_(name),
      page_(std::move(page)),
      state_(std::move(name),
             std::to_string(std::chrono::system_clock::now().time_since_epoch().count()),
             options.client_queue),
      poll_(ioc_) {
  Listen(address, port);
  Accept();
  thread_ = std::thread([this] { Run(); });
}

ServerCore::~ServerCore() {
  net::post(ioc_, [this] { Shutdown(); });
  work_.reset();
  {
    std::unique_lock lock(done_mu_);
    if (!done_cv_.wait_for(lock, kStopWait, [this] { return done_; })) ioc_.stop();
  }
  thread_.join();
}

void ServerCore::Listen(const std::string& address, std::uint16_t port) {
  const std::string where = FormatListen(address, port);
  beast::error_code ec;
  const auto ip = net::ip::make_address(address, ec);
  if (ec) {
    throw std::runtime_error(
        fmt::format("cannot listen on {}: bad address ({})", where, ec.message()));
  }
  const tcp::endpoint endpoint(ip, port);
  const auto check = [&] {
    if (ec) throw std::runtime_error(fmt::format("cannot listen on {}: {}", where, ec.message()));
  };
  acceptor_.open(endpoint.protocol(), ec);
  check();
  // Lets a restarted server take its port while old connections linger in
  // TIME_WAIT; a port another socket listens on is still refused.
  acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  check();
  acceptor_.bind(endpoint, ec);
  check();
  acceptor_.listen(net::socket_base::max_listen_connections, ec);
  check();
  port_ = acceptor_.local_endpoint().port();
}

void ServerCore::Accept() {
  acceptor_.async_accept(ioc_, [this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
    if (ec) {  // out of descriptors, say: try again shortly rather than spin
      spdlog::warn("view server: accept: {}", ec.message());
      accept_retry_.expires_after(kAcceptRetry);
      accept_retry_.async_wait([this](beast::error_code e) {
        if (!e) Accept();
      });
      return;
    }
    beast::error_code ignored;
    socket.set_option(tcp::no_delay(true), ignored);
    auto session = std::make_shared<HttpSession>(*this, std::move(socket));
    std::erase_if(http_, [](const std::weak_ptr<HttpSession>& w) { return w.expired(); });
    http_.push_back(session);
    session->Read();
    Accept();
  });
}

void ServerCore::Run() {
  for (;;) {
    try {
      ioc_.run();
      break;
    } catch (const std::exception& e) {  // a handler failed: log it, serve on
      spdlog::error("view server: {}", e.what());
    }
  }
  {
    const std::lock_guard lock(done_mu_);
    done_ = true;
  }
  done_cv_.notify_all();
}

void ServerCore::Shutdown() {
  beast::error_code ignored;
  acceptor_.close(ignored);
  accept_retry_.cancel();
  poll_.cancel();
  stopping_ = true;
  std::vector<std::shared_ptr<WsSession>> sessions;
  for (const auto& [id, s] : sessions_) sessions.push_back(s);
  for (const auto& s : sessions) s->Close(kCloseGoingAway, "server stopping");
  for (const auto& w : http_) {
    if (const auto h = w.lock()) h->Cut();
  }
}

std::uint32_t ServerCore::Advertise(const ChannelSpec& spec) {
  const std::uint32_t id = next_channel_.fetch_add(1, std::memory_order_relaxed);
  Push(AdvertiseCommand{id, spec});
  return id;
}

void ServerCore::Publish(std::uint32_t channel, std::uint64_t log_time_ns,
                         std::span<const std::byte> payload) {
  // One copy of the payload, shared by every client it goes to.
  Push(PublishCommand{channel, log_time_ns,
                      std::make_shared<const std::string>(
                          reinterpret_cast<const char*>(payload.data()), payload.size())});
}

void ServerCore::Push(Command command) {
  const auto pushed = inbox_.Push(std::move(command));
  if (!pushed.accepted) refused_.fetch_add(1, std::memory_order_relaxed);
  if (pushed.wake) net::post(ioc_, [this] { Flush(); });
}

void ServerCore::Flush() {
  if (stopping_) return;
  inbox_.Take(batch_);
  idle_polls_ = batch_.empty() ? idle_polls_ + 1 : 0;
  for (Command& c : batch_) {
    std::visit(
        Overloaded{[this](AdvertiseCommand& a) { state_.Advertise(a.channel, std::move(a.spec)); },
                   [this](const UnadvertiseCommand& u) { state_.Unadvertise(u.channel); },
                   [this](const PublishCommand& p) {
                     state_.Publish(p.channel, p.log_time_ns, p.payload);
                   }},
        c);
  }
  batch_.clear();  // the payloads now live in the queues that took them
  state_dropped_.store(state_.dropped(), std::memory_order_relaxed);
  for (const auto& [id, s] : sessions_) s->WriteNext();
  if (idle_polls_ >= kIdlePolls && inbox_.Sleep()) return;  // the next Push posts a Flush
  poll_.expires_after(kPollPeriod);
  poll_.async_wait([this](beast::error_code ec) {
    if (!ec) Flush();
  });
}

void ServerCore::SetApiHandler(ApiHandler handler) {
  const std::lock_guard lock(api_mu_);
  api_ = std::move(handler);
}

HttpReply ServerCore::Route(std::string_view method, std::string_view target) {
  ApiHandler api;
  {
    const std::lock_guard lock(api_mu_);
    api = api_;
  }
  return RouteHttp(method, target, page_, api);
}

std::vector<ClientStats> ServerCore::clients() {
  if (std::this_thread::get_id() == thread_.get_id()) return state_.clients();
  // Asked of the I/O thread; a promise it never gets to is broken, not waited on forever.
  auto promise = std::make_shared<std::promise<std::vector<ClientStats>>>();
  auto future = promise->get_future();
  net::post(ioc_, [this, promise] { promise->set_value(state_.clients()); });
  try {
    return future.get();
  } catch (const std::future_error&) {
    return {};
  }
}

void ServerCore::Join(const std::shared_ptr<WsSession>& s) {
  if (stopping_) {
    s->Close(kCloseGoingAway, "server stopping");
    return;
  }
  sessions_.emplace(s->id(), s);
  state_.Connect(s->id(), s->remote());
  spdlog::info("view server: client {} ({}) connected", s->id(), s->remote());
  s->WriteNext();
}

void ServerCore::Leave(std::uint64_t id) {
  state_.Disconnect(id);
  sessions_.erase(id);
}

}  // namespace detail

FoxgloveServer::FoxgloveServer(const std::string& address, std::uint16_t port,
                               std::string server_name, Page page, ServerOptions options)
    : core_(std::make_unique<detail::ServerCore>(address, port, std::move(server_name),
                                                 std::move(page), options)) {}

FoxgloveServer::~FoxgloveServer() = default;

std::uint16_t FoxgloveServer::port() const noexcept { return core_->port(); }

std::uint32_t FoxgloveServer::Advertise(const ChannelSpec& spec) { return core_->Advertise(spec); }

void FoxgloveServer::Unadvertise(std::uint32_t channel) { core_->Unadvertise(channel); }

void FoxgloveServer::Publish(std::uint32_t channel, std::uint64_t log_time_ns,
                             std::span<const std::byte> payload) {
  core_->Publish(channel, log_time_ns, payload);
}

void FoxgloveServer::SetApiHandler(ApiHandler handler) { core_->SetApiHandler(std::move(handler)); }

std::uint64_t FoxgloveServer::dropped() const noexcept { return core_->dropped(); }

std::vector<ClientStats> FoxgloveServer::clients() const { return core_->clients(); }

}  // namespace shoal::view
