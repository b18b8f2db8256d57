#!/usr/bin/env bash
# `nudge slave --object-source ros2` against a tracker stand-in process (the haptic-driver
# stand-in publishing only its PoseStamped; loopback, a domain of this run, the tracker in a
# partition of its own), driven by `nudge master --device sim`: every pose the tracker sent
# is accepted, the slave's controller senses fresh poses while it runs, and the summary says
# where the object pose came from. The tracker's placement on the controller's side
# (base_T_tracker, staleness) is tested in test_ros2_object_source.cpp and loop_object.sh;
# SlaveNodeObject.* (tests/net) tests what the node does with the poses.
# Usage: slave_object.sh NUDGE HAPTIC_STANDIN
set -euo pipefail
nudge="$1" standin="$2"
dir="$(mktemp -d)"
pids=()
trap 'for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done; rm -rf "$dir"' EXIT
domain=$((200 + ($$ * 5 + 3) % 19))
part="nudge_slave_obj_$$"
"$standin" --domain "$domain" --iface lo --partition "$part" --pose-topic rt/tracker/block --frame-id world \
  --pose 0.55,0.1,0.025,1,0,0,0 --rate-hz 100 --max-run-s 60 --summary "$dir/standin.txt" &
pids+=($!)
NET=(--domain "$domain" --partition "link_$$" --iface lo --peer 127.0.0.1)
# The slave waits (connect_timeout_s) for the stand-in's first pose: no fixed sleep here;
# stale_after_s 1 s for a loaded 2-core machine (staleness is tested elsewhere).
"$nudge" slave "${NET[@]}" --object-source ros2 --ros2-object-topic /tracker/block --ros2-object-frame world \
  --object-option interface=lo --object-option peers=127.0.0.1 --object-option domain="$domain" \
  --object-option partition="$part" --object-option connect_timeout_s=20 --object-option stale_after_s=1 \
  --duration 20 --exit-idle 0.5 --wait-peer 30 --summary "$dir/slave.json" > "$dir/slave.log" 2>&1 &
slave_pid=$!
pids+=("$slave_pid")
# Exit 1: the block was not lifted within the 2 s (expected; this test is about the poses).
mrc=0
"$nudge" master "${NET[@]}" --device sim --duration 2 --wait-peer 30 > "$dir/master.log" 2>&1 || mrc=$?
[ "$mrc" -le 1 ] || { echo "FAIL: master exited with $mrc"; cat "$dir/master.log" "$dir/slave.log"; exit 1; }
rc=0
wait "$slave_pid" || rc=$?
[ "$rc" = 0 ] || { echo "FAIL: slave exited with $rc"; cat "$dir/slave.log"; exit 1; }
python3 - "$dir/slave.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
ok = True
def check(cond, what):
    global ok
    print(("ok   " if cond else "FAIL ") + what)
    ok = ok and cond
o = s["object"]
check(o["source"] == "ros2 tracker", f"object source {o['source']}")
check(o["topic"] == "/tracker/block" and o["frame_id"] == "world", f"topic {o['topic']} frame {o['frame_id']}")
check(o["accepted"] > 20 and o["accepted"] == o["received"], f"poses accepted {o['accepted']} of {o['received']}")
check(o["fresh_senses"] > 200, f"fresh senses {o['fresh_senses']} of {s['ticks']} ticks")
check(o["stale_senses"] == 0, f"stale senses {o['stale_senses']}")
check(s["following_ticks"] > 200, f"following ticks {s['following_ticks']}")
sys.exit(0 if ok else 1)
PY
