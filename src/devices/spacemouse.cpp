// SpaceMouse backend: libspnav (spacenavd's UNIX-socket protocol) on a reader thread.
#include "nudge/devices/spacemouse.hpp"

#include <poll.h>
#include <spnav.h>
#include <sys/socket.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <string>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "nudge/runtime/loop.hpp"
#include "options.hpp"

namespace nudge::devices {

namespace {
std::atomic<bool> g_spnav_in_use{false};  // libspnav keeps one global connection per process
constexpr int kFullDeflection = 350;      // counts at full deflection (typical 3Dconnexion device)
}  // namespace

struct SpaceMouseDevice::Impl {
  DeviceConfig cfg;
  std::array<int, 6> axis_map{-3, -1, 2, -6, -4, 5};
  int clutch_button = 0, gripper_button = 1;
  std::string socket_path;  // empty: libspnav's default (/var/run/spnav.sock or $SPNAV_SOCKET)
  bool configured = false;
  AxisShaper shaper;
  DeviceCapabilities caps;

  runtime::TripleBuffer<MasterSample> samples;
  MasterSample current;
  std::thread reader;
  std::atomic<bool> active{false}, stop{false};
  std::atomic<std::uint64_t> motions{0}, buttons_ev{0};

  void run() noexcept;
};

SpaceMouseDevice::SpaceMouseDevice() : impl_(std::make_unique<Impl>()) { impl_->cfg = default_config(); }

DeviceConfig SpaceMouseDevice::default_config() const {
  DeviceConfig d;
  d.scale = Vec6::Constant(0.1 / kFullDeflection);  // 0.1 m at full deflection
  d.scale.tail<3>().setConstant(0.5 / kFullDeflection);  // 0.5 rad at full deflection
  d.deadband = Vec6::Constant(8.0);  // counts: the puck never rests exactly at 0
  return d;
}

SpaceMouseDevice::~SpaceMouseDevice() { deactivate(); }

DeviceCapabilities SpaceMouseDevice::capabilities() const {
  DeviceCapabilities c;
  c.name = "3Dconnexion SpaceMouse (spacenavd)";
  c.spring_centred = true;
  c.has_force_output = false;
  Vec6 full;
  for (int i = 0; i < 6; ++i) full[i] = std::abs(impl_->cfg.scale[i]) * kFullDeflection * 1.5;
  if (impl_->cfg.rate_mode) full = Vec6::Constant(1.0);
  c.x_min = -full.cwiseMax(1e-6);
  c.x_max = full.cwiseMax(1e-6);
  c.nominal_rate_hz = 500.0;  // re-stamped at ~500 Hz; device events arrive at up to ~60-120 Hz
  return c;
}

void SpaceMouseDevice::configure(const DeviceConfig& config) {
  if (impl_->active) throw std::logic_error("SpaceMouseDevice: deactivate before configure");
  detail::check_common(config);
  detail::check_known(config, "spacemouse", {"axis_map", "clutch_button", "gripper_button", "socket"});
  impl_->socket_path = detail::get_string(config, "socket", "");
  impl_->axis_map = detail::get_axis_map(config, "axis_map", "-3,-1,2,-6,-4,5", 6);
  impl_->clutch_button = detail::get_int(config, "clutch_button", 0, -1, 31);
  impl_->gripper_button = detail::get_int(config, "gripper_button", 1, -1, 31);
  impl_->cfg = config;
  impl_->caps = capabilities();
  impl_->shaper.configure(config, impl_->caps.x_min, impl_->caps.x_max);
  impl_->configured = true;
}

void SpaceMouseDevice::activate() {
  if (!impl_->configured) throw std::logic_error("SpaceMouseDevice: configure() before activate()");
  if (impl_->active) return;
  if (g_spnav_in_use.exchange(true)) throw std::runtime_error("SpaceMouseDevice: libspnav is already in use in this process");
  // libspnav takes its socket path from $SPNAV_SOCKET (then /etc/spnavrc, then /var/run/spnav.sock).
  if (!impl_->socket_path.empty()) setenv("SPNAV_SOCKET", impl_->socket_path.c_str(), 1);
  if (spnav_open() == -1) {
    g_spnav_in_use = false;
    const char* env = std::getenv("SPNAV_SOCKET");
    throw std::runtime_error(std::string("SpaceMouseDevice: cannot connect to spacenavd at ") +
                             (env ? env : "/var/run/spnav.sock") + ": is spacenavd running?");
  }
  spnav_client_name("nudge");
  impl_->shaper.reset();
  impl_->current = MasterSample{};
  impl_->stop = false;
  impl_->active = true;
  impl_->reader = std::thread([this] { impl_->run(); });
}

void SpaceMouseDevice::deactivate() noexcept {
  if (!impl_->active.exchange(false)) return;
  impl_->stop = true;
  if (impl_->reader.joinable()) impl_->reader.join();
  spnav_close();
  g_spnav_in_use = false;
}

bool SpaceMouseDevice::active() const noexcept { return impl_->active; }

bool SpaceMouseDevice::read(MasterSample& out, TimeNs) noexcept {
  if (!impl_->active.load(std::memory_order_acquire)) return false;
  impl_->samples.read(impl_->current);
  out = impl_->current;
  return true;
}

// No force output: nothing to render, but the write "succeeds" while the device is active.
bool SpaceMouseDevice::write(const Wrench&) noexcept { return impl_->active.load(std::memory_order_acquire); }

std::uint64_t SpaceMouseDevice::motion_events() const noexcept { return impl_->motions; }
std::uint64_t SpaceMouseDevice::button_events() const noexcept { return impl_->buttons_ev; }

void SpaceMouseDevice::Impl::run() noexcept {
  const int fd = spnav_fd();
  Vec6 raw = Vec6::Zero();  // spacenavd axes: x, y, z, rx, ry, rz (counts)
  std::uint32_t bits = 0;
  bool connected = fd >= 0;
  TimeNs last = runtime::steady_now_ns();
  while (!stop.load(std::memory_order_acquire)) {
    if (connected) {
      pollfd p{fd, POLLIN, 0};
      const int r = poll(&p, 1, 2);  // wake at least every 2 ms to re-stamp the sample
      if (r < 0 && errno != EINTR) connected = false;
      if (r > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL))) connected = false;
      if (r > 0 && (p.revents & POLLIN)) {
        char c;
        if (recv(fd, &c, 1, MSG_PEEK | MSG_DONTWAIT) == 0) connected = false;  // daemon closed the socket
        spnav_event ev;
        while (connected && spnav_poll_event(&ev) > 0) {
          if (ev.type == SPNAV_EVENT_MOTION) {
            raw << ev.motion.x, ev.motion.y, ev.motion.z, ev.motion.rx, ev.motion.ry, ev.motion.rz;
            motions.fetch_add(1, std::memory_order_relaxed);
          } else if (ev.type == SPNAV_EVENT_BUTTON) {
            if (ev.button.bnum >= 0 && ev.button.bnum < 32) {
              const std::uint32_t b = 1u << ev.button.bnum;
              bits = ev.button.press ? (bits | b) : (bits & ~b);
            }
            buttons_ev.fetch_add(1, std::memory_order_relaxed);
          }
        }
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    const TimeNs now = runtime::steady_now_ns();
    Vec6 mapped;
    for (int j = 0; j < 6; ++j) {
      const int src = axis_map[static_cast<std::size_t>(j)];
      mapped[j] = src == 0 ? 0.0 : (src > 0 ? 1.0 : -1.0) * raw[std::abs(src) - 1];
    }
    MasterSample& s = samples.write_slot();
    shaper.update(mapped, static_cast<double>(now - last) * 1e-9, s.x, s.xd);
    last = now;
    s.buttons = bits;
    s.clutch = clutch_button >= 0 && (bits >> clutch_button) & 1u;
    s.gripper = gripper_button >= 0 && (bits >> gripper_button) & 1u;
    s.valid = connected;
    // A dead daemon stops the re-stamping, so the loop's watchdog sees the input age grow.
    if (connected) s.t_ns = now;
    samples.publish();
  }
}

}  // namespace nudge::devices
