// websocketpp 0.8 on standalone asio (Debian libwebsocketpp-dev + libasio-dev).
#ifndef ASIO_STANDALONE
#define ASIO_STANDALONE
#endif
#include "nudge/console/server.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace nudge::console {

namespace fs = std::filesystem;
using WsServer = websocketpp::server<websocketpp::config::asio>;
using websocketpp::connection_hdl;

std::string_view mime_type(const fs::path& file) {
  const auto ext = file.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".ico") return "image/x-icon";
  return "application/octet-stream";
}

std::optional<fs::path> resolve_static(const fs::path& root, std::string_view path) {
  if (root.empty() || path.empty() || path.front() != '/') return std::nullopt;
  if (path.find('\0') != std::string_view::npos || path.find('\\') != std::string_view::npos) return std::nullopt;
  std::string rel(path.substr(1));
  if (rel.empty() || rel.back() == '/') rel += "index.html";
  fs::path p = fs::path(rel).lexically_normal();
  if (p.empty() || p.is_absolute()) return std::nullopt;
  for (const auto& part : p)
    if (part == "..") return std::nullopt;
  return root / p;
}

namespace {
// Cookie value `name` from a Cookie header.
std::optional<std::string> cookie_value(const std::string& header, std::string_view name) {
  std::string_view rest(header);
  while (!rest.empty()) {
    const auto semi = rest.find(';');
    std::string_view item = rest.substr(0, semi);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    const auto eq = item.find('=');
    if (eq != std::string_view::npos && item.substr(0, eq) == name) return std::string(item.substr(eq + 1));
    if (semi == std::string_view::npos) break;
    rest = rest.substr(semi + 1);
  }
  return std::nullopt;
}

// "http://host:port" -> "host:port"
std::string_view origin_host(std::string_view origin) {
  const auto p = origin.find("://");
  return p == std::string_view::npos ? origin : origin.substr(p + 3);
}
}  // namespace

struct ConsoleServer::Impl {
  ServerOptions opt;
  ServerHooks hooks;
  TokenCheck token;
  ControlArbiter arbiter;
  DropCounters drops;
  std::unique_ptr<AttemptLimiter> limiter;

  asio::io_context io;
  WsServer ws;
  std::unique_ptr<asio::steady_timer> timer;
  std::chrono::steady_clock::time_point next_tick;
  std::chrono::nanoseconds period{};
  std::thread thread;
  std::atomic<bool> running{false};
  std::uint16_t bound_port = 0;

  // Touched only on the server thread.
  std::map<connection_hdl, ClientId, std::owner_less<connection_hdl>> clients;
  std::map<ClientId, connection_hdl> by_id;
  ClientId next_id = 1;

  mutable std::mutex stats_m;
  ServerStats st;

  static constexpr std::size_t kSlowClientBytes = 512 * 1024;  // skip states to a client this far behind

  bool token_ok(WsServer::connection_ptr con) const {
    if (!token.required()) return true;
    if (token.allows_target(con->get_resource())) return true;
    const auto c = cookie_value(con->get_request_header("Cookie"), "nudge_token");
    return c && token.allows(*c);
  }

  static std::string client_address(WsServer::connection_ptr con) {
    std::error_code ec;
    const auto ep = con->get_raw_socket().remote_endpoint(ec);
    return ec ? std::string("?") : ep.address().to_string();
  }

  // The access checks of every HTTP request and WebSocket upgrade, in order: the Host header
  // names this server (DNS rebinding), the client's attempt budget is not spent, the token.
  // Sets the refusal's status; returns whether the request may go on.
  bool admit(WsServer::connection_ptr con, const char* what) {
    const std::string host = con->get_request_header("Host");
    if (!host_allowed(host, opt.bind_address, opt.allowed_hosts)) {
      con->set_status(websocketpp::http::status_code::forbidden);
      con->set_body("forbidden: Host '" + host.substr(0, 64) + "' is not this console (DNS rebinding?)\n");
      spdlog::warn("console: {} with Host '{}' refused (not a name of this console)", what, host.substr(0, 64));
      std::lock_guard l(stats_m);
      ++st.rejected_host;
      ++st.rejected_connections;
      return false;
    }
    if (!token.required()) return true;
    const std::string client = client_address(con);
    const auto now = AttemptLimiter::Clock::now();
    if (!limiter->allow(client, now)) {
      con->set_status(websocketpp::http::status_code::too_many_requests);
      con->append_header("Retry-After", "1");
      con->set_body("too many failed attempts: wait\n");
      std::lock_guard l(stats_m);
      ++st.rate_limited;
      ++st.rejected_connections;
      return false;
    }
    if (!token_ok(con)) {
      limiter->failed(client, now);
      con->set_status(websocketpp::http::status_code::forbidden);
      con->set_body("forbidden: access token required (?token=...)\n");
      std::lock_guard l(stats_m);
      ++st.token_failures;
      ++st.rejected_connections;
      return false;
    }
    return true;
  }

  void send_role(ClientId id) {
    const auto cmd = arbiter.commander();
    nlohmann::json j{{"type", "role"}, {"you", id}, {"commander", cmd == id}, {"commander_id", cmd}};
    send(id, j.dump());
  }
  void send_roles() {
    for (auto& [id, h] : by_id) send_role(id);
  }

  void send(ClientId id, const std::string& text) {
    auto it = by_id.find(id);
    if (it == by_id.end()) return;
    websocketpp::lib::error_code ec;
    ws.send(it->second, text, websocketpp::frame::opcode::text, ec);
  }

  void on_http(connection_hdl h) {
    auto con = ws.get_con_from_hdl(h);
    const std::string target = con->get_resource();
    if (con->get_request().get_method() != "GET") {
      con->set_status(websocketpp::http::status_code::method_not_allowed);
      return;
    }
    if (!admit(con, "HTTP request")) return;
    const auto file = resolve_static(opt.web_root, target_path(target));
    std::error_code ec;
    if (!file || !fs::is_regular_file(*file, ec) || fs::file_size(*file, ec) > (32u << 20)) {
      con->set_status(websocketpp::http::status_code::not_found);
      con->set_body("not found\n");
      return;
    }
    std::ifstream in(*file, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    con->set_body(ss.str());
    con->set_status(websocketpp::http::status_code::ok);
    con->append_header("Content-Type", std::string(mime_type(*file)));
    con->append_header("Cache-Control", "no-cache");
    if (token.required()) {
      // The page's module imports carry no query string: remember the token in a cookie.
      if (auto t = query_parameter(target, "token"))
        con->append_header("Set-Cookie", "nudge_token=" + *t + "; Path=/; HttpOnly; SameSite=Strict");
    }
  }

  bool on_validate(connection_hdl h) {
    auto con = ws.get_con_from_hdl(h);
    if (!admit(con, "WebSocket upgrade")) return false;
    // Cross-site WebSocket hijacking guard: a browser always sends Origin; it must be this
    // host (which admit() has checked is a name of this console).
    const std::string& origin = con->get_request_header("Origin");
    if (!origin.empty() && origin_host(origin) != con->get_request_header("Host")) {
      con->set_status(websocketpp::http::status_code::forbidden);
      std::lock_guard l(stats_m);
      ++st.rejected_connections;
      return false;
    }
    return true;
  }

  void broadcast_event(const std::string& text) {
    const std::string j = nlohmann::json{{"type", "event"}, {"text", text}}.dump();
    for (auto& [id, h] : by_id) send(id, j);
  }

  void on_open(connection_hdl h) {
    const ClientId id = next_id++;
    clients[h] = id;
    by_id[id] = h;
    {
      std::lock_guard l(stats_m);
      ++st.connections;
    }
    if (hooks.welcome) {
      std::string w = hooks.welcome();
      if (!w.empty()) send(id, w);
    }
    send_roles();
  }

  void on_close(connection_hdl h) {
    auto it = clients.find(h);
    if (it == clients.end()) return;
    const ClientId id = it->second;
    auto con = ws.get_con_from_hdl(h);
    if (con->get_local_close_code() == websocketpp::close::status::message_too_big)
      drops.count(RejectReason::kOversized);
    clients.erase(it);
    by_id.erase(id);
    if (arbiter.disconnected(id)) {
      if (hooks.on_commander_left) hooks.on_commander_left(id);
      send_roles();
    }
  }

  void on_message(connection_hdl h, WsServer::message_ptr msg) {
    auto it = clients.find(h);
    if (it == clients.end()) return;
    const ClientId id = it->second;
    {
      std::lock_guard l(stats_m);
      ++st.messages;
    }
    if (msg->get_opcode() != websocketpp::frame::opcode::text) {
      drops.count(RejectReason::kBadJson);
      return;
    }
    ParseResult r = parse_client_message(msg->get_payload());
    if (!r.message) {
      drops.count(r.reason);
      spdlog::debug("console: dropped message from client {}: {} ({})", id, to_string(r.reason), r.detail);
      return;
    }
    const ClientMessage& m = *r.message;
    if (std::holds_alternative<PingMsg>(m)) {
      const double t_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
      nlohmann::json j{{"type", "pong"}, {"t", std::get<PingMsg>(m).client_time_ms}, {"server_ms", t_ms}};
      send(id, j.dump());
      return;
    }
    if (std::holds_alternative<RequestControlMsg>(m)) {
      arbiter.request(id);
      send_roles();
      return;
    }
    if (std::holds_alternative<ReleaseControlMsg>(m)) {
      if (arbiter.release(id)) {
        if (hooks.on_commander_left) hooks.on_commander_left(id);
      }
      send_roles();
      return;
    }
    if (std::holds_alternative<TakeControlMsg>(m)) {
      // An explicit pre-emption (the experimenter takes over from a subject): logged, and
      // the old commander is treated as having left (neutral input, trial aborted).
      const ClientId prev = arbiter.take(id);
      if (prev != id) {
        if (prev != ControlArbiter::kNobody) {
          spdlog::warn("console: client {} took control from client {}", id, prev);
          {
            std::lock_guard l(stats_m);
            ++st.takeovers;
          }
          if (hooks.on_commander_left) hooks.on_commander_left(prev);
          broadcast_event("client " + std::to_string(id) + " took control from client " + std::to_string(prev));
        }
        send_roles();
      }
      return;
    }
    if (std::holds_alternative<StopMsg>(m)) {  // anyone may stop the robot
      spdlog::warn("console: stop pressed by client {}{}", id, arbiter.is_commander(id) ? " (the commander)" : "");
      {
        std::lock_guard l(stats_m);
        ++st.stops;
      }
      if (hooks.on_message) hooks.on_message(id, m);
      broadcast_event("robot stopped by client " + std::to_string(id));
      return;
    }
    if (!arbiter.is_commander(id)) {  // input, study commands, resume: commander only
      std::lock_guard l(stats_m);
      ++st.from_watchers;
      return;
    }
    if (hooks.on_message) hooks.on_message(id, m);
  }

  void schedule() {
    next_tick += period;
    const auto now = std::chrono::steady_clock::now();
    if (next_tick < now) next_tick = now;  // fell behind: do not burst
    timer->expires_at(next_tick);
    timer->async_wait([this](const asio::error_code& ec) {
      if (ec || !running) return;
      tick();
      schedule();
    });
  }

  void tick() {
    if (clients.empty()) {
      if (hooks.idle) hooks.idle();
      return;
    }
    if (!hooks.make_state) return;
    std::string text = hooks.make_state();
    if (text.empty()) return;
    std::uint64_t sent = 0, skipped = 0;
    for (auto& [h, id] : clients) {
      websocketpp::lib::error_code ec;
      auto con = ws.get_con_from_hdl(h, ec);
      if (ec || !con) continue;
      if (con->get_buffered_amount() > kSlowClientBytes) {
        ++skipped;
        continue;
      }
      con->send(text, websocketpp::frame::opcode::text);
      ++sent;
    }
    std::lock_guard l(stats_m);
    st.states_sent += sent;
    st.states_skipped_slow_client += skipped;
  }
};

ConsoleServer::ConsoleServer(ServerOptions options, ServerHooks hooks) : impl_(std::make_unique<Impl>()) {
  if (!is_loopback_address(options.bind_address) && options.token.empty())
    throw std::invalid_argument("console: binding to " + options.bind_address +
                                " (not loopback) requires an access token (--token)");
  if (!options.token.empty() && options.token.size() < kMinTokenChars)
    throw std::invalid_argument("console: an access token needs at least " + std::to_string(kMinTokenChars) +
                                " characters (the generated ones have 32 hex digits, 128 bits)");
  if (!(options.state_rate_hz >= 1.0 && options.state_rate_hz <= 1000.0))
    throw std::invalid_argument("console: state rate must be within 1..1000 Hz");
  impl_->opt = std::move(options);
  impl_->hooks = std::move(hooks);
  impl_->token = TokenCheck(impl_->opt.token);
  impl_->limiter = std::make_unique<AttemptLimiter>(impl_->opt.attempt_limits);
  impl_->period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / impl_->opt.state_rate_hz));
}

ConsoleServer::~ConsoleServer() { stop(); }

void ConsoleServer::start() {
  Impl& s = *impl_;
  if (s.running) return;
  s.ws.clear_access_channels(websocketpp::log::alevel::all);
  s.ws.clear_error_channels(websocketpp::log::elevel::all);
  s.ws.set_error_channels(websocketpp::log::elevel::fatal);
  s.ws.init_asio(&s.io);
  s.ws.set_reuse_addr(true);
  s.ws.set_max_message_size(s.opt.max_frame_bytes);
  s.ws.set_max_http_body_size(16 * 1024);
  s.ws.set_http_handler([&s](connection_hdl h) { s.on_http(h); });
  s.ws.set_validate_handler([&s](connection_hdl h) { return s.on_validate(h); });
  s.ws.set_open_handler([&s](connection_hdl h) { s.on_open(h); });
  s.ws.set_close_handler([&s](connection_hdl h) { s.on_close(h); });
  s.ws.set_fail_handler([](connection_hdl) {});
  s.ws.set_message_handler([&s](connection_hdl h, WsServer::message_ptr m) { s.on_message(h, m); });

  asio::error_code ec;
  const auto addr = asio::ip::make_address(s.opt.bind_address == "localhost" ? "127.0.0.1" : s.opt.bind_address, ec);
  if (ec) throw std::runtime_error("console: bad bind address '" + s.opt.bind_address + "'");
  websocketpp::lib::error_code wec;
  s.ws.listen(asio::ip::tcp::endpoint(addr, s.opt.port), wec);
  if (wec) throw std::runtime_error("console: cannot listen on " + s.opt.bind_address + ":" +
                                    std::to_string(s.opt.port) + ": " + wec.message());
  s.ws.start_accept(wec);
  if (wec) throw std::runtime_error("console: accept failed: " + wec.message());
  s.bound_port = s.ws.get_local_endpoint(ec).port();

  s.timer = std::make_unique<asio::steady_timer>(s.io);
  s.next_tick = std::chrono::steady_clock::now();
  s.running = true;
  s.schedule();
  s.thread = std::thread([&s] {
    while (s.running) {
      try {
        s.io.run();
        break;
      } catch (const std::exception& e) {  // a handler threw: log and keep serving
        spdlog::error("console: server handler error: {}", e.what());
      }
    }
  });
}

void ConsoleServer::stop() {
  Impl& s = *impl_;
  if (!s.running.exchange(false)) return;
  asio::post(s.io, [&s] {
    websocketpp::lib::error_code ec;
    s.ws.stop_listening(ec);
    if (s.timer) s.timer->cancel();
    for (auto& [h, id] : s.clients) s.ws.close(h, websocketpp::close::status::going_away, "server stopping", ec);
  });
  // Give connections a moment to close cleanly, then stop the loop.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  s.io.stop();
  if (s.thread.joinable()) s.thread.join();
}

std::uint16_t ConsoleServer::port() const { return impl_->bound_port; }

void ConsoleServer::send_to(ClientId id, std::string text) {
  asio::post(impl_->io, [this, id, t = std::move(text)] { impl_->send(id, t); });
}

void ConsoleServer::broadcast(std::string text) {
  asio::post(impl_->io, [this, t = std::move(text)] {
    for (auto& [id, h] : impl_->by_id) impl_->send(id, t);
  });
}

const DropCounters& ConsoleServer::drops() const { return impl_->drops; }

ServerStats ConsoleServer::stats() const {
  std::lock_guard l(impl_->stats_m);
  ServerStats s = impl_->st;
  s.dropped = impl_->drops.total();
  return s;
}

ClientId ConsoleServer::commander() const { return impl_->arbiter.commander(); }

}  // namespace nudge::console
