// The slave side of the DDS link: a stream of received command samples (any session,
// sequence number, arrival time and field contents, including NaN, Inf and huge values)
// goes through StreamReceiver (duplicates, reordering, foreign sessions), CommandGate
// (freshness, N consecutive samples to resume) and SlaveNode::step (Controller + kinematic
// Viper). The Cyclone deserializer itself is not reached: the C<->C++ conversion of
// src/net/dds_endpoints.cpp is internal to that file, so the target starts at the
// CommandMsg the conversion produces (every field arbitrary).
//
// Input: byte 0 picks the condition; then events of 19 bytes:
//   [0] flags: bit0 deliver a sample, bit1 clutch, bit2 close gripper
//   [1] session selector (4 sessions)   [2] int8 sequence step   [3..4] time to next tick (µs)
//   [5..16] the 12 master values x, ẋ (byte -> value, incl. NaN/Inf/1e300)
//   [17] energy field value   [18] stamp/lambda field value
// Invariants: accepted sequence numbers increase within a session; the slave follows only
// fresh commands; the published command is finite, within the velocity limits and exactly
// zero from the stop_time_s-th tick after the slave stopped following; the joints stay
// inside their limits.
#include <limits>

#include "fuzz_common.hpp"
#include "nudge/model/robots.hpp"
#include "nudge/net/link.hpp"
#include "nudge/net/nodes.hpp"
#include "nudge/sim/kinematic_slave.hpp"


namespace {

double value_of(std::uint8_t b) {
  switch (b) {
    case 0xff: return std::numeric_limits<double>::quiet_NaN();
    case 0xfe: return std::numeric_limits<double>::infinity();
    case 0xfd: return -std::numeric_limits<double>::infinity();
    case 0xfc: return 1e300;
    case 0xfb: return -1e300;
    case 0xfa: return std::numeric_limits<double>::denorm_min();
    default: return (static_cast<int>(b) - 125) * 0.004;  // ±0.5 (m, rad, m/s)
  }
}

}  // namespace

int nudge_fuzz_net_link(const std::uint8_t* data, std::size_t size) {
  using namespace nudge;
  if (size < 1) return 0;
  static const sim::Scene scene = sim::default_scene();
  const control::Condition cond = control::kPaperConditions[data[0] % 4];
  const control::ControlSettings settings = control::default_control_settings();
  control::Controller ctrl = control::make_controller(sim::scene_robot(scene), settings, cond);
  sim::KinematicSlave slave(scene);
  slave.reset(scene.q_home, sim::object_rest_pose(scene));
  net::SlaveNodeConfig cfg;
  net::SlaveNode node(ctrl, slave, cfg, 42);
  net::StreamReceiver rx(cfg.link);
  const model::Model& robot = ctrl.model();
  // Ticks the emergency stop needs to bring the command to rest (control.stop_time_s).
  const int stop_ticks = static_cast<int>(std::ceil(ctrl.config().stop_time_s / ctrl.config().dt_s - 1e-9));
  const std::int64_t stale_ns = static_cast<std::int64_t>(cfg.link.stale_after_s * 1e9);

  const std::uint64_t sessions[4] = {1, 2, 0xdeadbeefULL, 0};
  std::uint64_t seq[4] = {0, 0, 0, 0};
  std::uint64_t last_accepted_seq = 0, last_session = ~0ULL;
  bool have = false;
  net::Received<net::CommandMsg> latest;
  net::StateMsg st;
  std::int64_t now = 1'000'000'000;
  int waiting_ticks = 0;
  constexpr std::size_t kEvent = 19;
  for (std::size_t off = 1; off + kEvent <= size && off < 1 + kEvent * 3000; off += kEvent) {
    const std::uint8_t* e = data + off;
    if (e[0] & 1) {
      const int si = e[1] % 4;
      seq[si] += static_cast<std::int8_t>(e[2]);
      net::CommandMsg m;
      m.session = sessions[si];
      m.sequence = seq[si];
      m.stamp_ns = static_cast<std::int64_t>(e[18]) * 1000;
      for (int j = 0; j < 6; ++j) m.master.x[j] = value_of(e[5 + j]);
      for (int j = 0; j < 6; ++j) m.master.xd[j] = value_of(e[11 + j]);
      m.master.clutch = (e[0] & 2) != 0;
      m.close_gripper = (e[0] & 4) != 0;
      m.energy_in_J.setConstant(value_of(e[17]));
      m.lambda.setConstant(value_of(e[18]));
      m.lambda_dof = e[18];
      net::Arrival a;
      const net::SampleVerdict v = rx.on_sample(m.session, m.sequence, now, a);
      if (net::accepted(v)) {
        if (v == net::SampleVerdict::kAccepted)
          NUDGE_FUZZ_CHECK(m.session == last_session && m.sequence > last_accepted_seq,
                           "accepted a sample that is not newer in its session");
        last_session = m.session;
        last_accepted_seq = m.sequence;
        latest.msg = m;
        latest.arrival = a;
        have = true;
      }
    }
    node.step(now, have, latest, st);
    const bool following = node.following();
    if (following) NUDGE_FUZZ_CHECK(have && now - latest.arrival.arrival_ns <= stale_ns, "followed a stale command");
    waiting_ticks = following ? 0 : waiting_ticks + 1;
    NUDGE_FUZZ_CHECK(st.qd_command.allFinite() && st.q.allFinite(), "slave state not finite");
    NUDGE_FUZZ_CHECK(st.cues.allFinite() && st.cue_wrench.allFinite() && st.energy_in_J.allFinite(),
                     "published cues/energy not finite");
    for (int j = 0; j < kViperDof; ++j)
      NUDGE_FUZZ_CHECK(std::abs(st.qd_command[j]) <= robot.qd_max[j] * (1 + 1e-9), "velocity limit");
    NUDGE_FUZZ_CHECK(model::within_limits(robot, st.q), "joint limit");
    if (waiting_ticks >= stop_ticks)
      NUDGE_FUZZ_CHECK(st.qd_command.isZero(0.0), "command not zero stop_time_s after the slave stopped following");
    now += 1 + (e[3] | (e[4] << 8)) * 1000 / 64;  // 0..~1 ms steps, a few longer pauses
    if ((e[4] & 0xc0) == 0xc0) now += 20'000'000;  // occasional 20 ms pause
  }
  return 0;
}

NUDGE_FUZZ_ENTRY(net_link)
