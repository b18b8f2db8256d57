// SpaceMouse end to end: a serial Magellan SpaceMouse emulated on a pty, the real spacenavd
// reading it, libspnav and SpaceMouseDevice on the other side. Skips when spacenavd is not
// installed or another spacenavd already owns /var/run/spnav.sock.
#include <fcntl.h>
#include <poll.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <functional>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "nudge/devices/spacemouse.hpp"
#include "nudge/runtime/loop.hpp"

using namespace nudge;
using namespace std::chrono_literals;

namespace {


bool daemon_listening(const std::string& path) {
  int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
  const bool ok = connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  close(fd);
  return ok;
}

// Magellan serial encoding: each nibble is sent as a character whose low 4 bits carry it.
char nib(unsigned v) { return "0AB3D56GH9:K<MN?"[v & 0xf]; }

std::string motion_packet(const int (&axes)[6]) {
  std::string p = "d";
  for (int a : axes) {
    const unsigned v = static_cast<unsigned>(a + 0x8000) & 0xffff;
    p += nib(v >> 12);
    p += nib(v >> 8);
    p += nib(v >> 4);
    p += nib(v);
  }
  return p + "\r";
}

std::string key_packet(unsigned buttons) { return std::string("k") + nib(buttons) + nib(buttons >> 4) + nib(buttons >> 8) + "\r"; }

struct EmulatedMagellan {
  int master = -1;
  std::string slave_path;
  std::thread responder;
  std::atomic<bool> stop{false};
  std::atomic<bool> identified{false};

  EmulatedMagellan() {
    master = posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) throw std::runtime_error("pty");
    slave_path = ptsname(master);
    responder = std::thread([this] {
      std::string seen;
      char buf[256];
      while (!stop) {
        pollfd p{master, POLLIN, 0};
        if (poll(&p, 1, 20) <= 0) continue;
        const ssize_t n = ::read(master, buf, sizeof buf);
        if (n <= 0) continue;
        seen.append(buf, static_cast<std::size_t>(n));
        // spacenavd first tries the Spaceball reset (we stay silent), then asks a
        // Magellan for its version with "vQ".
        if (!identified && seen.find("vQ\r") != std::string::npos) {
          send("vMAGELLAN  Version 6.60  3Dconnexion GmbH 05/11/01\r");
          identified = true;
        }
      }
    });
  }
  void send(const std::string& s) const {
    if (::write(master, s.data(), s.size()) != static_cast<ssize_t>(s.size())) ADD_FAILURE() << "pty write";
  }
  ~EmulatedMagellan() {
    stop = true;
    responder.join();
    close(master);
  }
};

bool wait_for(const std::function<bool()>& cond, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (cond()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return cond();
}

}  // namespace

TEST(SpaceMouseEndToEnd, MagellanOnPtyThroughSpacenavd) {
  if (access("/usr/bin/spacenavd", X_OK) != 0 && access("/usr/sbin/spacenavd", X_OK) != 0)
    GTEST_SKIP() << "spacenavd not installed";

  EmulatedMagellan dev;
  char dir_tmpl[] = "/tmp/nudge-spnav-XXXXXX";
  ASSERT_NE(mkdtemp(dir_tmpl), nullptr);
  // Debian's spacenavd 1.1 binds "run/spnav.sock" relative to its working directory (it is
  // started from / as a service): run it in a private directory so the test owns its socket.
  const std::string dir = dir_tmpl, cfg = dir + "/spnavrc", log = dir + "/spnavd.log";
  const std::string sock = dir + "/run/spnav.sock";
  ASSERT_EQ(mkdir((dir + "/run").c_str(), 0755), 0);
  std::ofstream(cfg) << "serial = " << dev.slave_path << "\n";

  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (chdir(dir.c_str()) != 0) _exit(126);
    execlp("spacenavd", "spacenavd", "-d", "-v", "-c", cfg.c_str(), "-l", log.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  struct Reaper {
    pid_t pid;
    bool done = false;
    void kill_now() {
      if (done) return;
      ::kill(pid, SIGTERM);
      int st = 0;
      waitpid(pid, &st, 0);
      done = true;
    }
    ~Reaper() { kill_now(); }
  } reaper{pid};

  ASSERT_TRUE(wait_for([&] { return dev.identified.load() && daemon_listening(sock); }, 10s))
      << "spacenavd did not detect the emulated Magellan; log:\n"
      << (std::stringstream() << std::ifstream(log).rdbuf()).str();

  devices::SpaceMouseDevice sm;
  hw::DeviceConfig cfgd;
  cfgd.scale = Vec6::Ones();       // counts in, counts out
  cfgd.deadband = Vec6::Zero();
  cfgd.options["axis_map"] = "1,2,3,4,5,6";  // spacenavd's axes unchanged
  cfgd.options["socket"] = sock;
  sm.configure(cfgd);
  sm.activate();
  hw::MasterSample s;

  // spacenavd flips the sign of the Magellan's z and rz to match the Spaceball.
  const int axes[6] = {120, -200, 150, 60, -75, 30};
  const Vec6 expect = (Vec6() << 120, -200, -150, 60, -75, -30).finished();
  auto matches = [&](const Vec6& e) {
    sm.read(s, 0);
    return s.valid && (s.x - e).cwiseAbs().maxCoeff() < 0.5;
  };
  // Repeat the packet: spacenavd may drop the very first one while the client registers.
  ASSERT_TRUE(wait_for([&] {
    dev.send(motion_packet(axes));
    return matches(expect);
  }, 3s)) << "got " << s.x.transpose();
  EXPECT_GT(sm.motion_events(), 0u);
  const auto t0 = s.t_ns;
  // Bounded wait, not a fixed sleep: on a loaded machine the reader thread may not have run.
  EXPECT_TRUE(wait_for([&] { sm.read(s, 0); return s.t_ns > t0; }, 2s))
      << "sample must be re-stamped while the daemon is alive";

  // Button 1 (bit 0) -> clutch (clutch_button 0); button 2 -> gripper.
  dev.send(key_packet(0x1));
  ASSERT_TRUE(wait_for([&] { sm.read(s, 0); return s.clutch && !s.gripper; }, 2s));
  dev.send(key_packet(0x2));
  ASSERT_TRUE(wait_for([&] { sm.read(s, 0); return !s.clutch && s.gripper; }, 2s));

  // Release: back to zero.
  const int zero[6] = {0, 0, 0, 0, 0, 0};
  ASSERT_TRUE(wait_for([&] {
    dev.send(motion_packet(zero));
    return matches(Vec6::Zero());
  }, 2s));

  // The daemon dies: the sample turns invalid / stops being re-stamped (watchdog input).
  reaper.kill_now();
  ASSERT_TRUE(wait_for([&] {
    sm.read(s, 0);
    return !s.valid || runtime::steady_now_ns() - s.t_ns > 50'000'000;
  }, 2s));
  sm.deactivate();
  std::remove(cfg.c_str());
  std::remove(log.c_str());
  std::remove(sock.c_str());
  std::remove((dir + "/run/spnavd.pid").c_str());
  rmdir((dir + "/run").c_str());
  rmdir(dir.c_str());
}

TEST(SpaceMouseDevice, ActivateWithoutDaemonFailsClearly) {
  devices::SpaceMouseDevice sm;
  hw::DeviceConfig cfg;
  cfg.options["socket"] = "/tmp/nudge-no-such-spacenavd.sock";
  sm.configure(cfg);
  EXPECT_THROW(sm.activate(), std::runtime_error);
  hw::DeviceConfig bad;
  bad.options["axis_map"] = "1,2,3";
  EXPECT_THROW(sm.configure(bad), std::invalid_argument);
}
