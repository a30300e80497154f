// The only translation unit that includes Beast (it compiles slowly).
#include "axisbench/policy/client.hpp"

#include <algorithm>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdio>
#include <thread>

#include "axisbench/core/resources.hpp"
#include "axisbench/policy/codec.hpp"

namespace axisbench::policy {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;
using WsStream = websocket::stream<tcp::socket>;

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

Clock::duration ToDuration(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

double SecondsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

constexpr size_t kWriteBufferBytes = size_t{64} << 10;

bool IsRetryable(const beast::error_code& ec) {
  return ec == net::error::connection_refused || ec == net::error::connection_reset ||
         ec == net::error::connection_aborted;
}

}  // namespace

WebsocketUrl ParseWebsocketUrl(std::string_view url, std::string_view name) {
  const auto fail = [&](const std::string& what) -> void {
    throw InputError(std::string(name) + " \"" + std::string(url) + "\": " + what);
  };
  if (url.starts_with("wss://")) fail("wss:// (TLS) is not supported, use ws://");
  if (!url.starts_with("ws://")) fail("expected ws://host[:port][/path]");
  const std::string_view rest = url.substr(5);
  const size_t slash = rest.find('/');
  const std::string_view authority = rest.substr(0, slash);
  WebsocketUrl out;
  out.target = slash == std::string_view::npos ? "/" : std::string(rest.substr(slash));
  std::string_view port;
  if (authority.starts_with('[')) {  // [IPv6]:port
    const size_t close = authority.find(']');
    if (close == std::string_view::npos) fail("unclosed '[' in the host");
    out.host = std::string(authority.substr(1, close - 1));
    const std::string_view after = authority.substr(close + 1);
    if (!after.empty() && !after.starts_with(':')) fail("expected ':port' after ']'");
    if (!after.empty()) port = after.substr(1);
  } else {
    const size_t colon = authority.find(':');
    out.host = std::string(authority.substr(0, colon));
    if (colon != std::string_view::npos) port = authority.substr(colon + 1);
  }
  if (out.host.empty()) fail("no host");
  if (port.empty()) {
    out.port = "80";
  } else {
    if (port.size() > 5 || port.find_first_not_of("0123456789") != std::string_view::npos ||
        std::stoi(std::string(port)) < 1 || std::stoi(std::string(port)) > 65535) {
      fail("bad port \"" + std::string(port) + "\"");
    }
    out.port = std::string(port);
  }
  return out;
}

struct PolicyClient::Impl {
  std::string url;
  WebsocketUrl address;
  ClientOptions options;
  net::io_context ioc;  // declared before `ws`, which refers to it
  std::unique_ptr<WsStream> ws;
  beast::flat_buffer buffer;
  Encoder encoder;
  Map metadata;
  InferTiming timing;

  std::string Where() const { return "policy server at " + url; }

  DecodeLimits Limits() const { return {.max_message_bytes = options.max_message_bytes}; }

  // Starts one asynchronous operation through `start(handler)` and runs the I/O until its
  // handler has run or `deadline` has passed. On the deadline, closes the socket (which
  // aborts the operation), lets the aborted handler run, and returns false.
  template <typename Start>
  bool Run(Clock::time_point deadline, tcp::socket& socket, beast::error_code& ec, Start&& start) {
    bool done = false;
    start([&done, &ec](beast::error_code e, auto&&...) {
      ec = e;
      done = true;
    });
    ioc.restart();
    while (!done) {
      if (ioc.run_one_until(deadline) == 0) {
        if (Clock::now() >= deadline) {
          // What arrived in time counts even when the caller comes for it late (a worker
          // collects one group's reply after stepping the other): run what is ready now.
          ioc.poll();
          break;
        }
        AXB_CHECK(!ioc.stopped(), "websocket I/O ran out of work before its handler ran");
      }
    }
    if (done) return true;
    beast::error_code ignored;  // closing a socket we abandon; its failure changes nothing
    socket.close(ignored);
    ioc.restart();
    ioc.run();  // the aborted handler refers to `done` and `ec`: it must run before we return
    return false;
  }

  // Drops the connection without a close handshake: nothing more is read from this socket.
  void Disconnect() {
    in_flight = false;
    if (!ws) return;
    beast::error_code ignored;  // see Run()
    ws->next_layer().close(ignored);
    if (write_pending) {  // the aborted write's handler refers to this object: let it run
      ioc.restart();
      ioc.run();
      write_pending = false;
    }
    ws.reset();
  }

  // "connection closed: ..." with the server's close code and reason when it sent one.
  std::string ClosedMessage(const beast::error_code& ec) const {
    std::string what = Where() + ": connection closed: ";
    if (ec == websocket::error::closed && ws) {
      const websocket::close_reason& reason = ws->reason();
      what += "the server closed it (code " + std::to_string(reason.code);
      if (!reason.reason.empty()) {
        what += ", \"" + std::string(reason.reason.data(), reason.reason.size()) + "\"";
      }
      what += ")";
    } else {
      what += ec.message();
    }
    return what;
  }

  // Reads one frame into `buffer`; throws for a timeout, a closed connection or a text frame
  // (the server's error message). Any failure leaves the client disconnected.
  void ReadFrame(Clock::time_point deadline, const std::string& timeout_what) {
    beast::error_code ec;
    buffer.clear();
    if (!Run(deadline, ws->next_layer(), ec,
             [&](auto handler) { ws->async_read(buffer, std::move(handler)); })) {
      Disconnect();
      throw TimeoutError(Where() + ": " + timeout_what);
    }
    if (ec == websocket::error::message_too_big) {
      Disconnect();
      throw Error(Where() + ": a message exceeds the maximum of " +
                  std::to_string(options.max_message_bytes) + " bytes");
    }
    if (ec) {
      const std::string what = ClosedMessage(ec);
      Disconnect();
      throw Error(what);
    }
    if (!ws->got_binary()) {
      const std::string text = beast::buffers_to_string(buffer.cdata());
      Disconnect();
      throw Error(Where() + ": server error: " + text);
    }
  }

  std::span<const uint8_t> BufferBytes() const {
    return {static_cast<const uint8_t*>(buffer.cdata().data()), buffer.cdata().size()};
  }

  void Connect() {
    Disconnect();
    const Clock::time_point deadline = Clock::now() + ToDuration(options.connect_timeout_s);
    const std::string waited = Seconds(options.connect_timeout_s) + " s";
    beast::error_code ec;
    tcp::resolver resolver(ioc);
    const tcp::resolver::results_type endpoints = resolver.resolve(address.host, address.port, ec);
    if (ec) {
      throw Error(Where() + ": cannot resolve host \"" + address.host + "\": " + ec.message());
    }
    auto stream = std::make_unique<WsStream>(ioc);
    std::string refused;  // why the last attempt failed, for the timeout message
    const auto timed_out = [&] {
      return TimeoutError(Where() + ": no server answered within " + waited +
                          (refused.empty() ? "" : " (" + refused + ")"));
    };
    while (true) {
      const bool in_time = Run(deadline, stream->next_layer(), ec, [&](auto handler) {
        net::async_connect(stream->next_layer(), endpoints, std::move(handler));
      });
      if (!in_time) throw timed_out();
      if (!ec) break;
      if (!IsRetryable(ec)) throw Error(Where() + ": cannot connect: " + ec.message());
      refused = ec.message();
      const Clock::time_point now = Clock::now();
      if (now >= deadline) throw timed_out();
      std::this_thread::sleep_for(std::min(ToDuration(options.retry_interval_s), deadline - now));
      stream = std::make_unique<WsStream>(ioc);
    }
    stream->next_layer().set_option(tcp::no_delay(true));
    stream->set_option(websocket::stream_base::decorator([](websocket::request_type& request) {
      request.set(beast::http::field::user_agent, "axisbench/" + core::Version());
    }));
    stream->read_message_max(options.max_message_bytes);
    stream->auto_fragment(false);  // one frame per message: the server reassembles nothing
    // A client masks what it sends, through this buffer, one write call per buffer-full.
    stream->write_buffer_bytes(kWriteBufferBytes);
    stream->binary(true);
    const bool ipv6 = address.host.find(':') != std::string::npos;
    const std::string host_header =
        (ipv6 ? "[" + address.host + "]" : address.host) + ":" + address.port;
    if (!Run(deadline, stream->next_layer(), ec, [&](auto handler) {
          stream->async_handshake(host_header, address.target, std::move(handler));
        })) {
      throw TimeoutError(Where() + ": websocket handshake not done within " + waited);
    }
    if (ec) throw Error(Where() + ": websocket handshake failed: " + ec.message());
    ws = std::move(stream);
    ReadFrame(deadline, "no metadata frame within " + waited);
    Value meta;
    try {
      meta = Decode(BufferBytes(), "policy metadata", Limits());
      if (!meta.is_map()) {
        throw InputError("policy metadata: expected a map, got " + meta.Describe());
      }
    } catch (...) {
      Disconnect();  // a connection without metadata is not usable
      throw;
    }
    metadata = std::move(meta.AsMap());
  }

  // Deadline and start of the request in flight (Send done, Receive not yet).
  Clock::time_point sent_at, reply_deadline;
  double encode_s = 0;
  size_t request_bytes = 0;
  bool in_flight = false;

  std::string NoReply() const {
    return "no reply within " + Seconds(options.request_timeout_s) +
           " s (connection dropped; the next request reconnects)";
  }

  // The request's write, started by Send and finished by Receive (or abandoned by Disconnect).
  bool write_pending = false;
  beast::error_code write_ec;

  void Send(const Map& observation) {
    AXB_CHECK(!in_flight, "PolicyClient::Send while a request is in flight");
    if (!ws) Connect();
    const Clock::time_point t0 = Clock::now();
    const std::span<const uint8_t> request = encoder.Encode(observation, "policy request");
    sent_at = Clock::now();
    encode_s = SecondsBetween(t0, sent_at);
    request_bytes = request.size();
    reply_deadline = sent_at + ToDuration(options.request_timeout_s);
    // The write is started, and given what the socket takes at once; the rest goes in
    // Receive(), so a large batch does not hold the caller while the server reads it.
    write_pending = true;
    write_ec = {};
    ws->async_write(net::buffer(request.data(), request.size()),
                    [this](beast::error_code e, size_t) {
                      write_ec = e;
                      write_pending = false;
                    });
    ioc.restart();
    ioc.poll();
    in_flight = true;
  }

  // Runs the I/O until the request's write is done or the reply deadline passes.
  void FinishWrite() {
    ioc.restart();
    while (write_pending) {
      if (ioc.run_one_until(reply_deadline) == 0 && Clock::now() >= reply_deadline) {
        ioc.poll();  // as in Run()
        break;
      }
    }
    if (write_pending) {
      Disconnect();
      throw TimeoutError(Where() + ": " + NoReply());
    }
    if (write_ec) {
      const std::string what = ClosedMessage(write_ec);
      Disconnect();
      throw Error(what);
    }
  }

  Map Receive() {
    AXB_CHECK(in_flight, "PolicyClient::Receive without a request in flight");
    in_flight = false;
    FinishWrite();
    ReadFrame(reply_deadline, NoReply());
    const Clock::time_point t2 = Clock::now();
    Value reply = Decode(BufferBytes(), "policy reply", Limits());
    if (!reply.is_map()) throw InputError("policy reply: expected a map, got " + reply.Describe());
    const Clock::time_point t3 = Clock::now();
    timing = {.encode_s = encode_s,
              .round_trip_s = SecondsBetween(sent_at, t2),
              .decode_s = SecondsBetween(t2, t3),
              .request_bytes = request_bytes,
              .reply_bytes = buffer.size()};
    return std::move(reply.AsMap());
  }

  void Close() {
    if (write_pending) Disconnect();  // no close frame while a write is unfinished
    in_flight = false;
    if (!ws) return;
    beast::error_code ec;
    // A polite close frame, bounded: a server that does not answer is dropped anyway, and
    // either way the connection is gone afterwards, so the outcome is not reported.
    Run(Clock::now() + std::chrono::seconds(1), ws->next_layer(), ec,
        [&](auto handler) { ws->async_close(websocket::close_code::normal, std::move(handler)); });
    Disconnect();
  }
};

PolicyClient::PolicyClient(std::string url, ClientOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->address = ParseWebsocketUrl(url);
  impl_->url = std::move(url);
  impl_->options = options;
  impl_->Connect();
}

PolicyClient::~PolicyClient() {
  if (impl_) impl_->Close();
}

PolicyClient::PolicyClient(PolicyClient&&) noexcept = default;
PolicyClient& PolicyClient::operator=(PolicyClient&& other) noexcept {
  if (this != &other) {
    if (impl_) impl_->Close();
    impl_ = std::move(other.impl_);
  }
  return *this;
}

const std::string& PolicyClient::url() const { return impl_->url; }
const ClientOptions& PolicyClient::options() const { return impl_->options; }
const Map& PolicyClient::metadata() const { return impl_->metadata; }
bool PolicyClient::connected() const { return impl_->ws != nullptr; }
Map PolicyClient::Infer(const Map& observation) {
  impl_->Send(observation);
  return impl_->Receive();
}
void PolicyClient::Send(const Map& observation) { impl_->Send(observation); }
Map PolicyClient::Receive() { return impl_->Receive(); }
bool PolicyClient::in_flight() const { return impl_->in_flight; }
const InferTiming& PolicyClient::last_timing() const { return impl_->timing; }
void PolicyClient::Close() { impl_->Close(); }

}  // namespace axisbench::policy
