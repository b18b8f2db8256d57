#!/usr/bin/env bash
# `nudge slave` and `nudge master` with a URDF arm (the UR5) over loopback DDS: both sides
# build the arm the options name, run their 1 kHz loops and report it in --summary. Then a
# slave of the UR5 and a master of the built-in Viper: the link refuses the pair, the master
# exits with code 2 naming both arms, the slave reports the refused commands.
#   robot_pair.sh NUDGE UR5_URDF
set -u
NUDGE=$1
UR5=$2
TMP=$(mktemp -d)
SLAVE=
trap '[ -n "$SLAVE" ] && kill $SLAVE 2>/dev/null; rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*"; for f in "$TMP"/*.log; do echo "--- $f"; cat "$f"; done; exit 1; }
DOMAIN=$(( $$ % 200 + 20 ))
PART=robot_pair_$$
ARM=(--robot "$UR5" --base base_link --tip tool0)
NET=(--domain $DOMAIN --partition $PART --iface lo --peer 127.0.0.1 --wait-peer 20)

"$NUDGE" slave "${NET[@]}" "${ARM[@]}" --duration 4 --summary "$TMP/slave.json" >"$TMP/slave.log" 2>&1 &
SLAVE=$!
"$NUDGE" master "${NET[@]}" "${ARM[@]}" --device sim --duration 2 --summary "$TMP/master.json" >"$TMP/master.log" 2>&1
rc=$?  # 0: the block was lifted, 1: not (2 s is too short for a trial): both are a clean run
[ $rc -le 1 ] || fail "master exited with $rc"
wait $SLAVE
rc=$?
SLAVE=
[ $rc -eq 0 ] || fail "slave exited with $rc"

python3 - "$TMP/master.json" "$TMP/slave.json" <<'PY' || fail "summary check"
import json, sys
m, s = (json.load(open(p)) for p in sys.argv[1:3])
for name, d in (("master", m), ("slave", s)):
    assert d["robot"]["name"] == "ur5" and d["robot"]["nq"] == 6, (name, d["robot"])
    assert "ur5_robot.urdf" in d["robot"]["spec"], (name, d["robot"])
    assert d["ticks"] > 1000, (name, d["ticks"])  # a loaded machine still runs most of the 1 kHz ticks
    assert d["states" if name == "master" else "commands"]["arm_mismatch"] == 0, (name, d)
assert m["robot"]["arm"] == s["robot"]["arm"], (m["robot"], s["robot"])
assert m["states"]["accepted"] > 500, m["states"]  # the master heard the slave's states
assert s["commands"]["accepted"] > 500, s["commands"]  # and the slave the master's commands
print("master", m["robot"], m["ticks"], "ticks;", "slave", s["robot"], s["ticks"], "ticks")
PY
# Another arm on each side: refused before the master sends a command.
"$NUDGE" slave "${NET[@]}" "${ARM[@]}" --duration 6 --summary "$TMP/slave2.json" >"$TMP/slave2.log" 2>&1 &
SLAVE=$!
"$NUDGE" master "${NET[@]}" --robot viper850 --device sim --duration 3 --summary "$TMP/master2.json" >"$TMP/master2.log" 2>&1
rc=$?
[ $rc -eq 2 ] || fail "master of another arm exited with $rc, not 2"
grep -q "error: the slave drives another arm: slave ur5_robot.urdf (base_link -> tool0), 6 joints, arm [0-9a-f]*; this side viper850, 6 joints" "$TMP/master2.log" ||
  fail "the master's refusal does not name both arms"
wait $SLAVE
rc=$?
SLAVE=
[ $rc -eq 0 ] || fail "slave exited with $rc"
python3 - "$TMP/slave2.json" <<'PY' || fail "refused pair summary check"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["following_ticks"] == 0, s  # never followed the other arm's master
print("refused pair: slave following_ticks", s["following_ticks"], "arm_mismatch", s["commands"]["arm_mismatch"])
PY
grep "drives another arm" "$TMP/master2.log"
echo "PASS"
