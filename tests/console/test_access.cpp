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
  EXPECT_NO_THROW(ConsoleServer(o, {}));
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
