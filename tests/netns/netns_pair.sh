#!/usr/bin/env bash
# Master and slave in two network namespaces joined by a veth pair, with injected delay
# (iptables NFQUEUE + tools/netdelay) and loss (iptables statistic DROP on the receiver's
# INPUT chain). Creates and always tears down its own uniquely named namespaces; only
# addresses inside them (10.200.x.y/30) are used; no real interface is touched.
#
#   netns_pair.sh NUDGE NETDELAY trial   [delay_ms] [loss]   trial succeeds (default 20 ms, 5 %)
#   netns_pair.sh NUDGE NETDELAY cut                          slave stops when the link is cut
#   netns_pair.sh NUDGE NETDELAY latency [delay_ms]           round-trip latency, plain and secured
#   netns_pair.sh NUDGE NETDELAY outsiders                    secured pair; outsiders get and move nothing
#   netns_pair.sh NUDGE NETDELAY attacks                      unsecured pair; the rogue attacks of issue 17 fail
#
# The pair runs with DDS Security (keys made by `nudge keys` for the run) unless
# NUDGE_NETNS_SECURITY=0; `attacks` runs it --insecure on purpose (the link logic alone must
# hold). outsiders/attacks need tools/ddspeer (NUDGE_DDSPEER, set by ctest).
# Exit 0 pass, 1 fail, 77 skipped (not root, no `ip netns`, no iptables/NFQUEUE).
set -u
NUDGE=$1 NETDELAY=$2 MODE=$3
DELAY_MS=${4:-20} LOSS=${5:-0.05}
[ "$MODE" = latency ] && { DELAY_MS=${4:-0}; LOSS=0; }
[ "$MODE" = cut ] && { DELAY_MS=0; LOSS=0; }
case "$MODE" in outsiders|attacks) DELAY_MS=${4:-0}; LOSS=${5:-0} ;; esac
DDSPEER=${NUDGE_DDSPEER:-}

skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" = 0 ] || skip "needs root"
command -v ip >/dev/null && ip netns list >/dev/null 2>&1 || skip "ip netns unavailable"
command -v iptables >/dev/null || skip "iptables unavailable"
[ -x "$NUDGE" ] || { echo "no nudge binary at $NUDGE"; exit 1; }

ID=$$
NSM=nudge_m_$ID NSS=nudge_s_$ID
VM=nvm$ID VS=nvs$ID
X=$((ID % 250 + 1))
AM=10.200.$X.1 AS=10.200.$X.2
TMP=$(mktemp -d)
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null; done
  sleep 0.2
  for p in "${PIDS[@]}"; do kill -9 "$p" 2>/dev/null; done
  ip netns del "$NSM" 2>/dev/null   # deletes the veth pair with it
  ip netns del "$NSS" 2>/dev/null
  rm -rf "$TMP"
}
trap cleanup EXIT INT TERM

ip netns add "$NSM" || skip "cannot create a network namespace"
ip netns add "$NSS" || skip "cannot create a network namespace"
ip link add "$VM" netns "$NSM" type veth peer name "$VS" netns "$NSS" || skip "cannot create a veth pair"
ip -n "$NSM" addr add $AM/30 dev "$VM"
ip -n "$NSS" addr add $AS/30 dev "$VS"
for n in "$NSM" "$NSS"; do ip -n "$n" link set lo up; done
ip -n "$NSM" link set "$VM" up
ip -n "$NSS" link set "$VS" up
ip -n "$NSM" route get $AS >/dev/null || { echo "FAIL: no route over the veth pair"; exit 1; }

# Loss first (dropped packets are never queued), then the delay queue, on each receiver.
for pair in "$NSM:$VM" "$NSS:$VS"; do
  n=${pair%%:*} dev=${pair##*:}
  if [ "$LOSS" != 0 ]; then
    ip netns exec "$n" iptables -A INPUT -i "$dev" -p udp -m statistic --mode random --probability "$LOSS" -j DROP \
      || skip "iptables statistic match unavailable"
  fi
  if [ "$DELAY_MS" != 0 ]; then
    [ -x "$NETDELAY" ] || skip "netdelay not built (libnetfilter-queue-dev)"
    ip netns exec "$n" iptables -A INPUT -i "$dev" -p udp -j NFQUEUE --queue-num 1 --queue-bypass \
      || skip "iptables NFQUEUE unavailable"
    ip netns exec "$n" "$NETDELAY" --queue 1 --delay-ms "$DELAY_MS" --duration 58 2>"$TMP/netdelay_$n.log" &
    PIDS+=($!)
  fi
done
sleep 0.3

# DDS Security for the pair (and keys for the outsiders: another lab's CA, an observer,
# a master of another cell).
"$NUDGE" keys "$TMP/keys" --master master --slave slave --observer watch --days 1 >/dev/null \
  || { echo "FAIL: nudge keys"; exit 1; }
"$NUDGE" keys "$TMP/keys" --master cell4 --partition cell4 --days 1 >/dev/null || { echo "FAIL: nudge keys (cell4)"; exit 1; }
"$NUDGE" keys "$TMP/other_lab" --master master --days 1 >/dev/null || { echo "FAIL: nudge keys (other lab)"; exit 1; }
SEC_M="--security $TMP/keys/master" SEC_S="--security $TMP/keys/slave"
if [ "${NUDGE_NETNS_SECURITY:-1}" = 0 ] || [ "$MODE" = attacks ]; then SEC_M=--insecure SEC_S=--insecure; fi
echo "link: $([ "$SEC_M" = --insecure ] && echo "NO DDS Security (--insecure)" || echo "DDS Security")"

# Extra options for both nodes, e.g. NUDGE_NETNS_NODE_FLAGS="--fifo --mlock".
NODE_FLAGS="${NUDGE_NETNS_NODE_FLAGS:-}"
STALE=${NUDGE_STALE_MS:-5}  # the default: 5 ms + 1 tick + 3 ms stop ramp <= 10 ms (docs/distributed.md)
start_slave() {  # $1: partition suffix (one per attempt)
  COMMON="--domain 7 --partition netns_$ID$1 --wait-peer 15"
  ip netns exec "$NSS" "$NUDGE" slave $COMMON $NODE_FLAGS $SEC_S --stale-ms $STALE --iface $AS --peer $AM --exit-idle 1.5 \
    --duration 55 --summary "$TMP/slave.json" >"$TMP/slave.log" 2>&1 &
  SLAVE=$!
  PIDS+=($SLAVE)
}

json() { python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(eval("d"+sys.argv[2]))' "$1" "$2"; }

case "$MODE" in
  trial|latency)
    start_slave ""
    DUR=45; [ "$MODE" = latency ] && DUR=8
    KEEP=""; [ "$MODE" = latency ] && KEEP=--keep-running
    ip netns exec "$NSM" "$NUDGE" master $COMMON $NODE_FLAGS $SEC_M --iface $AM --peer $AS --duration $DUR $KEEP \
      --summary "$TMP/master.json" >"$TMP/master.log" 2>&1
    rc=$?
    wait $SLAVE
    if [ "$MODE" = latency ] && [ "$SEC_M" != --insecure ] && [ -f "$TMP/master.json" ]; then
      # The same measurement without DDS Security, in the same run, for the cost.
      mv "$TMP/master.json" "$TMP/master_secured.json"
      SEC_M_SAVED=$SEC_M SEC_S_SAVED=$SEC_S
      SEC_M=--insecure SEC_S=--insecure
      start_slave "_plain"
      ip netns exec "$NSM" "$NUDGE" master $COMMON $NODE_FLAGS $SEC_M --iface $AM --peer $AS --duration $DUR $KEEP \
        --summary "$TMP/master.json" >"$TMP/master_plain.log" 2>&1
      wait $SLAVE
      SEC_M=$SEC_M_SAVED SEC_S=$SEC_S_SAVED
      python3 - "$TMP/master_secured.json" "$TMP/master.json" "$DUR" <<'PY'
import json, sys
s, p = (json.load(open(f)) for f in sys.argv[1:3])
dur = float(sys.argv[3])
for name, d in (("secured", s), ("plain", p)):
    t, e = d["rtt_transport_us"], d["rtt_end_to_end_us"]
    print("%-8s round trip (transport) us: median %6.0f p99 %6.0f max %7.0f (n %d); end to end median %6.0f p99 %6.0f;"
          " master %.0f ticks/s, CPU %.2f s" % (name, t["median"], t["p99"], t["max"], t["n"], e["median"], e["p99"],
                                               d["ticks"] / dur, d["cpu_s"]))
print("security cost (transport): median %+.0f us, p99 %+.0f us" % (s["rtt_transport_us"]["median"] - p["rtt_transport_us"]["median"],
      s["rtt_transport_us"]["p99"] - p["rtt_transport_us"]["p99"]))
PY
      mv "$TMP/master_secured.json" "$TMP/master.json"
    fi
    [ -f "$TMP/master.json" ] || { echo "FAIL: master did not finish"; cat "$TMP/master.log" "$TMP/slave.log"; exit 1; }
    echo "delay ${DELAY_MS} ms one way, loss $LOSS"
    echo "round trip (transport) us: median $(json "$TMP/master.json" "['rtt_transport_us']['median']") p99 $(json "$TMP/master.json" "['rtt_transport_us']['p99']")"
    echo "round trip (end to end) us: median $(json "$TMP/master.json" "['rtt_end_to_end_us']['median']") p99 $(json "$TMP/master.json" "['rtt_end_to_end_us']['p99']")"
    echo "master: $(python3 -c "import json; d=json.load(open('$TMP/master.json')); print({k: d[k] for k in ('success','time_to_lift_s','states','passivity')})")"
    [ -f "$TMP/slave.json" ] && python3 - "$TMP/slave.json" <<'PY'
import json, sys
ev = json.load(open(sys.argv[1]))["stop_events"]
gaps = sorted(e["resume_ms"] for e in ev if e["resume_ms"] >= 0)
if gaps: print("slave stops: %d, gap (last command -> following again) ms: min %.1f median %.1f max %.1f" % (len(ev), gaps[0], gaps[len(gaps) // 2], gaps[-1]))
PY
    [ -f "$TMP/slave.json" ] && echo "slave: $(python3 -c "import json; d=json.load(open('$TMP/slave.json')); print({k: d[k] for k in ('following_ticks','stops','resumes','short_gap_resumes','commands')})")"
    if [ "$MODE" = trial ]; then
      [ $rc = 0 ] && [ "$(json "$TMP/master.json" "['success']")" = True ] || { echo "FAIL: trial did not succeed"; tail -5 "$TMP/master.log"; exit 1; }
    else
      [ "$(json "$TMP/master.json" "['rtt_transport_us']['n']")" -gt 1000 ] || { echo "FAIL: too few round trips"; exit 1; }
    fi
    echo PASS ;;
  cut)
    # A user-space process on a shared, non-real-time host can be descheduled for several ms;
    # then the OS, not the stop logic, sets the stop time. The slave reports the longest gap
    # between its own ticks from the last command to the zero command: an attempt with a gap
    # over 2 ms is a scheduling stall, reported and repeated (up to 3 attempts; so is a cut that
    # finds the arm at rest between two of the operator's submovements). Any attempt
    # whose loop ran on time must have the joint command zero within 10 ms.
    for attempt in 1 2 3 4; do
      rm -f "$TMP/slave.json" "$TMP/master.json"
      start_slave "_$attempt"
      ip netns exec "$NSM" "$NUDGE" master $COMMON $NODE_FLAGS $SEC_M --iface $AM --peer $AS --duration 20 --keep-running \
        --summary "$TMP/master.json" >"$TMP/master.log" 2>&1 &
      MASTER=$!
      PIDS+=($MASTER)
      # Discovery, then the cut while the simulated operator moves the robot (its first
      # submovement runs from about 0.7 s to 3 s of the trial; by about 9 s the arm is at rest).
      CUT_S=(0 ${NUDGE_CUT_AFTER_S:-2.0} 2.5 1.5 3.0)
      sleep ${CUT_S[$attempt]}
      ip netns exec "$NSS" iptables -I INPUT 1 -i "$VS" -j DROP   # cut: nothing reaches the slave
      sleep 2.5
      kill -TERM $MASTER 2>/dev/null
      wait $MASTER 2>/dev/null
      wait $SLAVE
      ip netns exec "$NSS" iptables -D INPUT -i "$VS" -j DROP     # heal the link for the next attempt
      [ -f "$TMP/slave.json" ] || { echo "FAIL: slave did not finish"; cat "$TMP/slave.log"; exit 1; }
      python3 - "$TMP/slave.json" "$attempt" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
ev = d["stop_events"]
print("attempt %s: %d stop events before the cut (scheduling stalls, see docs/distributed.md), following ticks: %d"
      % (sys.argv[2], len(ev) - 1, d["following_ticks"]))
print("the cut:", ev[-1] if ev else None)
if d["following_ticks"] < 500:  # a late handshake on a loaded host: the cut came too early to test the stop
    print("LATE: the slave followed the master for less than 0.5 s before the cut; repeating")
    sys.exit(3)
if not ev: sys.exit("FAIL: no stop after the cut")
e = ev[-1]
if e["qd_max_rad_s"] < 0.05:  # the simulated operator paused between submovements at the cut
    print("NOT MOVING: the arm was (almost) at rest when the link was cut; repeating with another cut time")
    sys.exit(3)
if e["zero_command_ms"] < 0: sys.exit("FAIL: commanded velocity never reached zero")
# The guard's command is what the drives get; the kinematic slave's simulated drives then
# brake at scene.brake_decel_scale x the model's qdd_max (see docs/distributed.md), reported
# as zero_ms.
if e["zero_command_ms"] > 10.0:
    if e["max_tick_gap_ms"] > 2.0:
        print("STALL: joint command zero %.1f ms after the last command, but the slave's loop was descheduled "
              "for %.1f ms in that window; repeating" % (e["zero_command_ms"], e["max_tick_gap_ms"]))
        sys.exit(3)
    sys.exit("FAIL: joint command zero %.1f ms after the last command (> 10 ms), the loop on time (longest tick gap "
             "%.2f ms)" % (e["zero_command_ms"], e["max_tick_gap_ms"]))
print("PASS: stopped following %.1f ms after the last command, joint command zero at %.1f ms, "
      "simulated joints at rest at %.1f ms (longest tick gap %.2f ms)"
      % (e["detect_ms"], e["zero_command_ms"], e["zero_ms"], e["max_tick_gap_ms"]))
PY
      rc=$?
      [ $rc = 0 ] && exit 0
      [ $rc = 3 ] || exit 1
    done
    echo "FAIL: in all 4 attempts the slave's loop was descheduled during the stop, the arm was at rest or the pair matched late"
    exit 1 ;;
  outsiders|attacks)
    [ -x "$DDSPEER" ] || { echo "FAIL: no ddspeer (NUDGE_DDSPEER)"; exit 1; }
    start_slave ""
    # An adversary on the network knows both addresses.
    PEER="--domain 7 --partition netns_$ID --iface $AM --peer $AS --peer $AM"
    if [ "$MODE" = outsiders ]; then DUR=9; KEEP=--keep-running; else DUR=45; KEEP=""; fi
    ip netns exec "$NSM" "$NUDGE" master $COMMON $NODE_FLAGS $SEC_M --iface $AM --peer $AS --duration $DUR $KEEP \
      --summary "$TMP/master.json" >"$TMP/master.log" 2>&1 &
    MASTER=$!
    PIDS+=($MASTER)
    # Not a condition wait: the attacks start once the pair is matched (secured: about 1 s) and
    # the operator's first submovement is under way (from about 0.7 s after matching).
    sleep 2.5
    R=()
    rogue() {  # name, namespace-side command...
      local name=$1; shift
      ip netns exec "$NSM" "$@" >"$TMP/$name.out" 2>"$TMP/$name.err" &
      R+=($!); PIDS+=($!)
    }
    if [ "$MODE" = outsiders ]; then
      rogue unauth_cmd "$DDSPEER" command $PEER --insecure --duration 4 --json "$TMP/unauth_cmd.json"
      rogue unauth_listen "$DDSPEER" listen $PEER --insecure --duration 4 --json "$TMP/unauth_listen.json"
      rogue foreign_ca "$NUDGE" master $PEER --security "$TMP/other_lab/master" --keep-running --duration 4 --wait-peer 4 \
        --summary "$TMP/foreign_ca.json"
      rogue observer "$DDSPEER" command $PEER --security "$TMP/keys/watch" --duration 4 --json "$TMP/observer.json"
      rogue other_cell "$DDSPEER" command $PEER --security "$TMP/keys/cell4" --duration 4 --json "$TMP/other_cell.json"
    else
      rogue copy_session "$DDSPEER" copy-session $PEER --insecure --jump 1000000000 --duration 4 --json "$TMP/copy_session.json"
      rogue forge_state "$DDSPEER" forge-state $PEER --insecure --copy-slave --duration 4 --json "$TMP/forge_state.json"
      rogue second_master "$NUDGE" master $PEER --insecure --keep-running --duration 3 --wait-peer 3 --summary "$TMP/second_master.json"
    fi
    for p in "${R[@]}"; do wait $p; done
    wait $MASTER
    wait $SLAVE
    [ -f "$TMP/master.json" ] && [ -f "$TMP/slave.json" ] || { echo "FAIL: master or slave did not finish"; tail -n 5 "$TMP"/*.log; exit 1; }
    python3 - "$MODE" "$TMP" <<'PY'
import json, os, re, sys
mode, tmp = sys.argv[1], sys.argv[2]
load = lambda n: json.load(open(os.path.join(tmp, n)))
text = lambda n: open(os.path.join(tmp, n)).read() if os.path.exists(os.path.join(tmp, n)) else ""
m, s = load("master.json"), load("slave.json")
fails = []
def check(ok, what):
    print(("ok:   " if ok else "FAIL: ") + what)
    if not ok: fails.append(what)
sc, ms = s["commands"], m["states"]
print("master:", {k: m[k] for k in ("success", "time_to_lift_s", "max_force_N", "max_cue_force_N", "security", "alarms")}, "states", ms)
print("slave:", {k: s[k] for k in ("following_ticks", "stops", "short_gap_resumes", "security", "alarms")}, "commands", sc)
check(sc["sessions"] == 1, "the slave followed one master session only (sessions %d)" % sc["sessions"])
# A bound a loaded 2-core machine keeps: 2923 following ticks of the 9 s run were seen with a
# CPU hog and two compilers beside it (about 8850 unloaded). 1 s of following still shows the
# pair working while the outsiders ran.
check(s["following_ticks"] > 1000, "the legitimate pair kept working (%d following ticks)" % s["following_ticks"])
if mode == "outsiders":
    check(s["security"] and m["security"], "the pair ran with DDS Security")
    check(sc["foreign"] == 0 and sc["jumps"] == 0, "0 commands of the outsiders reached the slave (foreign %d, jumps %d)" % (sc["foreign"], sc["jumps"]))
    check(ms["foreign"] == 0, "no state of an outsider reached the master")
    for n in ("unauth_cmd", "unauth_listen"):
        r = load(n + ".json")
        check(m["session"] not in r["sessions_seen"] and r["states_received"] == 0 and r["joint_states_received"] == 0,
              "unauthenticated %s read nothing of the pair (%s)" % (n, {k: r[k] for k in ("commands_received", "states_received", "published")}))
    check(os.path.exists(os.path.join(tmp, "foreign_ca.json")) is False or load("foreign_ca.json")["states"]["accepted"] == 0,
          "the master with another lab's certificate found no slave")
    check("no slave discovered" in text("foreign_ca.err"), "... and said so: " + text("foreign_ca.err").strip().splitlines()[-1][:120])
    w = load("observer.json")
    check("command writer" in w["errors"] and w["published"] == 0 and w["commands_received"] == 0,
          "the observer may not publish (nor read) commands: %s" % w["errors"][:100])
    c = load("other_cell.json")
    check("command writer" in c["errors"] and c["published"] == 0 and c["commands_received"] + c["states_received"] == 0,
          "the master of another cell got and published nothing: %s" % c["errors"][:100])
else:
    check(m["success"], "the trial succeeded despite the attacks (%.2f s)" % m["time_to_lift_s"])
    cs, fs, sm = load("copy_session.json"), load("forge_state.json"), load("second_master.json")
    check(cs["published"] > 100, "the session-copy attacker sent %d commands numbered 10^9 ahead" % cs["published"])
    check(fs["published"] > 100, "the state forger sent %d states with 30 N cues" % fs["published"])
    check(sc["foreign"] > 100, "the slave refused and counted the foreign commands (%d)" % sc["foreign"])
    check(ms["foreign"] > 100, "the master refused and counted the forged states (%d)" % ms["foreign"])
    check(m["max_cue_force_N"] < 10.0, "the cues on the operator's hand stayed small (max %.1f N; forged: 30 N)" % m["max_cue_force_N"])
    # (The forger's states may name the second master, which then takes them: unsecured, anyone can.)
    check(sm["states"]["not_commander"] > 100,
          "the second master is refused: the slave names another commander (%d states refused)" % sm["states"]["not_commander"])
    check("ALARM" in text("slave.log"), "the slave raised the alarm: " + next((l for l in text("slave.log").splitlines() if "ALARM" in l), "")[:140])
    check("ALARM" in text("master.log"), "the master raised the alarm: " + next((l for l in text("master.log").splitlines() if "ALARM" in l), "")[:140])
    check("ALARM" in text("second_master.err"), "the second master raised the alarm: " + next((l for l in text("second_master.err").splitlines() if "ALARM" in l), "")[:140])
sys.exit(1 if fails else 0)
PY
    rc=$?
    [ $rc = 0 ] && echo PASS || { tail -n 5 "$TMP/slave.log" "$TMP/master.log"; exit 1; } ;;
esac
