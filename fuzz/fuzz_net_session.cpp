// The session and sequence logic of the link (issue 17, one commander): StreamReceiver and
// CommandGate under arbitrary sample streams from four senders (two sessions sharing one DDS
// writer, and one session copied through another writer, as an attacker would), arbitrary
// sequence steps (backwards, huge jumps), arrival gaps and release / take-over requests.
//
// Input: events of 4 bytes: [0] sender (low 2 bits) and handover (bits 2-3: none, release,
// take over), [1] sequence step selector, [2..3] time to this arrival (µs, with now and then a
// long silence). Invariants, from the rules of link.hpp checked against this target's own
// bookkeeping: a sample is accepted only from the bound sender (or binds a free link, or takes
// over with a request after handover_quiet_s of silence); accepted sequence numbers increase
// by at most max_sequence_jump + 2 x the elapsed sender ticks since the last accepted sample
// or since the anchor (link.hpp: the freshest accepted sample of the last second), and never
// by more than that bound from the last sample plus 2 s of ticks; every sample is counted once;
// the gate follows only the bound sender's fresh, continuous stream and never on a release.
#include <algorithm>

#include "fuzz_common.hpp"
#include "nudge/net/link.hpp"

int nudge_fuzz_net_session(const std::uint8_t* data, std::size_t size) {
  using namespace nudge::net;
  LinkParams p;
  p.handover_quiet_s = 0.05;
  p.resume_samples = 5;
  StreamReceiver rx(p);
  CommandGate gate(p);
  struct Sender {
    std::uint64_t session, source, seq;
  } senders[4] = {{1, 10, 0}, {2, 10, 0}, {1, 20, 0}, {3, 30, 0}};
  bool bound = false;
  std::uint64_t b_session = 0, b_source = 0, b_seq = 0, samples = 0, anchor_seq = 0;
  std::int64_t b_arrival = 0, anchor_ns = 0, now = 1'000'000'000;
  const auto ticks = [](std::int64_t ns) { return ns > 0 ? static_cast<std::uint64_t>(ns / 1'000'000) : std::uint64_t{0}; };
  Arrival latest;
  bool have = false;
  const std::int64_t quiet = static_cast<std::int64_t>(p.handover_quiet_s * 1e9);
  for (std::size_t off = 0; off + 4 <= size && off < 4 * 20000; off += 4) {
    const std::uint8_t* e = data + off;
    Sender& s = senders[e[0] & 3];
    const Handover h = static_cast<Handover>(std::min<int>((e[0] >> 2) & 3, 2));
    const std::uint8_t step = e[1];
    std::int64_t d = step < 200 ? step % 4 : (step < 240 ? -static_cast<int>(step % 3) : (step < 250 ? 150 : 1000000000));
    s.seq = static_cast<std::uint64_t>(std::max<std::int64_t>(1, static_cast<std::int64_t>(s.seq) + d));
    now += (e[2] | (e[3] << 8)) * 100 / 64;  // 0..~100 µs
    if ((e[3] & 0xf0) == 0xf0) now += 60'000'000;  // now and then a silence longer than the quiet time
    const SampleMeta m{s.session, s.seq, s.source, h};
    Arrival a;
    const SampleVerdict v = rx.on_sample(m, now, a);
    ++samples;
    const bool same = bound && m.session == b_session && m.source == b_source;
    const auto within = [&](std::uint64_t ref, std::int64_t ref_ns) {
      return m.sequence - ref <= p.max_sequence_jump || m.sequence - ref - p.max_sequence_jump <= 2 * ticks(now - ref_ns);
    };
    const bool possible = m.sequence > b_seq && (within(b_seq, b_arrival) || within(anchor_seq, anchor_ns));
    const std::uint64_t loosest = p.max_sequence_jump + 2 * ticks(now - b_arrival) + 2 * 1000 + 2;
    switch (v) {
      case SampleVerdict::kNewSession:
        NUDGE_FUZZ_CHECK(!bound && h != Handover::kRelease, "bound a link that was not free");
        break;
      case SampleVerdict::kTakenOver:
        NUDGE_FUZZ_CHECK(bound && !same && h == Handover::kTakeOver && now - b_arrival >= quiet,
                         "took over without a request or from a live sender");
        break;
      case SampleVerdict::kAccepted:
      case SampleVerdict::kReleased:
        NUDGE_FUZZ_CHECK(same, "accepted a sample of another sender");
        NUDGE_FUZZ_CHECK(possible && m.sequence - b_seq <= loosest, "accepted an impossible sequence step");
        NUDGE_FUZZ_CHECK((v == SampleVerdict::kReleased) == (h == Handover::kRelease), "release not honoured");
        break;
      case SampleVerdict::kForeign:
        NUDGE_FUZZ_CHECK(bound && !same, "refused the bound sender as foreign");
        NUDGE_FUZZ_CHECK(!(h == Handover::kTakeOver && now - b_arrival >= quiet), "refused a due take-over");
        break;
      case SampleVerdict::kJump:
        NUDGE_FUZZ_CHECK(same && m.sequence > b_seq && !possible, "refused a possible step");
        break;
      case SampleVerdict::kDuplicate: NUDGE_FUZZ_CHECK(same && m.sequence == b_seq, "not a duplicate"); break;
      case SampleVerdict::kReordered: NUDGE_FUZZ_CHECK(same && m.sequence < b_seq, "not reordered"); break;
      case SampleVerdict::kIgnored: NUDGE_FUZZ_CHECK(!bound && h == Handover::kRelease, "ignored a sample"); break;
    }
    if (accepted(v)) {
      NUDGE_FUZZ_CHECK(a.session == m.session && a.sequence == m.sequence && a.arrival_ns == now, "arrival not filled");
      bound = v != SampleVerdict::kReleased;
      const bool rebind = v == SampleVerdict::kNewSession || v == SampleVerdict::kTakenOver;
      if (rebind || now - anchor_ns > 1'000'000'000 || m.sequence - anchor_seq > ticks(now - anchor_ns)) {
        anchor_seq = m.sequence;
        anchor_ns = now;
      }
      b_session = m.session;
      b_source = m.source;
      b_seq = m.sequence;
      b_arrival = now;
      latest = a;
      have = true;
    }
    NUDGE_FUZZ_CHECK(rx.bound() == bound, "bound state differs");
    const bool follow = gate.update(have, latest, now);
    if (follow) {
      NUDGE_FUZZ_CHECK(!latest.released, "followed a released command");
      NUDGE_FUZZ_CHECK(now - latest.arrival_ns <= static_cast<std::int64_t>(p.stale_after_s * 1e9 + 0.5),
                       "followed a stale command");
      NUDGE_FUZZ_CHECK(bound && latest.session == b_session, "followed another sender than the bound one");
    }
  }
  const StreamStats& st = rx.stats();
  NUDGE_FUZZ_CHECK(st.accepted + st.duplicates + st.reordered + st.foreign + st.jumps + st.ignored == samples,
                   "a sample counted twice or not at all");
  return 0;
}

NUDGE_FUZZ_ENTRY(net_session)
