// netdelay: holds packets of an iptables NFQUEUE for a fixed time before accepting them,
// to inject one-way delay where the kernel has no netem qdisc. Used by tests/netns/.
//
//   iptables -A INPUT -p udp -j NFQUEUE --queue-num 7 --queue-bypass
//   netdelay --queue 7 --delay-ms 20 --duration 30
//
// With --queue-bypass, packets pass undelayed when netdelay is not running. The program
// exits after --duration seconds (bounded test time), accepting whatever it still holds.
#include <libnetfilter_queue/libnetfilter_queue.h>
#include <linux/netfilter.h>
#include <endian.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <string>

namespace {

struct Held {
  std::uint32_t id;
  std::int64_t due_ns;
};

std::deque<Held> held;
std::int64_t delay_ns = 0;
std::uint64_t packets = 0;
volatile std::sig_atomic_t stop = 0;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

int on_packet(struct nfq_q_handle*, struct nfgenmsg*, struct nfq_data* nfa, void*) {
  const struct nfqnl_msg_packet_hdr* ph = nfq_get_msg_packet_hdr(nfa);
  if (ph == nullptr) return 0;
  held.push_back({be32toh(ph->packet_id), now_ns() + delay_ns});
  ++packets;
  return 0;
}

void usage() {
  std::fprintf(stderr, "usage: netdelay --queue N --delay-ms D [--duration S]\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  int queue = -1;
  double delay_ms = -1, duration_s = 60;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage();
    if (a == "--queue")
      queue = std::atoi(argv[++i]);
    else if (a == "--delay-ms")
      delay_ms = std::atof(argv[++i]);
    else if (a == "--duration")
      duration_s = std::atof(argv[++i]);
    else
      usage();
  }
  if (queue < 0 || queue > 65535 || !(delay_ms >= 0 && delay_ms <= 10000) || !(duration_s > 0 && duration_s <= 3600))
    usage();
  delay_ns = static_cast<std::int64_t>(delay_ms * 1e6);
  std::signal(SIGINT, [](int) { stop = 1; });
  std::signal(SIGTERM, [](int) { stop = 1; });

  struct nfq_handle* h = nfq_open();
  if (h == nullptr) {
    std::perror("netdelay: nfq_open");
    return 1;
  }
  struct nfq_q_handle* qh = nfq_create_queue(h, static_cast<std::uint16_t>(queue), &on_packet, nullptr);
  if (qh == nullptr) {
    std::perror("netdelay: nfq_create_queue");
    nfq_close(h);
    return 1;
  }
  nfq_set_mode(qh, NFQNL_COPY_META, 0);  // only the verdict is needed, not the payload
  nfq_set_queue_maxlen(qh, 65536);
  const int fd = nfq_fd(h);
  char buf[65536] __attribute__((aligned));
  const std::int64_t end = now_ns() + static_cast<std::int64_t>(duration_s * 1e9);
  while (!stop && now_ns() < end) {
    // Release everything due, then sleep until the next due time or a new packet.
    std::int64_t t = now_ns();
    while (!held.empty() && held.front().due_ns <= t) {
      nfq_set_verdict(qh, held.front().id, NF_ACCEPT, 0, nullptr);
      held.pop_front();
    }
    int timeout_ms = 50;
    if (!held.empty()) timeout_ms = static_cast<int>((held.front().due_ns - t) / 1000000);
    if (timeout_ms < 0) timeout_ms = 0;
    struct pollfd p{fd, POLLIN, 0};
    // poll has ms resolution: wake a little early and spin the rest with short polls.
    const int r = poll(&p, 1, timeout_ms > 1 ? timeout_ms - 1 : 0);
    if (r > 0) {
      const ssize_t n = recv(fd, buf, sizeof buf, MSG_DONTWAIT);
      if (n > 0) nfq_handle_packet(h, buf, static_cast<int>(n));
      else if (n < 0 && errno == ENOBUFS) std::fprintf(stderr, "netdelay: queue overflow (packets dropped)\n");
    } else if (r == 0 && !held.empty() && held.front().due_ns - now_ns() > 200000) {
      usleep(100);
    }
  }
  for (const Held& x : held) nfq_set_verdict(qh, x.id, NF_ACCEPT, 0, nullptr);
  std::fprintf(stderr, "netdelay: %llu packets delayed by %.1f ms\n", static_cast<unsigned long long>(packets), delay_ms);
  nfq_destroy_queue(qh);
  nfq_close(h);
  return 0;
}
