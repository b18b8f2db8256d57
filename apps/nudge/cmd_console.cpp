// `nudge console`: the operator console in the browser (docs/console.md).
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>
#include <vector>

#include "command.hpp"
#include "seed.hpp"

#if defined(NUDGE_HAVE_CONSOLE) && defined(NUDGE_CONSOLE_HAS_SESSION)
#include <nlohmann/json.hpp>

#include "nudge/console/access.hpp"
#include "nudge/console/server.hpp"
#include "nudge/console/session.hpp"
#include "nudge/sim/trial.hpp"
#include "nudge/slaves/slaves.hpp"
#include "record_args.hpp"
#include "robot_args.hpp"
#include "slave_args.hpp"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void console_on_signal(int) { g_stop = true; }

struct ConsoleOptions {
  std::string device = "browser", bind = "127.0.0.1", token, condition = "S+VV";
  nudge::app::SlaveArgs slave;
  bool no_token = false;
  std::vector<std::string> allow_hosts;
  int port = 8080;
  std::string out, web_root;
  std::uint64_t seed = 2018;
  int repetitions = 2;
  double rate_hz = 100.0, duration_s = 0.0;
  std::string config;  // trial YAML: its control:, robot: and scene: sections
  nudge::app::RobotArgs robot;
  nudge::app::RecordArgs record;
};

std::filesystem::path default_web_root() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("NUDGE_CONSOLE_WEB")) return env;
  const fs::path build = NUDGE_CONSOLE_BUILD_WEB_DIR;
  if (fs::exists(build / "index.html")) return build;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "nudge" / "console";
    if (fs::exists(installed / "index.html")) return installed;
  }
  return build;
}

int run_console(const ConsoleOptions& o) {
  using namespace nudge;
  console::SessionOptions so;
  if (o.device == "browser") so.input = console::InputKind::kBrowser;
  else if (o.device == "sim") so.input = console::InputKind::kSim;
  else {
    so.input = console::InputKind::kHardware;
    so.hardware_device = o.device;
  }
  if (!o.out.empty()) so.study_dir = o.out;
  so.seed = o.seed;
  so.repetitions = o.repetitions;
  so.condition = o.condition;
  if (!o.config.empty()) {
    const sim::TrialConfig t = sim::load_trial_config(o.config);
    so.control = t.control;
    so.scene = t.scene;
  }
  app::apply_robot(o.robot, so.scene);

  // The backend's constraint costs (MuJoCo: the table, a real obstacle there) join the cues.
  slaves::SlaveSetup setup = slaves::make_slave(o.slave.backend, sim::scene_robot(so.scene), so.scene, app::backend_options(o.slave));
  // --record: opened before the session starts its loop (a bad path fails here, naming the
  // option). Every tick of the loop, across its restarts (trials, resets, conditions),
  // drained on the server's thread whether or not a page is connected (docs/recording.md).
  std::unique_ptr<app::LoopRecording> recording;
  if (!o.record.path.empty()) recording = std::make_unique<app::LoopRecording>(o.record, sim::scene_robot(so.scene));
  console::SessionOptions sopt = so;
  console::ConsoleSession session(std::move(sopt), std::move(setup.slave), std::move(setup.extra_cost));
  if (recording)
    session.set_log_tap([&](const runtime::LogRecord& r, std::uint64_t tick) { recording->push(r, tick); });

  console::ServerOptions srv;
  srv.bind_address = o.bind;
  srv.port = static_cast<std::uint16_t>(o.port);
  // A token by default (128 bits), also on loopback: another user or program on this host
  // could otherwise command the robot. --no-token: loopback only.
  if (o.no_token && !o.token.empty()) throw std::invalid_argument("console: --token and --no-token contradict each other");
  if (o.no_token && !console::is_loopback_address(o.bind))
    throw std::invalid_argument("console: --no-token is for a loopback bind only");
  srv.token = o.no_token ? std::string() : (o.token.empty() ? console::generate_token() : o.token);
  srv.allowed_hosts = o.allow_hosts;
  srv.web_root = o.web_root.empty() ? default_web_root() : std::filesystem::path(o.web_root);
  srv.state_rate_hz = o.rate_hz;
  if (!std::filesystem::exists(srv.web_root / "index.html"))
    std::cerr << "nudge console: warning: no front end in " << srv.web_root << "\n";

  console::ConsoleServer* server_ptr = nullptr;
  console::ServerHooks hooks;
  hooks.on_message = [&](console::ClientId id, const console::ClientMessage& m) {
    std::string err;
    try {
      err = session.handle(m, id);
    } catch (const std::exception& e) {
      err = e.what();
    }
    if (!err.empty() && server_ptr) server_ptr->send_to(id, nlohmann::json{{"type", "error"}, {"message", err}}.dump());
  };
  hooks.make_state = [&] { return session.make_state(); };
  hooks.welcome = [&] { return session.scene_json(); };
  hooks.on_commander_left = [&](console::ClientId) { session.commander_left(); };
  hooks.idle = [&] { session.service(); };
  console::ConsoleServer server(srv, hooks);
  server_ptr = &server;
  server.start();

  std::signal(SIGINT, console_on_signal);
  std::signal(SIGTERM, console_on_signal);
  std::cout << "nudge console: serving http://" << (o.bind == "0.0.0.0" ? "127.0.0.1" : o.bind) << ":" << server.port()
            << "/" << (srv.token.empty() ? "" : "?token=" + srv.token) << "  (device " << o.device << ", slave " << o.slave.backend
            << ", arm " << so.scene.robot.describe() << (o.out.empty() ? "" : ", study " + o.out) << ")" << std::endl;
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (o.duration_s > 0 && std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(o.duration_s)) break;
  }
  server.stop();
  session.stop_loop();  // its last records to --record; the server's thread has stopped, so this is the only producer
  const auto st = server.stats();
  const auto t = session.timing();
  std::cout << "nudge console: stopped. connections " << st.connections << ", messages " << st.messages << ", dropped "
            << st.dropped << ", from watchers " << st.from_watchers << ", states sent " << st.states_sent
            << "; loop ticks " << t.counters.ticks << ", overruns " << t.counters.overruns << ", watchdog trips "
            << t.counters.watchdog_trips << std::endl;
  if (recording) {
    recording->finish();
    recording->print(std::cout);
    if (!recording->error().empty()) {
      std::cerr << "nudge console: error: " << recording->error() << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace

static nudge::app::Registrar reg{
    "console", "Operator console in the browser (3D view, keyboard/mouse master, study protocol)",
    [](CLI::App& sub) -> nudge::app::Runner {
      auto o = std::make_shared<ConsoleOptions>();
      sub.add_option("--device", o->device, nudge::app::device_help())->check(nudge::app::device_validator({"browser"}));
      nudge::app::add_slave_options(sub, o->slave);
      sub.add_option("--config", o->config, "Trial YAML (its control:, robot: and scene: sections)")->check(CLI::ExistingFile);
      nudge::app::add_robot_options(sub, o->robot);
      sub.add_option("--port", o->port, "TCP port (0: any free port)")->check(CLI::Range(0, 65535))->capture_default_str();
      sub.add_option("--bind", o->bind, "Address to listen on (non-loopback needs --token)")->capture_default_str();
      sub.add_option("--token", o->token, "Access token required on every request (?token=T), >= 16 characters "
                                          "(default: a generated 128-bit one, printed with the address)");
      sub.add_flag("--no-token", o->no_token, "No access token (loopback bind only: any local user can then command)");
      sub.add_option("--allow-host", o->allow_hosts,
                     "A host name the page may be opened by (Host header; loopback names and the bind address always)");
      sub.add_option("--out", o->out, "Study folder (protocol.json, trials.csv, likert.csv, preferences.csv, logs/)");
      sub.add_option("--seed", o->seed, "Seed of the counterbalanced condition order")->check(nudge::app::seed_validator())->capture_default_str();
      sub.add_option("--repetitions", o->repetitions, "Recorded trials per condition (paper: 2)")
          ->check(CLI::Range(1, 20))
          ->capture_default_str();
      sub.add_option("--condition", o->condition, "Condition without a study (S+PV, S+VV, T+PV, T+VV)")
          ->check(CLI::IsMember({"S+PV", "S+VV", "T+PV", "T+VV"}))
          ->capture_default_str();
      sub.add_option("--web-root", o->web_root, "Folder of the front end (default: the build's copy)");
      sub.add_option("--state-rate", o->rate_hz, "State messages per second")->check(CLI::Range(1.0, 1000.0))
          ->capture_default_str();
      sub.add_option("--duration", o->duration_s, "Exit after this many seconds (0: until Ctrl-C)");
      nudge::app::add_record_options(sub, o->record);
      return [o]() -> int { return run_console(*o); };
    }};

#else
static nudge::app::Registrar reg{"console", "Operator console in the browser (not built: needs sim, runtime, devices)",
                                 [](CLI::App&) -> nudge::app::Runner {
                                   return []() -> int {
                                     std::cerr << "nudge console: error: not available in this build\n";
                                     return 1;
                                   };
                                 }};
#endif
