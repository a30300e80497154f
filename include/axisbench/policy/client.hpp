#pragma once
// Websocket client of an openpi-compatible policy server (DESIGN.md, "Wire protocol").
//
// One connection, one request at a time: Infer() (or Send() then Receive()) sends the
// observation as one binary frame and waits for one reply frame. After the handshake the server sends one metadata frame.
// A text frame from the server is an error message (openpi sends the traceback, then closes).
//
// Timeouts and stale replies: when a request times out, the client closes the socket at once
// and marks itself disconnected, so a reply that arrives late can never be read as the answer
// to a later request; the next Infer() connects again (new handshake, new metadata). Every
// other failure that leaves the connection unusable (closed by the server, a server error
// frame, a network error) does the same. A malformed reply leaves the connection usable.

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "axisbench/core/error.hpp"
#include "axisbench/policy/value.hpp"

namespace axisbench::policy {

// A policy server did not answer in time.
class TimeoutError : public Error {
 public:
  using Error::Error;
};

struct ClientOptions {
  // How long to wait for the server to accept the connection, complete the websocket
  // handshake and send its metadata, in seconds. "Connection refused" is retried every
  // retry_interval_s until then, so a client may start before its server is up.
  double connect_timeout_s = 120.0;
  double retry_interval_s = 0.1;
  // How long one Infer() may take from sending to the complete reply, in seconds (generous by
  // default: a server's first call may compile its model).
  double request_timeout_s = 60.0;
  // Largest reply (or metadata frame) accepted, in bytes.
  size_t max_message_bytes = size_t{64} << 20;
};

// A parsed "ws://host[:port][/path]" address (port 80 when absent, path "/" when absent).
struct WebsocketUrl {
  std::string host;  // without brackets for an IPv6 literal
  std::string port;
  std::string target;
};
// Throws InputError "<name> \"<url>\": ..." for another scheme or a malformed address (`name`
// is what the user calls it, e.g. the flag that gave it).
WebsocketUrl ParseWebsocketUrl(std::string_view url, std::string_view name = "policy url");

// Time split of the last Infer(), in seconds.
struct InferTiming {
  double encode_s = 0;      // observation -> msgpack
  double round_trip_s = 0;  // first byte sent -> last byte of the reply received
  double decode_s = 0;      // msgpack -> reply map
  size_t request_bytes = 0;
  size_t reply_bytes = 0;
};

class PolicyClient {
 public:
  // Connects to `url` (waiting for the server up to options.connect_timeout_s) and reads the
  // metadata frame. Throws InputError for a bad url or metadata that is not a msgpack map,
  // TimeoutError "policy server at <url>: no server answered within <t> s (<last error>)",
  // Error "policy server at <url>: ..." when the handshake fails or the server sends an error.
  explicit PolicyClient(std::string url, ClientOptions options = {});
  ~PolicyClient();  // closes the connection (a close frame, bounded to one second)
  PolicyClient(PolicyClient&&) noexcept;  // a moved-from client may only be destroyed
  PolicyClient& operator=(PolicyClient&&) noexcept;

  const std::string& url() const;
  const ClientOptions& options() const;
  // The metadata of the current connection (from the last connect).
  const Map& metadata() const;
  bool connected() const;

  // Sends `observation` and returns the server's reply map, connecting again first (as the
  // constructor does, with its waiting and errors) if the last call lost the connection. Throws
  //  - TimeoutError "policy server at <url>: no reply within <t> s" (the connection is closed),
  //  - Error "policy server at <url>: server error: <text>" for a text frame,
  //  - Error "policy server at <url>: connection closed: <reason>" when the server closed it or
  //    went away,
  //  - Error "policy server at <url>: a message exceeds the maximum of <n> bytes",
  //  - InputError "policy reply: ..." for a reply that does not decode or is not a map,
  //  - InputError "policy request: <key>: ..." for an invalid ndarray in `observation`.
  Map Infer(const Map& observation);

  // Infer() in two halves, so a caller can work while the server computes: Send() encodes and
  // writes the request (throwing what Infer throws for the connection and the write), Receive()
  // waits for its reply until request_timeout_s after the send (throwing what Infer throws for
  // the reply). At most one request is in flight per client; a second Send() before Receive()
  // is a programming error.
  void Send(const Map& observation);
  Map Receive();
  bool in_flight() const;

  // Time split of the last successful Infer().
  const InferTiming& last_timing() const;

  // Closes the connection (a close frame, bounded to one second); the next Infer() reconnects.
  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace axisbench::policy
