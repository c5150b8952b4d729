// WebView: reflex-monitor's live page — an HTTP server (cpp-httplib from Debian) serving one
// embedded page (web/index.html) and pushing each TeamView snapshot to it by Server-Sent Events.
// Guarantees: bound to 127.0.0.1 unless told otherwise; any other address requires a token on
// every request (?token= or "Authorization: Bearer"), generated when none is given; the monitor
// loop never blocks on a client (publish() swaps one string under a mutex; each client's stream
// waits on its own thread).
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "shared/error.hpp"

namespace reflex::team {

struct WebOptions {
  std::string host = "127.0.0.1";
  int port = 8765;          // 0: any free port (port() tells which)
  std::string token;        // required when host is not a loopback address (generated if empty)
  /// Replay controls (POST /api/control?cmd=pause|play|seek|speed&value=X); empty in live mode.
  /// Returns an error text, empty on success.
  std::function<std::string(const std::string& cmd, double value)> control;
};

/// "127.0.0.1:8765" / ":8765" / "0.0.0.0:80" / "8765" -> host, port. Error names what is wrong.
Result<WebOptions> parse_web_address(const std::string& addr_port, WebOptions base = {});
/// Whether `host` is a loopback address (127.0.0.0/8, ::1, localhost).
bool is_loopback(const std::string& host) noexcept;

class WebView {
 public:
  /// [init-only] Bind and start serving on a thread of its own. Fails (with the address) when
  /// the address cannot be bound.
  static Result<std::unique_ptr<WebView>> start(WebOptions opt);
  ~WebView();
  WebView(const WebView&) = delete;
  WebView& operator=(const WebView&) = delete;

  /// [non-rt] The newest snapshot (JSON text) for every client.
  void publish(std::string snapshot_json);
  int port() const noexcept;
  const std::string& token() const noexcept;
  /// The URL to open (with the token when one is needed).
  std::string url() const;
  unsigned long long clients_served() const noexcept;

 private:
  struct Impl;
  explicit WebView(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace reflex::team
