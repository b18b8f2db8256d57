// Round-trip latency of the DDS link over loopback between two processes (the benchmark
// forks an echo slave): the master publishes a command, the child answers with a state
// echoing it, the master waits for that echo. 1 kHz pacing, best effort, keep last 1, the
// same endpoints (and writer threads) as `nudge master` / `nudge slave`.
// Counters: median_us, p99_us, lost (no echo within 50 ms). The netns number comes from
// tests/netns/netns_pair.sh latency.
#if NUDGE_HAVE_NET
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

#include "nudge/net/transport.hpp"

namespace {

nudge::net::DdsOptions bench_options() {
  nudge::net::DdsOptions o;
  o.domain_id = 200 + static_cast<std::uint32_t>(getpid() % 30);
  o.partition = "bench_" + std::to_string(getpid());
  o.network_interface = "lo";
  o.peers = {"127.0.0.1"};
  o.joint_states_decimation = 0;
  return o;
}

[[noreturn]] void echo_child(const nudge::net::DdsOptions& o) {
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  {
    const std::vector<std::string> names{"j1", "j2", "j3", "j4", "j5", "j6"};
    nudge::net::SlaveEndpoint ep(o, names);
    nudge::net::Received<nudge::net::CommandMsg> rc;
    nudge::net::StateMsg st;
    st.session = 2;
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < end) {
      if (ep.latest(rc)) {
        const std::int64_t now = nudge::net::steady_now_ns();
        ++st.sequence;
        st.command_sequence_echo = rc.msg.sequence;
        st.command_stamp_echo_ns = rc.msg.stamp_ns;
        st.command_hold_ns = now - rc.arrival.arrival_ns;
        ep.publish(st);
        if (rc.msg.sequence == UINT64_MAX) break;  // parent done
      } else {
        std::this_thread::yield();
      }
    }
  }
  _exit(0);
}

void BM_DdsRoundTripLoopback(benchmark::State& state) {
  const nudge::net::DdsOptions o = bench_options();
  const pid_t child = fork();
  if (child == 0) echo_child(o);
  std::vector<double> rtt_us;
  std::uint64_t lost = 0;
  {
    nudge::net::MasterEndpoint ep(o);
    if (!ep.wait_for_peer(20.0)) {
      state.SkipWithError("echo slave not discovered");
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      nudge::net::CommandMsg c;
      c.session = 1;
      nudge::net::Received<nudge::net::StateMsg> rs;
      auto next = std::chrono::steady_clock::now();
      for (auto _ : state) {
        c.sequence++;
        c.stamp_ns = nudge::net::steady_now_ns();
        ep.publish(c);
        const std::int64_t deadline = c.stamp_ns + 50'000'000;
        bool got = false;
        while (nudge::net::steady_now_ns() < deadline) {
          if (ep.latest(rs) && rs.msg.command_sequence_echo == c.sequence) {
            rtt_us.push_back((rs.arrival.arrival_ns - c.stamp_ns) * 1e-3);
            got = true;
            break;
          }
          std::this_thread::yield();
        }
        if (!got) ++lost;
        next += std::chrono::milliseconds(1);
        std::this_thread::sleep_until(next);
      }
      c.sequence = UINT64_MAX;
      ep.publish(c);
    }
  }
  kill(child, SIGTERM);
  waitpid(child, nullptr, 0);
  if (!rtt_us.empty()) {
    std::sort(rtt_us.begin(), rtt_us.end());
    state.counters["median_us"] = rtt_us[rtt_us.size() / 2];
    state.counters["p99_us"] = rtt_us[std::min(rtt_us.size() - 1, rtt_us.size() * 99 / 100)];
    state.counters["max_us"] = rtt_us.back();
  }
  state.counters["lost"] = static_cast<double>(lost);
}
BENCHMARK(BM_DdsRoundTripLoopback)->Iterations(3000)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
#endif
