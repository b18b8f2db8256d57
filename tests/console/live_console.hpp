#pragma once
// A real console (ConsoleSession on the kinematic slave + ConsoleServer on an ephemeral
// 127.0.0.1 port, wired as apps/nudge/cmd_console.cpp does) for the socket-level tests.
// C++17-clean interface: the websocketpp client test is compiled as C++17.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "nudge/console/protocol.hpp"
#include "nudge/console/server.hpp"

namespace nudge::console::testing {

struct LiveConsoleOptions {
  std::string bind = "127.0.0.1";
  std::string token;
  std::filesystem::path web_root;
  double state_rate_hz = 100.0;
  // Teleoperation by default: no autonomous motion, so the robot moves only on input.
  std::string condition = "T+VV";
  bool sim_device = false;  // --device sim: the page's axes push hand forces on the simulated master
  std::vector<std::string> allowed_hosts;
};

// What the server thread last saw of the loop (copied under a lock in the state hook).
struct LoopView {
  std::array<double, 6> q{};
  std::array<double, 6> master_x{};
  std::string mode;
  std::uint64_t watchdog_trips = 0, states = 0;
  std::uint64_t stopped_by = 0;
};

class LiveConsole {
 public:
  explicit LiveConsole(const LiveConsoleOptions& o);
  ~LiveConsole();
  std::uint16_t port() const;
  ServerStats stats() const;
  const DropCounters& drops() const;
  LoopView view() const;
  std::array<double, 6> q_home() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nudge::console::testing
