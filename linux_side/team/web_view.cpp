// WebView implementation over cpp-httplib; see web_view.hpp. Routes:
//   GET  /               the page (web/index.html, embedded at configure time)
//   GET  /api/snapshot   the newest snapshot (JSON)
//   GET  /api/events     Server-Sent Events: one "data: <snapshot>" per publish()
//   POST /api/control    replay controls (404 in live mode)
#include "linux_side/team/web_view.hpp"

#include <httplib.h>

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <random>
#include <thread>

#include "reflex_web_page.hpp"  // kWebPage: web/index.html

namespace reflex::team {

Result<WebOptions> parse_web_address(const std::string& addr_port, WebOptions base) {
  std::string host = base.host, port = addr_port;
  if (const auto colon = addr_port.rfind(':'); colon != std::string::npos) {
    host = addr_port.substr(0, colon);
    port = addr_port.substr(colon + 1);
    if (host.size() > 1 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
    if (host.empty()) host = base.host;
  }
  try {
    std::size_t used = 0;
    const int p = std::stoi(port, &used);
    if (used != port.size() || p < 0 || p > 65535) throw std::out_of_range(port);
    base.host = host;
    base.port = p;
    return base;
  } catch (const std::exception&) {
    return fail(Errc::invalid_argument, "--web " + addr_port + ": expected [ADDR:]PORT with PORT in 0..65535");
  }
}

bool is_loopback(const std::string& host) noexcept {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

struct WebView::Impl {
  WebOptions opt;
  httplib::Server srv;
  std::thread thread;
  int port = -1;
  std::mutex mu;
  std::condition_variable cv;
  std::string latest = "{}";
  std::uint64_t seq = 0;
  bool stopping = false;
  std::atomic<unsigned long long> served{0};

  bool authorised(const httplib::Request& req) const {
    if (opt.token.empty()) return true;
    if (req.has_param("token") && req.get_param_value("token") == opt.token) return true;
    return req.get_header_value("Authorization") == "Bearer " + opt.token;
  }
  void routes();
};

void WebView::Impl::routes() {
  srv.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (authorised(req)) return httplib::Server::HandlerResponse::Unhandled;
    res.status = 401;
    res.set_content("reflex-monitor: this address needs the token printed at start-up (?token=...)\n", "text/plain");
    return httplib::Server::HandlerResponse::Handled;
  });
  srv.Get("/", [this](const httplib::Request&, httplib::Response& res) {
    ++served;
    res.set_header("Cache-Control", "no-store");
    res.set_content(kWebPage, "text/html; charset=utf-8");
  });
  srv.Get("/api/snapshot", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard lk(mu);
    res.set_header("Cache-Control", "no-store");
    res.set_content(latest, "application/json");
  });
  srv.Get("/api/events", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider("text/event-stream", [this, last = std::uint64_t{0}](std::size_t, httplib::DataSink& sink) mutable {
      std::unique_lock lk(mu);
      cv.wait_for(lk, std::chrono::seconds(1), [&] { return stopping || seq != last; });
      if (stopping) return false;
      if (seq == last) {  // nothing new for a second: a comment keeps proxies and the browser patient
        lk.unlock();
        static constexpr char kKeepAlive[] = ": keep-alive\n\n";
        return sink.write(kKeepAlive, sizeof kKeepAlive - 1);
      }
      std::string msg = "data: " + latest + "\n\n";
      last = seq;
      lk.unlock();
      return sink.write(msg.data(), msg.size());
    });
  });
  srv.Post("/api/control", [this](const httplib::Request& req, httplib::Response& res) {
    if (!opt.control) {
      res.status = 404;
      res.set_content("live mode: nothing to control\n", "text/plain");
      return;
    }
    const std::string cmd = req.has_param("cmd") ? req.get_param_value("cmd") : "";
    double value = 0;
    try {
      if (req.has_param("value")) value = std::stod(req.get_param_value("value"));
    } catch (const std::exception&) {
      res.status = 400;
      res.set_content("value: not a number\n", "text/plain");
      return;
    }
    const std::string err = opt.control(cmd, value);
    res.status = err.empty() ? 200 : 400;
    res.set_content(err.empty() ? "ok\n" : err + "\n", "text/plain");
  });
}

Result<std::unique_ptr<WebView>> WebView::start(WebOptions opt) {
  auto impl = std::make_unique<Impl>();
  if (!is_loopback(opt.host) && opt.token.empty()) {
    std::random_device rd;
    char t[33];
    std::snprintf(t, sizeof t, "%08x%08x%08x%08x", rd(), rd(), rd(), rd());
    opt.token = t;
  }
  impl->opt = std::move(opt);
  impl->routes();
  const auto& o = impl->opt;
  impl->port = o.port == 0 ? impl->srv.bind_to_any_port(o.host) : (impl->srv.bind_to_port(o.host, o.port) ? o.port : -1);
  if (impl->port < 0)
    return fail(Errc::io, "--web: cannot bind " + o.host + ":" + std::to_string(o.port) + " (in use, or not an address of this host)");
  Impl* p = impl.get();
  impl->thread = std::thread([p] { p->srv.listen_after_bind(); });
  return std::unique_ptr<WebView>(new WebView(std::move(impl)));
}

WebView::WebView(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}

WebView::~WebView() {
  {
    std::lock_guard lk(impl_->mu);
    impl_->stopping = true;
  }
  impl_->cv.notify_all();
  impl_->srv.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

void WebView::publish(std::string snapshot_json) {
  {
    std::lock_guard lk(impl_->mu);
    impl_->latest = std::move(snapshot_json);
    ++impl_->seq;
  }
  impl_->cv.notify_all();
}

int WebView::port() const noexcept { return impl_->port; }
const std::string& WebView::token() const noexcept { return impl_->opt.token; }
unsigned long long WebView::clients_served() const noexcept { return impl_->served.load(); }

std::string WebView::url() const {
  const auto& h = impl_->opt.host;
  const std::string host = h.find(':') != std::string::npos ? "[" + h + "]" : h;
  return "http://" + host + ":" + std::to_string(impl_->port) + "/" + (impl_->opt.token.empty() ? "" : "?token=" + impl_->opt.token);
}

}  // namespace reflex::team
