#include "live_console.hpp"

#include <mutex>
#include <nlohmann/json.hpp>

#include "nudge/console/session.hpp"
#include "nudge/sim/kinematic_slave.hpp"

namespace nudge::console::testing {

struct LiveConsole::Impl {
  SessionOptions so;
  std::unique_ptr<ConsoleSession> session;
  std::unique_ptr<ConsoleServer> server;
  mutable std::mutex m;
  LoopView view;
};

LiveConsole::LiveConsole(const LiveConsoleOptions& o) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.so.input = o.sim_device ? InputKind::kSim : InputKind::kBrowser;
  s.so.condition = o.condition;
  s.session = std::make_unique<ConsoleSession>(s.so, std::make_unique<sim::KinematicSlave>(s.so.scene));
  ServerOptions srv;
  srv.bind_address = o.bind;
  srv.port = 0;
  srv.token = o.token;
  srv.web_root = o.web_root;
  srv.state_rate_hz = o.state_rate_hz;
  srv.allowed_hosts = o.allowed_hosts;
  ServerHooks hooks;
  hooks.on_message = [&s](ClientId id, const ClientMessage& msg) {
    const std::string err = s.session->handle(msg, id);
    if (!err.empty()) s.server->send_to(id, nlohmann::json{{"type", "error"}, {"message", err}}.dump());
  };
  hooks.make_state = [&s] {
    std::string text = s.session->make_state();
    const runtime::LoopSnapshot snap = s.session->last_snapshot();
    std::lock_guard l(s.m);
    for (int i = 0; i < 6; ++i) {
      s.view.q[static_cast<std::size_t>(i)] = snap.q[i];
      s.view.master_x[static_cast<std::size_t>(i)] = snap.master.x[i];
    }
    s.view.mode = runtime::to_string(snap.mode);
    s.view.watchdog_trips = snap.counters.watchdog_trips;
    s.view.stopped_by = s.session->stopped_by();
    ++s.view.states;
    return text;
  };
  hooks.welcome = [&s] { return s.session->scene_json(); };
  hooks.on_commander_left = [&s](ClientId) { s.session->commander_left(); };
  s.server = std::make_unique<ConsoleServer>(srv, hooks);
  s.server->start();
}

LiveConsole::~LiveConsole() {
  if (impl_->server) impl_->server->stop();
}
std::uint16_t LiveConsole::port() const { return impl_->server->port(); }
ServerStats LiveConsole::stats() const { return impl_->server->stats(); }
const DropCounters& LiveConsole::drops() const { return impl_->server->drops(); }
LoopView LiveConsole::view() const {
  std::lock_guard l(impl_->m);
  return impl_->view;
}
std::array<double, 6> LiveConsole::q_home() const {
  std::array<double, 6> q{};
  for (int i = 0; i < 6; ++i) q[static_cast<std::size_t>(i)] = impl_->so.scene.q_home[i];
  return q;
}

}  // namespace nudge::console::testing
