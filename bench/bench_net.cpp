// Round-trip latency of the DDS link over loopback between two processes (the benchmark
// forks an echo slave): the master publishes a command, the child answers with a state
// echoing it, the master waits for that echo. 1 kHz pacing, best effort, keep last 1, the
// same endpoints (and writer threads) as `nudge master` / `nudge slave`.
// /0: plain; /1: DDS Security with the keys of `nudge keys` (made once per run in a temporary
// folder), so one run gives the cost of security on the same machine at the same load.
// Counters (the round trip of the transport: the echo's time at the child is subtracted):
// median_us, p90_us, p99_us, max_us, jitter_us (standard deviation), lost (no echo
// within 50 ms), match_ms (master endpoint made -> matched both ways, the child starting at
// the same time), cpu_us (the master process's CPU time, all its threads, per round trip).
// The netns number comes from tests/netns/netns_pair.sh latency.
#if NUDGE_HAVE_NET
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <thread>
#include <vector>

#include "nudge/net/security.hpp"
#include "nudge/net/transport.hpp"

namespace {

// The lab's keys for the secured case, made once per process (removed at exit).
const std::filesystem::path& bench_keys() {
  static const std::filesystem::path dir = [] {
    char tmpl[] = "/tmp/nudge_bench_keys_XXXXXX";
    const std::filesystem::path d = mkdtemp(tmpl);
    nudge::net::LabKeysOptions k;
    k.dir = d;
    k.nodes = {{"master", nudge::net::NodeRole::kMaster}, {"slave", nudge::net::NodeRole::kSlave}};
    k.days = 1;
    nudge::net::make_lab_keys(k);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(bench_keys(), ec);
    });
    return d;
  }();
  return dir;
}

double process_cpu_us() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e6 + u.ru_utime.tv_usec + u.ru_stime.tv_usec;
}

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
        std::this_thread::sleep_for(std::chrono::microseconds(20));
      }
    }
  }
  _exit(0);
}

void BM_DdsRoundTripLoopback(benchmark::State& state) {
  const bool secured = state.range(0) != 0;
  nudge::net::DdsOptions o = bench_options();
  if (secured) (void)bench_keys();  // before the fork: the child needs them too
  nudge::net::DdsOptions child_o = o;
  if (secured) {
    o.security_dir = (bench_keys() / "master").string();
    child_o.security_dir = (bench_keys() / "slave").string();
  }
  const pid_t child = fork();
  if (child == 0) echo_child(child_o);
  std::vector<double> rtt_us;
  std::uint64_t lost = 0;
  double match_ms = 0.0, cpu_us = 0.0;
  {
    const auto t0 = std::chrono::steady_clock::now();
    nudge::net::MasterEndpoint ep(o);
    if (!ep.wait_for_peer(20.0)) {
      state.SkipWithError("echo slave not discovered");
    } else {
      match_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      const double cpu0 = process_cpu_us();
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
            // The echo's time at the child (its polling) is subtracted: the transport, both ways.
            rtt_us.push_back((rs.arrival.arrival_ns - c.stamp_ns - rs.msg.command_hold_ns) * 1e-3);
            got = true;
            break;
          }
          // Poll without spinning (the round trip is timed from the listener's arrival
          // stamp, not from here): a spinning thread would take the CPU the link needs.
          std::this_thread::sleep_for(std::chrono::microseconds(20));
        }
        if (!got) ++lost;
        next += std::chrono::milliseconds(1);
        std::this_thread::sleep_until(next);
      }
      cpu_us = (process_cpu_us() - cpu0) / static_cast<double>(state.iterations());
      c.sequence = UINT64_MAX;
      ep.publish(c);
    }
  }
  kill(child, SIGTERM);
  waitpid(child, nullptr, 0);
  if (!rtt_us.empty()) {
    double mean = 0.0, var = 0.0;
    for (double v : rtt_us) mean += v;
    mean /= static_cast<double>(rtt_us.size());
    for (double v : rtt_us) var += (v - mean) * (v - mean);
    std::sort(rtt_us.begin(), rtt_us.end());
    state.counters["median_us"] = rtt_us[rtt_us.size() / 2];
    state.counters["p90_us"] = rtt_us[std::min(rtt_us.size() - 1, rtt_us.size() * 90 / 100)];
    state.counters["p99_us"] = rtt_us[std::min(rtt_us.size() - 1, rtt_us.size() * 99 / 100)];
    state.counters["max_us"] = rtt_us.back();
    state.counters["jitter_us"] = std::sqrt(var / static_cast<double>(rtt_us.size()));
  }
  state.counters["lost"] = static_cast<double>(lost);
  state.counters["match_ms"] = match_ms;
  state.counters["cpu_us"] = cpu_us;
}
BENCHMARK(BM_DdsRoundTripLoopback)->ArgName("secured")->Arg(0)->Arg(1)->Iterations(3000)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
#endif
