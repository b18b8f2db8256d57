#pragma once
// The console's HTTP + WebSocket server (websocketpp on standalone asio), on its own
// thread. It serves the static front end, parses and validates client messages
// (protocol.hpp), enforces the access token and the single-commander rule, and broadcasts
// the state text produced by a hook at a fixed rate. Hooks run on the server thread; they
// must not block (the robot's 1 kHz loop is never waited on from here).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "nudge/console/access.hpp"
#include "nudge/console/protocol.hpp"

namespace nudge::console {

struct ServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 8080;  // 0: pick a free port (see ConsoleServer::port())
  // Required unless bind_address is loopback; at least kMinTokenChars characters. `nudge
  // console` generates one (128 bits) unless given one.
  std::string token;
  // Host names (besides loopback and the bind address) that requests may name in their Host
  // header (host_allowed(): the DNS-rebinding guard).
  std::vector<std::string> allowed_hosts;
  AttemptLimiter::Params attempt_limits;  // failed token attempts per client address
  std::filesystem::path web_root;  // folder with index.html (empty: no static files)
  double state_rate_hz = 100.0;
  std::size_t max_frame_bytes = 64 * 1024;  // larger frames close the connection (counted as oversized)
};

using ClientId = ControlArbiter::ClientId;

struct ServerHooks {
  // A valid message from a client. Input, study messages and resume from watchers are
  // dropped by the server before this is called; `stop` comes from anyone.
  std::function<void(ClientId, const ClientMessage&)> on_message;
  // Called at the state rate; returns the JSON text broadcast to every client ("" = skip).
  std::function<std::string()> make_state;
  // Text sent to each client right after it connects ("" = nothing).
  std::function<std::string()> welcome;
  // The commander released control, disconnected or was pre-empted (e.g. stop the robot).
  std::function<void(ClientId)> on_commander_left;
  // Called at the state rate while no client is connected (make_state is not).
  std::function<void()> idle;
};

struct ServerStats {
  std::uint64_t connections = 0, rejected_connections = 0;
  std::uint64_t rejected_host = 0;    // Host header not this server (DNS rebinding): 403
  std::uint64_t token_failures = 0;   // missing or wrong token: 403
  std::uint64_t rate_limited = 0;     // refused unchecked while the client's attempt budget is spent: 429
  std::uint64_t messages = 0, dropped = 0, from_watchers = 0;
  std::uint64_t stops = 0, takeovers = 0;
  std::uint64_t states_sent = 0, states_skipped_slow_client = 0;
};

class ConsoleServer {
 public:
  // Throws std::invalid_argument for a non-loopback bind without a token.
  ConsoleServer(ServerOptions options, ServerHooks hooks);
  ~ConsoleServer();
  ConsoleServer(const ConsoleServer&) = delete;
  ConsoleServer& operator=(const ConsoleServer&) = delete;

  // Binds and starts the server thread. Throws std::runtime_error when the bind fails.
  void start();
  void stop();
  std::uint16_t port() const;

  // Thread-safe: queue a text frame to one client or all.
  void send_to(ClientId id, std::string text);
  void broadcast(std::string text);

  const DropCounters& drops() const;
  ServerStats stats() const;
  ClientId commander() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Content type for a static file name.
std::string_view mime_type(const std::filesystem::path& file);
// Maps a request path to a file under root, refusing anything that leaves root
// ("..", absolute tricks, NUL); nullopt when refused. "/" maps to index.html.
std::optional<std::filesystem::path> resolve_static(const std::filesystem::path& root, std::string_view path);

}  // namespace nudge::console
