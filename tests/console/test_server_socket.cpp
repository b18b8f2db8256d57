// Socket-level tests of the console server: a websocketpp client (standalone asio, no TLS)
// and plain HTTP against the real server + session on an ephemeral 127.0.0.1 port.
// Compiled as C++17 (websocketpp 0.8's headers are not C++20-clean).
#ifndef ASIO_STANDALONE
#define ASIO_STANDALONE
#endif
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>
#include <gmock/gmock.h>

#include "live_console.hpp"

using namespace nudge::console;
using namespace nudge::console::testing;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

namespace {

void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

template <typename Pred>
bool wait_for(Pred p, double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    if (p()) return true;
    sleep_ms(5);
  }
  return p();
}

// One WebSocket client on its own asio thread.
class WsClient {
 public:
  using Client = websocketpp::client<websocketpp::config::asio_client>;
  struct Msg {
    Clock::time_point t;
    json j;
  };

  WsClient() {
    c_.clear_access_channels(websocketpp::log::alevel::all);
    c_.clear_error_channels(websocketpp::log::elevel::all);
    c_.init_asio();
    c_.set_open_handler([this](websocketpp::connection_hdl) { opened_ = true; });
    c_.set_fail_handler([this](websocketpp::connection_hdl h) {
      status_ = c_.get_con_from_hdl(h)->get_response_code();
      failed_ = true;
    });
    c_.set_close_handler([this](websocketpp::connection_hdl) { closed_ = true; });
    c_.set_message_handler([this](websocketpp::connection_hdl, Client::message_ptr m) {
      std::lock_guard l(m_);
      msgs_.push_back({Clock::now(), json::parse(m->get_payload(), nullptr, false)});
    });
  }
  ~WsClient() { shutdown(); }

  // True when the handshake succeeded within the timeout.
  bool connect(const std::string& uri, const std::string& origin = "", const std::string& host = "") {
    websocketpp::lib::error_code ec;
    con_ = c_.get_connection(uri, ec);
    if (ec) return false;
    if (!origin.empty()) con_->replace_header("Origin", origin);
    if (!host.empty()) con_->replace_header("Host", host);
    c_.connect(con_);
    thread_ = std::thread([this] { c_.run(); });
    wait_for([this] { return opened_ || failed_; }, 5.0);
    return opened_;
  }
  int status() const { return static_cast<int>(status_); }
  bool closed() const { return closed_; }

  void send(const std::string& text, websocketpp::frame::opcode::value op = websocketpp::frame::opcode::text) {
    websocketpp::lib::error_code ec;
    c_.send(con_->get_handle(), text, op, ec);
  }
  void send(const json& j) { send(j.dump()); }
  void input(double x, std::uint64_t seq) {
    send(json{{"type", "input"}, {"seq", seq}, {"axes", {x, 0, 0, 0, 0, 0}}, {"clutch", false}, {"gripper", false}});
  }

  std::vector<Msg> messages(const std::string& type) {
    std::lock_guard l(m_);
    std::vector<Msg> out;
    for (const auto& m : msgs_)
      if (m.j.is_object() && m.j.value("type", "") == type) out.push_back(m);
    return out;
  }
  std::size_t count(const std::string& type) { return messages(type).size(); }
  json last(const std::string& type) {
    auto v = messages(type);
    return v.empty() ? json() : v.back().j;
  }
  bool is_commander() {
    const json r = last("role");
    return r.is_object() && r.value("commander", false);
  }

  // Drops the TCP connection without a close handshake (a crashed or unplugged browser).
  void drop() {
    asio::post(c_.get_io_service(), [this] {
      asio::error_code ec;
      con_->get_raw_socket().close(ec);
    });
    sleep_ms(50);
    shutdown();
  }
  void shutdown() {
    c_.stop();
    if (thread_.joinable()) thread_.join();
  }

 private:
  Client c_;
  Client::connection_ptr con_;
  std::thread thread_;
  std::atomic<bool> opened_{false}, failed_{false}, closed_{false};
  std::atomic<int> status_{0};
  std::mutex m_;
  std::vector<Msg> msgs_;
};

// Plain HTTP/1.1 GET; returns the status code and fills body. host: the Host header
// ("" = 127.0.0.1:port).
int http_get(std::uint16_t port, const std::string& target, std::string* body = nullptr,
             const std::string& extra_headers = "", const std::string& host = "") {
  asio::io_context io;
  asio::ip::tcp::socket s(io);
  asio::error_code ec;
  s.connect({asio::ip::make_address("127.0.0.1"), port}, ec);
  if (ec) return -1;
  const std::string req = "GET " + target + " HTTP/1.1\r\nHost: " +
                          (host.empty() ? "127.0.0.1:" + std::to_string(port) : host) + "\r\nConnection: close\r\n" +
                          extra_headers + "\r\n";
  asio::write(s, asio::buffer(req), ec);
  std::string resp;
  char buf[4096];
  for (;;) {
    const std::size_t n = s.read_some(asio::buffer(buf), ec);
    resp.append(buf, n);
    if (ec) break;
    const auto head = resp.find("\r\n\r\n");
    if (head != std::string::npos) {  // stop once Content-Length bytes arrived
      const auto cl = resp.find("Content-Length: ");
      if (cl != std::string::npos && cl < head &&
          resp.size() >= head + 4 + std::stoul(resp.substr(cl + 16)))
        break;
    }
  }
  if (resp.rfind("HTTP/1.1 ", 0) != 0) return -2;
  if (body) {
    const auto head = resp.find("\r\n\r\n");
    *body = head == std::string::npos ? "" : resp.substr(head + 4);
  }
  return std::stoi(resp.substr(9, 3));
}

// The status of a raw WebSocket upgrade request with the given Host and Origin headers
// (websocketpp's client writes its own Host).
int ws_upgrade_status(std::uint16_t port, const std::string& host, const std::string& origin) {
  asio::io_context io;
  asio::ip::tcp::socket s(io);
  asio::error_code ec;
  s.connect({asio::ip::make_address("127.0.0.1"), port}, ec);
  if (ec) return -1;
  const std::string req = "GET /ws HTTP/1.1\r\nHost: " + host +
                          "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                          "Sec-WebSocket-Version: 13\r\nOrigin: " + origin + "\r\n\r\n";
  asio::write(s, asio::buffer(req), ec);
  std::string resp;
  char buf[1024];
  while (resp.find("\r\n") == std::string::npos && !ec) {
    const std::size_t n = s.read_some(asio::buffer(buf), ec);
    resp.append(buf, n);
  }
  if (resp.rfind("HTTP/1.1 ", 0) != 0) return -2;
  return std::stoi(resp.substr(9, 3));
}

double max_abs_diff(const std::array<double, 6>& a, const std::array<double, 6>& b) {
  double m = 0;
  for (std::size_t i = 0; i < 6; ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

class ConsoleSocket : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("nudge-console-socket-" + std::to_string(::getpid()));
    fs::create_directories(root_ / "www");
    std::ofstream(root_ / "www" / "index.html") << "<!doctype html><title>nudge test page</title>\n";
    std::ofstream(root_ / "secret.txt") << "outside the web root\n";
  }
  void TearDown() override { fs::remove_all(root_); }
  std::unique_ptr<LiveConsole> start(const std::string& token = "", const std::string& bind = "127.0.0.1",
                                     bool sim_device = false) {
    LiveConsoleOptions o;
    o.web_root = root_ / "www";
    o.token = token;
    o.bind = bind;
    o.sim_device = sim_device;
    return std::make_unique<LiveConsole>(o);
  }
  std::string ws_uri(const LiveConsole& c, const std::string& query = "") {
    return "ws://127.0.0.1:" + std::to_string(c.port()) + "/ws" + query;
  }
  fs::path root_;
};

}  // namespace

TEST_F(ConsoleSocket, ServesStaticFilesInsideTheRootOnly) {
  auto c = start();
  std::string body;
  EXPECT_EQ(http_get(c->port(), "/", &body), 200);
  EXPECT_NE(body.find("nudge test page"), std::string::npos);
  EXPECT_EQ(http_get(c->port(), "/index.html"), 200);
  EXPECT_EQ(http_get(c->port(), "/../secret.txt", &body), 404);
  EXPECT_EQ(body.find("outside"), std::string::npos);
  EXPECT_EQ(http_get(c->port(), "/%2e%2e/secret.txt"), 404);
  EXPECT_EQ(http_get(c->port(), "/missing.js"), 404);
}

TEST_F(ConsoleSocket, HandshakeWelcomesWithSceneRoleAndState) {
  auto c = start();
  WsClient a;
  ASSERT_TRUE(a.connect(ws_uri(*c)));
  ASSERT_TRUE(wait_for([&] { return a.count("state") >= 3; }, 5.0));
  EXPECT_EQ(a.count("scene"), 1u);
  const json role = a.last("role");
  ASSERT_TRUE(role.is_object());
  EXPECT_FALSE(role["commander"].get<bool>());
  EXPECT_EQ(role["commander_id"], 0);
  const json s = a.last("state");
  EXPECT_EQ(s["q"].size(), 6u);
  EXPECT_EQ(s["mode"], "waiting_for_input");
  a.send(json{{"type", "ping"}, {"t", 12.5}});
  ASSERT_TRUE(wait_for([&] { return a.count("pong") == 1; }, 2.0));
  EXPECT_EQ(a.last("pong")["t"], 12.5);
  EXPECT_EQ(c->stats().connections, 1u);
}

TEST_F(ConsoleSocket, ForeignOriginIsRefused) {
  auto c = start();
  const std::string host = "127.0.0.1:" + std::to_string(c->port());
  WsClient evil;
  EXPECT_FALSE(evil.connect(ws_uri(*c), "http://evil.example"));
  EXPECT_EQ(evil.status(), 403);
  WsClient own;
  EXPECT_TRUE(own.connect(ws_uri(*c), "http://" + host));
  EXPECT_EQ(c->stats().rejected_connections, 1u);  // counted before the 403 is written
  // The server counts a connection in on_open, which websocketpp runs after its write of the
  // 101 response completes: the client can see the handshake first.
  EXPECT_TRUE(wait_for([&] { return c->stats().connections == 1u; }, 2.0));
  EXPECT_EQ(c->stats().connections, 1u);
}

TEST_F(ConsoleSocket, NonLoopbackBindNeedsAToken) {
  EXPECT_THROW(start("", "0.0.0.0"), std::invalid_argument);
  const std::string tok = "s3cret-s3cret-s3cret";
  auto c = start(tok, "0.0.0.0");  // reachable through loopback too
  EXPECT_EQ(http_get(c->port(), "/"), 403);
  EXPECT_EQ(http_get(c->port(), "/?token=wrong"), 403);
  EXPECT_EQ(http_get(c->port(), "/?token=" + tok), 200);
  EXPECT_EQ(http_get(c->port(), "/index.html", nullptr, "Cookie: nudge_token=" + tok + "\r\n"), 200);
  WsClient none, wrong, right;
  EXPECT_FALSE(none.connect(ws_uri(*c)));
  EXPECT_EQ(none.status(), 403);
  EXPECT_FALSE(wrong.connect(ws_uri(*c, "?token=s3cret-s3cret-s3cres")));
  EXPECT_TRUE(right.connect(ws_uri(*c, "?token=" + tok)));
  EXPECT_TRUE(wait_for([&] { return right.count("state") >= 1; }, 5.0));
}

// Teleoperation (no autonomous motion): the robot moves only on operator input.
// The commander keeps a valid neutral input flowing (the loop runs) while it sends every kind
// of bad message: each is dropped and counted by reason, none moves the handle or the robot.
TEST_F(ConsoleSocket, BadMessagesAreDroppedAndCountedAndNeverMoveTheRobot) {
  auto c = start();
  WsClient a;
  ASSERT_TRUE(a.connect(ws_uri(*c)));
  a.send(json{{"type", "request_control"}});
  ASSERT_TRUE(wait_for([&] { return a.is_commander(); }, 2.0));
  std::atomic<bool> run{true};
  std::thread neutral([&] {
    for (std::uint64_t seq = 0; run; ++seq) {
      a.input(0.0, seq);
      sleep_ms(10);
    }
  });
  ASSERT_TRUE(wait_for([&] { return c->view().mode == "running"; }, 3.0)) << c->view().mode;
  const auto q0 = c->view().q;

  const std::vector<std::pair<std::string, RejectReason>> bad = {
      {"{bad json", RejectReason::kBadJson},
      {"[]", RejectReason::kNotObject},
      {R"({"type":"launch"})", RejectReason::kUnknownType},
      // JSON has no NaN/Inf: an overflowing literal is refused by the JSON parser itself.
      {R"({"type":"input","seq":1,"axes":[1e999,0,0,0,0,0],"clutch":false,"gripper":false})", RejectReason::kBadJson},
      {R"({"type":"input","seq":1,"axes":[NaN,0,0,0,0,0],"clutch":false,"gripper":false})", RejectReason::kBadJson},
      {R"({"type":"likert","condition":"S+PV","value":-1e999})", RejectReason::kBadJson},
      {R"({"type":"input","seq":1,"axes":[5,0,0,0,0,0],"clutch":false,"gripper":false})", RejectReason::kOutOfRange},
      {R"({"type":"input","seq":1,"axes":[1,0,0,0,0],"clutch":false,"gripper":false})", RejectReason::kBadField},
      {R"({"type":"input","seq":1,"axes":["1",0,0,0,0,0],"clutch":false,"gripper":false})", RejectReason::kBadField},
      {R"({"type":"ping","t":1,"pad":")" + std::string(6000, 'x') + "\"}", RejectReason::kOversized},
  };
  for (const auto& [text, reason] : bad) a.send(text);
  a.send("\x01\x02", websocketpp::frame::opcode::binary);
  const std::uint64_t expected = bad.size() + 1;
  ASSERT_TRUE(wait_for([&] { return c->drops().total() >= expected; }, 3.0)) << c->drops().total();
  sleep_ms(300);
  EXPECT_EQ(c->drops().total(), expected);
  for (RejectReason r : {RejectReason::kNotObject, RejectReason::kUnknownType, RejectReason::kOutOfRange,
                         RejectReason::kOversized, RejectReason::kBadField}) {
    const auto n = std::count_if(bad.begin(), bad.end(), [&](const auto& b) { return b.second == r; });
    EXPECT_EQ(c->drops().get(r), static_cast<std::uint64_t>(n)) << to_string(r);
  }
  EXPECT_EQ(c->drops().get(RejectReason::kBadJson), 5u);  // four texts + the binary frame
  const LoopView v = c->view();
  EXPECT_EQ(v.mode, "running");
  EXPECT_LT(max_abs_diff(v.q, q0), 1e-9);
  EXPECT_LT(max_abs_diff(v.master_x, {}), 1e-12);

  // A frame beyond the transport's limit closes that connection, counted as oversized.
  run = false;
  neutral.join();
  a.send(std::string(70 * 1024, ' '));
  EXPECT_TRUE(wait_for([&] { return a.closed(); }, 3.0));
  EXPECT_TRUE(wait_for([&] { return c->drops().get(RejectReason::kOversized) == 2; }, 2.0));
  EXPECT_LT(max_abs_diff(c->view().q, q0), 1e-9);
}

TEST_F(ConsoleSocket, OnlyTheCommanderMovesTheRobot) {
  auto c = start();
  WsClient a, b;
  ASSERT_TRUE(a.connect(ws_uri(*c)));
  ASSERT_TRUE(b.connect(ws_uri(*c)));
  a.send(json{{"type", "request_control"}});
  ASSERT_TRUE(wait_for([&] { return a.is_commander(); }, 2.0));
  b.send(json{{"type", "request_control"}});
  sleep_ms(200);
  EXPECT_FALSE(b.is_commander());
  EXPECT_EQ(b.last("role")["commander_id"], a.last("role")["you"]);

  // The watcher pushes full deflection for 0.5 s: ignored (and counted), the robot stays.
  const auto q0 = c->view().q;
  for (int i = 0; i < 50; ++i) {
    b.input(1.0, static_cast<std::uint64_t>(i));
    sleep_ms(10);
  }
  EXPECT_TRUE(wait_for([&] { return c->stats().from_watchers >= 50u; }, 2.0)) << c->stats().from_watchers;
  EXPECT_LT(max_abs_diff(c->view().q, q0), 1e-9);
  EXPECT_EQ(c->view().mode, "waiting_for_input");

  // The commander's same input moves it.
  for (int i = 0; i < 60; ++i) {
    a.input(i < 5 ? 0.0 : 1.0, static_cast<std::uint64_t>(i));
    sleep_ms(10);
  }
  EXPECT_GT(max_abs_diff(c->view().q, q0), 1e-3);

  // Release: the watcher may now take control.
  // (two connections: wait until the release took effect before the watcher asks)
  a.send(json{{"type", "release_control"}});
  ASSERT_TRUE(wait_for([&] { return !a.is_commander() && b.last("role")["commander_id"] == 0; }, 2.0));
  b.send(json{{"type", "request_control"}});
  EXPECT_TRUE(wait_for([&] { return b.is_commander(); }, 2.0));
}

TEST_F(ConsoleSocket, StateArrivesAtTheConfiguredRate) {
  auto c = start();
  WsClient a;
  ASSERT_TRUE(a.connect(ws_uri(*c)));
  ASSERT_TRUE(wait_for([&] { return a.count("state") >= 1; }, 5.0));
  sleep_ms(2000);
  const auto st = a.messages("state");
  ASSERT_GE(st.size(), 10u);
  // Over the last 1.5 s of the window.
  const auto t_end = st.back().t;
  const auto first =
      std::find_if(st.begin(), st.end(), [&](const auto& m) { return t_end - m.t <= std::chrono::milliseconds(1500); });
  const double span = std::chrono::duration<double>(t_end - first->t).count();
  const double rate = (std::distance(first, st.end()) - 1) / span;
  RecordProperty("state_rate_hz", std::to_string(rate));
  std::printf("state rate %.1f Hz (configured 100)\n", rate);
  EXPECT_GE(rate, 60.0);
  EXPECT_LE(rate, 105.0);  // the timer never bursts to catch up
  for (std::size_t i = 1; i < st.size(); ++i) EXPECT_GT(st[i].j["seq"].get<std::uint64_t>(), st[i - 1].j["seq"].get<std::uint64_t>());
}

// The commander's browser vanishes while it drives the robot: the server drops its input to
// neutral, the loop's watchdog trips on the silent link and the robot comes to rest.
TEST_F(ConsoleSocket, CommanderThatDisconnectsMidMotionStopsTheRobot) {
  auto c = start();
  auto a = std::make_unique<WsClient>();
  ASSERT_TRUE(a->connect(ws_uri(*c)));
  WsClient watcher;
  ASSERT_TRUE(watcher.connect(ws_uri(*c)));
  a->send(json{{"type", "request_control"}});
  ASSERT_TRUE(wait_for([&] { return a->is_commander(); }, 2.0));
  for (int i = 0; i < 80; ++i) {
    a->input(i < 5 ? 0.0 : 1.0, static_cast<std::uint64_t>(i));
    sleep_ms(10);
  }
  const auto moving0 = c->view().q;
  sleep_ms(50);
  ASSERT_GT(max_abs_diff(c->view().q, moving0), 1e-5) << "robot not moving before the disconnect";
  const std::uint64_t trips0 = c->view().watchdog_trips;
  a->drop();
  const auto t_drop = Clock::now();
  // The watcher sees the commander gone.
  EXPECT_TRUE(wait_for([&] { return watcher.last("role")["commander_id"] == 0; }, 2.0));
  ASSERT_TRUE(wait_for([&] { return c->view().watchdog_trips > trips0; }, 2.0)) << c->view().mode;
  const double t_trip = std::chrono::duration<double>(Clock::now() - t_drop).count();
  std::printf("watchdog tripped %.3f s after the disconnect\n", t_trip);
  sleep_ms(100);
  const auto rest = c->view().q;
  sleep_ms(300);
  EXPECT_LT(max_abs_diff(c->view().q, rest), 1e-9) << "robot still moving after the disconnect";
  EXPECT_EQ(c->view().mode, "watchdog_stop");
}

// ------------------------------------------------------------------ the holes of issue 17

// --device sim: a page that goes silent with its socket open used to keep its last hand
// force on the simulated master (the arm moved 2 rad in 4 s in mode "running"). Its hand
// forces now age like the browser's handle samples: the watchdog stops the robot.
TEST_F(ConsoleSocket, ASilentCommanderOfTheSimulatedMasterIsStoppedByTheWatchdog) {
  auto c = start("", "127.0.0.1", /*sim_device=*/true);
  WsClient a;
  ASSERT_TRUE(a.connect(ws_uri(*c)));
  a.send(json{{"type", "request_control"}});
  ASSERT_TRUE(wait_for([&] { return a.is_commander(); }, 2.0));
  for (int i = 0; i < 100; ++i) {  // 1 s of full push, VV: the handle moves, the robot follows
    a.input(i < 5 ? 0.0 : 1.0, static_cast<std::uint64_t>(i));
    sleep_ms(10);
  }
  ASSERT_EQ(c->view().mode, "running");
  const auto q_moving = c->view().q;
  sleep_ms(30);
  ASSERT_GT(max_abs_diff(c->view().q, q_moving), 1e-5) << "the pushed hand force does not move the robot";
  const std::uint64_t trips0 = c->view().watchdog_trips;
  const auto t_silent = Clock::now();  // the page stops sending; its socket stays open
  ASSERT_TRUE(wait_for([&] { return c->view().watchdog_trips > trips0; }, 3.0)) << c->view().mode;
  const double t_trip = std::chrono::duration<double>(Clock::now() - t_silent).count();
  std::printf("silent sim commander: watchdog tripped %.3f s after the last push (timeout 0.25 s)\n", t_trip);
  EXPECT_LT(t_trip, 1.0) << "the state rate (100 Hz) and the 0.25 s watchdog bound this on any machine";
  sleep_ms(100);
  const auto rest = c->view().q;
  sleep_ms(400);
  EXPECT_LT(max_abs_diff(c->view().q, rest), 1e-9) << "robot still moving with a silent page";
  EXPECT_EQ(c->view().mode, "watchdog_stop");
  EXPECT_FALSE(a.closed()) << "the socket stayed open all along";
}

// DNS rebinding: a page of attacker.example that rebinds its name to 127.0.0.1 sends Host:
// attacker.example (and a matching Origin, which the Origin-vs-Host check alone accepted).
TEST_F(ConsoleSocket, ARebindingHostIsRefused) {
  auto c = start();
  const std::string port = std::to_string(c->port());
  EXPECT_EQ(http_get(c->port(), "/", nullptr, "", "attacker.example:" + port), 403);
  EXPECT_EQ(http_get(c->port(), "/", nullptr, "", "localhost:" + port), 200);
  EXPECT_EQ(http_get(c->port(), "/", nullptr, "", "127.0.0.1:" + port), 200);
  // The WebSocket upgrade of the rebinding page: its Origin matches its Host, but the Host is
  // not this console.
  EXPECT_EQ(ws_upgrade_status(c->port(), "attacker.example:" + port, "http://attacker.example:" + port), 403);
  EXPECT_EQ(ws_upgrade_status(c->port(), "localhost:" + port, "http://localhost:" + port), 101);
  EXPECT_EQ(c->stats().rejected_host, 2u);
}

TEST_F(ConsoleSocket, AShortTokenIsRefused) {
  EXPECT_THROW(start("x"), std::invalid_argument);
  EXPECT_THROW(start("fifteen-chars!!"), std::invalid_argument);
  EXPECT_NO_THROW(start("sixteen-chars!!!"));
}

// About 5000 guesses/s went through before. Now a client address has a burst of 10 failed
// attempts, then one per second; while its budget is spent even the right token is refused
// (429), so the answer never tells a guess right from wrong.
TEST_F(ConsoleSocket, TokenGuessesAreRateLimited) {
  const std::string tok = generate_token();
  auto c = start(tok);
  const auto t0 = Clock::now();
  int forbidden = 0, limited = 0;
  for (int i = 0; i < 200; ++i) {
    const int st = http_get(c->port(), "/?token=guess" + std::to_string(i));
    forbidden += st == 403;
    limited += st == 429;
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("200 guesses in %.2f s: %d checked (403), %d refused unchecked (429)\n", s, forbidden, limited);
  EXPECT_EQ(forbidden + limited, 200);
  EXPECT_LE(forbidden, 10 + static_cast<int>(s * 1.0) + 1) << "more guesses checked than the budget allows";
  EXPECT_GE(limited, 150);
  EXPECT_EQ(http_get(c->port(), "/?token=" + tok), 429) << "the right token is refused too while limited";
  EXPECT_GE(c->stats().rate_limited, 150u);
  // The budget refills: the right token passes again (bounded wait, 1 attempt per second).
  EXPECT_TRUE(wait_for([&] { return http_get(c->port(), "/?token=" + tok) == 200; }, 5.0));
}

// Any connected client can stop the robot; it stays stopped until the commander resumes.
TEST_F(ConsoleSocket, AWatcherCanStopTheRobotAndOnlyTheCommanderResumes) {
  auto c = start();
  WsClient a, w;
  ASSERT_TRUE(a.connect(ws_uri(*c)));
  ASSERT_TRUE(w.connect(ws_uri(*c)));
  a.send(json{{"type", "request_control"}});
  ASSERT_TRUE(wait_for([&] { return a.is_commander(); }, 2.0));
  std::atomic<bool> run{true};
  std::atomic<double> push{1.0};
  std::thread driver([&] {
    for (std::uint64_t seq = 0; run; ++seq) {
      a.input(seq < 5 ? 0.0 : push.load(), seq);
      sleep_ms(10);
    }
  });
  ASSERT_TRUE(wait_for([&] { return c->view().mode == "running"; }, 3.0)) << c->view().mode;
  sleep_ms(300);
  w.send(json{{"type", "stop"}});
  ASSERT_TRUE(wait_for([&] { return c->view().stopped_by != 0; }, 2.0));
  ASSERT_TRUE(wait_for([&] { return c->view().mode == "paused"; }, 2.0)) << c->view().mode;
  sleep_ms(600);  // braking at the acceleration limits
  const auto rest = c->view().q;
  sleep_ms(300);
  EXPECT_LT(max_abs_diff(c->view().q, rest), 1e-9) << "the commander's full input still moves a stopped robot";
  EXPECT_TRUE(wait_for([&] { return w.count("event") >= 1; }, 2.0));
  EXPECT_THAT(w.last("event")["text"].get<std::string>(), ::testing::HasSubstr("robot stopped by client"));
  w.send(json{{"type", "resume"}});  // a watcher cannot resume
  sleep_ms(200);
  EXPECT_NE(c->view().stopped_by, 0u);
  a.send(json{{"type", "resume"}});
  EXPECT_TRUE(wait_for([&] { return c->view().stopped_by == 0; }, 2.0));
  EXPECT_TRUE(wait_for([&] { return max_abs_diff(c->view().q, rest) > 1e-4; }, 3.0)) << "moves again after resume";
  run = false;
  driver.join();
  EXPECT_EQ(c->stats().stops, 1u);
}

// A commander can be pre-empted only by an explicit take-over, which everyone is told about.
TEST_F(ConsoleSocket, ACommanderIsPreemptedByAnExplicitLoggedTakeOver) {
  auto c = start();
  WsClient a, b;
  ASSERT_TRUE(a.connect(ws_uri(*c)));
  ASSERT_TRUE(b.connect(ws_uri(*c)));
  a.send(json{{"type", "request_control"}});
  ASSERT_TRUE(wait_for([&] { return a.is_commander(); }, 2.0));
  b.send(json{{"type", "request_control"}});  // asking is not taking
  sleep_ms(200);
  EXPECT_FALSE(b.is_commander());
  b.send(json{{"type", "take_control"}});
  ASSERT_TRUE(wait_for([&] { return b.is_commander() && !a.is_commander(); }, 2.0));
  EXPECT_TRUE(wait_for([&] { return a.count("event") >= 1; }, 2.0));
  EXPECT_THAT(a.last("event")["text"].get<std::string>(), ::testing::HasSubstr("took control from client"));
  EXPECT_EQ(c->stats().takeovers, 1u);
  // The old commander's input is now a watcher's: ignored and counted.
  const std::uint64_t ignored0 = c->stats().from_watchers;
  for (int i = 0; i < 20; ++i) a.input(1.0, static_cast<std::uint64_t>(i));
  EXPECT_TRUE(wait_for([&] { return c->stats().from_watchers >= ignored0 + 20; }, 2.0));
}

TEST_F(ConsoleSocket, DuplicateJsonKeysAreRefusedAndCounted) {
  auto c = start();
  WsClient a;
  ASSERT_TRUE(a.connect(ws_uri(*c)));
  a.send(json{{"type", "request_control"}});
  ASSERT_TRUE(wait_for([&] { return a.is_commander(); }, 2.0));
  // Which "axes" would win depends on the parser: refused.
  a.send(std::string(R"({"type":"input","seq":1,"axes":[0,0,0,0,0,0],"axes":[1,1,1,1,1,1],"clutch":false,"gripper":false})"));
  a.send(std::string(R"({"type":"release_control","type":"request_control"})"));
  EXPECT_TRUE(wait_for([&] { return c->drops().get(RejectReason::kDuplicateKey) == 2u; }, 2.0));
  EXPECT_TRUE(a.is_commander());
}
