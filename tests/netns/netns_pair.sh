#!/usr/bin/env bash
# Master and slave in two network namespaces joined by a veth pair, with injected delay
# (iptables NFQUEUE + tools/netdelay) and loss (iptables statistic DROP on the receiver's
# INPUT chain). Creates and always tears down its own uniquely named namespaces; only
# addresses inside them (10.200.x.y/30) are used; no real interface is touched.
#
#   netns_pair.sh NUDGE NETDELAY trial   [delay_ms] [loss]   trial succeeds (default 20 ms, 5 %)
#   netns_pair.sh NUDGE NETDELAY cut                          slave stops when the link is cut
#   netns_pair.sh NUDGE NETDELAY latency [delay_ms]           round-trip latency between namespaces
#
# Exit 0 pass, 1 fail, 77 skipped (not root, no `ip netns`, no iptables/NFQUEUE).
set -u
NUDGE=$1 NETDELAY=$2 MODE=$3
DELAY_MS=${4:-20} LOSS=${5:-0.05}
[ "$MODE" = latency ] && { DELAY_MS=${4:-0}; LOSS=0; }
[ "$MODE" = cut ] && { DELAY_MS=0; LOSS=0; }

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

# Extra options for both nodes, e.g. NUDGE_NETNS_NODE_FLAGS="--fifo --mlock".
NODE_FLAGS=${NUDGE_NETNS_NODE_FLAGS:-}
STALE=${NUDGE_STALE_MS:-5}  # the default: 5 ms + 1 tick + 3 ms stop ramp <= 10 ms (docs/distributed.md)
start_slave() {  # $1: partition suffix (one per attempt)
  COMMON="--domain 7 --partition netns_$ID$1 --wait-peer 15"
  ip netns exec "$NSS" "$NUDGE" slave $COMMON $NODE_FLAGS --stale-ms $STALE --iface $AS --peer $AM --exit-idle 1.5 --duration 55 \
    --summary "$TMP/slave.json" >"$TMP/slave.log" 2>&1 &
  SLAVE=$!
  PIDS+=($SLAVE)
}

json() { python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(eval("d"+sys.argv[2]))' "$1" "$2"; }

case "$MODE" in
  trial|latency)
    start_slave ""
    DUR=45; [ "$MODE" = latency ] && DUR=8
    KEEP=""; [ "$MODE" = latency ] && KEEP=--keep-running
    ip netns exec "$NSM" "$NUDGE" master $COMMON $NODE_FLAGS --iface $AM --peer $AS --duration $DUR $KEEP \
      --summary "$TMP/master.json" >"$TMP/master.log" 2>&1
    rc=$?
    wait $SLAVE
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
    for attempt in 1 2 3; do
      rm -f "$TMP/slave.json" "$TMP/master.json"
      start_slave "_$attempt"
      ip netns exec "$NSM" "$NUDGE" master $COMMON $NODE_FLAGS --iface $AM --peer $AS --duration 20 --keep-running \
        --summary "$TMP/master.json" >"$TMP/master.log" 2>&1 &
      MASTER=$!
      PIDS+=($MASTER)
      # Discovery, then the cut while the simulated operator moves the robot (its first
      # submovement runs from about 0.7 s to 3 s of the trial; by about 9 s the arm is at rest).
      CUT_S=(0 ${NUDGE_CUT_AFTER_S:-2.0} 2.5 1.5)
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
if d["following_ticks"] < 500: sys.exit("FAIL: the slave followed the master for less than 0.5 s before the cut")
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
    echo "FAIL: in all 3 attempts the slave's loop was descheduled during the stop or the arm was at rest"
    exit 1 ;;
esac
