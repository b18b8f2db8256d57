#!/usr/bin/env bash
# ctest `net_cli_handover` (issue 17, one commander): real `nudge slave` and `nudge master`s
# over loopback (unsecured: the link logic alone).
#   A commands; B runs at the same time and is refused (the slave names A); A exits and
#   releases the link: B becomes the commander. B is killed (-9: no release): D, without
#   --take-over, is refused; C with --take-over takes the slave once B has been silent
#   (D ends before C releases, so it never finds the link free).
#   handover.sh NUDGE
set -u
NUDGE=$1
TMP=$(mktemp -d)
PIDS=()
trap 'for p in "${PIDS[@]}"; do kill -9 $p 2>/dev/null; done; rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*"; for f in "$TMP"/*.log; do echo "--- $f"; tail -n 8 "$f"; done; exit 1; }
C="--domain $(( $$ % 200 + 20 )) --partition handover_$$ --iface lo --peer 127.0.0.1 --wait-peer 10"
M="$C --keep-running --condition T+VV"

"$NUDGE" slave $C --condition T+VV --duration 16 --exit-idle 2 --summary "$TMP/slave.json" >"$TMP/slave.log" 2>&1 &
SLAVE=$!; PIDS+=($SLAVE)
sleep 0.3
"$NUDGE" master $M --duration 3 --summary "$TMP/a.json" >"$TMP/a.log" 2>&1 &
A=$!; PIDS+=($A)
sleep 1   # A is the commander (it was first)
"$NUDGE" master $M --duration 30 --summary "$TMP/b.json" >"$TMP/b.log" 2>&1 &
B=$!; PIDS+=($B)
wait $A || fail "master A failed"
sleep 2   # B has the slave since A's release
kill -9 $B; wait $B 2>/dev/null
sleep 0.2
"$NUDGE" master $M --duration 2.5 --summary "$TMP/d.json" >"$TMP/d.log" 2>&1 &
D=$!; PIDS+=($D)
"$NUDGE" master $M --duration 4 --take-over --summary "$TMP/c.json" >"$TMP/c.log" 2>&1 &
CC=$!; PIDS+=($CC)
wait $CC || fail "master C failed"
wait $D || fail "master D failed"
wait $SLAVE || fail "slave failed"
python3 - "$TMP" <<'PY' || fail "summary check"
import json, os, sys
t = sys.argv[1]
s, a, c, d = (json.load(open(os.path.join(t, n + ".json"))) for n in ("slave", "a", "c", "d"))
sc = s["commands"]
print("slave commands:", {k: sc[k] for k in ("sessions", "releases", "takeovers", "foreign", "accepted")})
print("A states:", a["states"]["accepted"], "C:", c["states"]["accepted"], "D: accepted", d["states"]["accepted"],
      "not_commander", d["states"]["not_commander"])
assert sc["sessions"] == 3, "A, then B after A's release, then C by its take-over"
assert sc["releases"] >= 1 and sc["takeovers"] == 1, sc
assert sc["foreign"] > 100, "B while A commanded, and D, were refused"
assert a["states"]["accepted"] > 500 and c["states"]["accepted"] > 200, "A and C commanded the slave"
assert d["states"]["accepted"] == 0 and d["states"]["not_commander"] > 100, "D (no --take-over) never commanded"
assert "ALARM" in open(os.path.join(t, "d.log")).read(), "D raised the alarm"
assert "ALARM" in open(os.path.join(t, "slave.log")).read(), "the slave raised the alarm"
PY
echo PASS
