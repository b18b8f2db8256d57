#!/usr/bin/env bash
# `nudge master|slave --fifo --priority --cpu --mlock` over loopback DDS: the options are
# applied to the 1 kHz loop's thread and reported in --summary; a refused one is a warning,
# never a failure of the run; an out-of-range value is a CLI error naming the option.
#   rt_options.sh NUDGE
set -u
NUDGE=$1
TMP=$(mktemp -d)
trap 'kill $SLAVE 2>/dev/null; rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*"; for f in "$TMP"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
DOMAIN=$(( $$ % 200 + 20 ))
PART=rt_options_$$

"$NUDGE" slave --domain $DOMAIN --partition $PART --iface lo --peer 127.0.0.1 --duration 3 --wait-peer 10 --fifo --mlock \
  --summary "$TMP/slave.json" >"$TMP/slave.log" 2>&1 &
SLAVE=$!
sleep 0.3
# CPU 1023 does not exist here: the run goes on without pinning, with a warning.
"$NUDGE" master --domain $DOMAIN --partition $PART --iface lo --peer 127.0.0.1 --device sim --duration 2 --wait-peer 10 --fifo --priority 70 \
  --cpu 1023 --summary "$TMP/master.json" >"$TMP/master.log" 2>&1
rc=$?  # 0: the block was lifted, 1: not (2 s is too short for a trial): both are a clean run
[ $rc -le 1 ] || fail "master exited with $rc"
wait $SLAVE
rc=$?
[ $rc -le 1 ] || fail "slave exited with $rc"

python3 - "$TMP/master.json" "$TMP/slave.json" "$(id -u)" <<'PY' || fail "summary check"
import json, sys
m, s = (json.load(open(p)) for p in sys.argv[1:3])
root = sys.argv[3] == "0"
for name, d, ticks in (("master", m, 2000), ("slave", s, 3000)):
    rt = d["rt"]
    assert d["ticks"] > 0.8 * ticks, (name, d["ticks"])
    if root:
        assert rt["sched_fifo"], (name, rt)          # CAP_SYS_NICE as root
    else:
        assert not rt["sched_fifo"] and "SCHED_FIFO" in rt["messages"], (name, rt)
assert not m["rt"]["affinity"] and "CPU 1023" in m["rt"]["messages"], m["rt"]
assert s["rt"]["memory_locked"] or not root, s["rt"]
print("master rt", m["rt"], "ticks", m["ticks"])
print("slave rt", s["rt"], "ticks", s["ticks"])
PY
grep -q "warning: real-time options not applied: affinity (CPU 1023)" "$TMP/master.log" || fail "no warning for the CPU"

out=$("$NUDGE" slave --priority 0 2>&1) && fail "--priority 0 accepted"
echo "$out" | grep -q -- "--priority" || fail "error does not name --priority: $out"
echo "PASS"
