#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "nudge/console/access.hpp"
#include "nudge/console/server.hpp"

using namespace nudge::console;

TEST(Access, LoopbackAddresses) {
  EXPECT_TRUE(is_loopback_address("127.0.0.1"));
  EXPECT_TRUE(is_loopback_address("127.1.2.3"));
  EXPECT_TRUE(is_loopback_address("::1"));
  EXPECT_TRUE(is_loopback_address("localhost"));
  EXPECT_FALSE(is_loopback_address("0.0.0.0"));
  EXPECT_FALSE(is_loopback_address("192.168.1.5"));
  EXPECT_FALSE(is_loopback_address("::"));
  EXPECT_FALSE(is_loopback_address("1127.0.0.1"));
}

TEST(Access, QueryParameters) {
  EXPECT_EQ(query_parameter("/ws?token=abc", "token"), "abc");
  EXPECT_EQ(query_parameter("/ws?x=1&token=a%2Bb&y", "token"), "a+b");
  EXPECT_EQ(query_parameter("/ws?tokens=abc", "token"), std::nullopt);
  EXPECT_EQ(query_parameter("/ws", "token"), std::nullopt);
  EXPECT_EQ(query_parameter("/ws?token=%zz", "token"), std::nullopt);
  EXPECT_EQ(query_parameter("/ws?token=%4", "token"), std::nullopt);
  EXPECT_EQ(target_path("/a/b?c=d"), "/a/b");
}

TEST(Access, TokenCheck) {
  const TokenCheck none;
  EXPECT_FALSE(none.required());
  EXPECT_TRUE(none.allows_target("/"));
  const TokenCheck t("s3cret");
  EXPECT_TRUE(t.required());
  EXPECT_TRUE(t.allows("s3cret"));
  EXPECT_FALSE(t.allows("s3cre"));
  EXPECT_FALSE(t.allows("s3cret!"));
  EXPECT_FALSE(t.allows("S3cret"));
  EXPECT_FALSE(t.allows(""));
  EXPECT_TRUE(t.allows_target("/ws?token=s3cret"));
  EXPECT_FALSE(t.allows_target("/ws?token=wrong"));
  EXPECT_FALSE(t.allows_target("/ws"));
}

TEST(Access, NonLoopbackBindNeedsToken) {
  ServerOptions o;
  o.bind_address = "0.0.0.0";
  EXPECT_THROW(ConsoleServer(o, {}), std::invalid_argument);
  o.token = "t";
  EXPECT_THROW(ConsoleServer(o, {}), std::invalid_argument) << "a one-character token";
  o.token = std::string(kMinTokenChars, 'k');
  EXPECT_NO_THROW(ConsoleServer(o, {}));
}

TEST(Access, HostHeaderNamesThisConsoleOnly) {
  for (const char* h : {"localhost", "localhost:8080", "127.0.0.1:8080", "127.9.9.9", "[::1]:8080", "LOCALHOST:1"})
    EXPECT_TRUE(host_allowed(h, "127.0.0.1")) << h;
  for (const char* h : {"", "attacker.example", "attacker.example:8080", "127.0.0.1.attacker.example", "localhost.evil",
                        "192.168.1.5:8080", "[::1", "127.0.0.1:", "127.0.0.1:80a", "localhost:8080:1"})
    EXPECT_FALSE(host_allowed(h, "127.0.0.1")) << h;
  // Bound to one address: that address too; bound to all: any IP literal (never a name).
  EXPECT_TRUE(host_allowed("192.168.1.5:8080", "192.168.1.5"));
  EXPECT_FALSE(host_allowed("192.168.1.6:8080", "192.168.1.5"));
  EXPECT_TRUE(host_allowed("10.1.2.3:8080", "0.0.0.0"));
  EXPECT_TRUE(host_allowed("[fe80::1]:8080", "::"));
  EXPECT_FALSE(host_allowed("robot-cell.lab:8080", "0.0.0.0"));
  EXPECT_TRUE(host_allowed("Robot-Cell.lab:8080", "0.0.0.0", {"robot-cell.lab"}));
}

TEST(Access, GeneratedTokensHave128Bits) {
  const std::string a = generate_token(), b = generate_token();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(a, b);
}

TEST(Access, AttemptLimiterBudgetsFailuresPerAddressAndRefills) {
  AttemptLimiter::Params p;
  p.burst = 3;
  p.per_s = 2;
  p.global_burst = 5;
  p.global_per_s = 1;
  AttemptLimiter l(p);
  using C = AttemptLimiter::Clock;
  const C::time_point t0 = C::now();
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(l.allow("a", t0)) << i;
    l.failed("a", t0);
  }
  EXPECT_FALSE(l.allow("a", t0)) << "burst spent";
  EXPECT_TRUE(l.allow("b", t0)) << "another address has its own budget";
  EXPECT_FALSE(l.allow("a", t0 + std::chrono::milliseconds(400)));
  EXPECT_TRUE(l.allow("a", t0 + std::chrono::milliseconds(500))) << "one attempt per 1/per_s";
  l.failed("a", t0 + std::chrono::milliseconds(500));
  EXPECT_FALSE(l.allow("a", t0 + std::chrono::milliseconds(500)));
  // The global budget: 5 failures from anywhere within a second stop everyone.
  l.failed("b", t0 + std::chrono::milliseconds(500));
  l.failed("c", t0 + std::chrono::milliseconds(500));
  EXPECT_FALSE(l.allow("d", t0 + std::chrono::milliseconds(500)));
  EXPECT_TRUE(l.allow("d", t0 + std::chrono::milliseconds(1600)));
  EXPECT_GE(l.refused(), 3u);
}

TEST(Access, TakeOverReplacesTheCommanderExplicitly) {
  ControlArbiter a;
  EXPECT_TRUE(a.request(1));
  EXPECT_FALSE(a.request(2));
  EXPECT_EQ(a.take(2), 1u);
  EXPECT_TRUE(a.is_commander(2));
  EXPECT_FALSE(a.is_commander(1));
  EXPECT_EQ(a.take(2), 2u) << "already the commander";
  EXPECT_EQ(a.take(ControlArbiter::kNobody), 2u);
  EXPECT_TRUE(a.is_commander(2)) << "nobody cannot take control";
}

TEST(Access, SingleCommander) {
  ControlArbiter a;
  EXPECT_EQ(a.commander(), ControlArbiter::kNobody);
  EXPECT_FALSE(a.request(ControlArbiter::kNobody));
  EXPECT_TRUE(a.request(1));
  EXPECT_FALSE(a.request(2));  // watcher until 1 leaves
  EXPECT_TRUE(a.is_commander(1));
  EXPECT_FALSE(a.is_commander(2));
  EXPECT_FALSE(a.release(2));  // a watcher cannot release someone else's control
  EXPECT_TRUE(a.is_commander(1));
  EXPECT_TRUE(a.disconnected(1));
  EXPECT_FALSE(a.is_commander(1));
  EXPECT_TRUE(a.request(2));
  EXPECT_TRUE(a.request(2));  // idempotent
}

TEST(Access, SingleCommanderUnderContention) {
  for (int round = 0; round < 50; ++round) {
    ControlArbiter a;
    std::vector<int> won(8, 0);
    std::vector<std::thread> ts;
    for (int i = 0; i < 8; ++i) ts.emplace_back([&, i] { won[static_cast<std::size_t>(i)] = a.request(static_cast<ControlArbiter::ClientId>(i + 1)); });
    for (auto& t : ts) t.join();
    int winners = 0;
    for (int w : won) winners += w;
    EXPECT_EQ(winners, 1);
  }
}

TEST(Access, StaticPathsStayInsideRoot) {
  const std::filesystem::path root = "/srv/web";
  EXPECT_EQ(resolve_static(root, "/"), root / "index.html");
  EXPECT_EQ(resolve_static(root, "/vendor/three.module.js"), root / "vendor/three.module.js");
  EXPECT_EQ(resolve_static(root, "/../etc/passwd"), std::nullopt);
  EXPECT_EQ(resolve_static(root, "/a/../../etc/passwd"), std::nullopt);
  EXPECT_EQ(resolve_static(root, "//etc/passwd"), std::nullopt);
  EXPECT_EQ(resolve_static(root, "/a\\..\\b"), std::nullopt);
  EXPECT_EQ(resolve_static(root, "relative"), std::nullopt);
  EXPECT_EQ(mime_type("x/app.js"), "text/javascript; charset=utf-8");
}
