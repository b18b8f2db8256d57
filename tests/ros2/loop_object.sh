#!/usr/bin/env bash
# `nudge loop --object-source ros2` against a tracker stand-in process (the haptic-driver
# stand-in publishing only its PoseStamped on a tracker's topic and frame; loopback, a domain
# and partition of this run): the 1 kHz loop runs with the tracker's pose, every pose it
# received accepted, the controller sensing fresh poses; then the same tracker against a
# loop that asks another frame: `nudge loop` fails, naming the frame that came.
# Usage: loop_object.sh NUDGE HAPTIC_STANDIN
set -euo pipefail
nudge="$1" standin="$2"
dir="$(mktemp -d)"
sp=0
trap 'if [ "$sp" -gt 0 ]; then kill -KILL "$sp" 2>/dev/null || true; fi; rm -rf "$dir"' EXIT
domain=$((220 + ($$ * 7 + 11) % 13))  # as tests/ros2/test_ros2_object_source.cpp: domains 220..232
part="nudge_loop_obj_$$"
# The block as a tracker 0.1 m to the side of the base sees it: base_T_tracker y = -0.1.
"$standin" --domain "$domain" --iface lo --partition "$part" --pose-topic rt/tracker/block --frame-id world \
  --pose 0.55,0.1,0.025,1,0,0,0 --rate-hz 100 --max-run-s 60 --summary "$dir/standin.txt" &
sp=$!
common=(--object-source ros2 --ros2-object-topic /tracker/block --object-option interface=lo
        --object-option peers=127.0.0.1 --object-option domain="$domain" --object-option partition="$part")
# The source waits (connect_timeout_s) for the stand-in's first pose: no fixed sleep here.
# stale_after_s 1 s: a loaded 2-core machine may starve the listener thread for 0.2 s (the
# default); staleness itself is tested in test_ros2_object_source.cpp.
"$nudge" loop "${common[@]}" --ros2-object-frame world --object-option connect_timeout_s=20 \
  --object-option stale_after_s=1 \
  --object-option base_T_tracker=0,-0.1,0,0,0,0 --duration 2 --json "$dir/loop.json" > "$dir/loop.txt" 2>&1 \
  || { cat "$dir/loop.txt"; exit 1; }
# Another frame asked: refused at start, the frame that came named.
if "$nudge" loop "${common[@]}" --ros2-object-frame base_link --object-option connect_timeout_s=2 --duration 1 \
  > "$dir/wrong.txt" 2>&1; then
  echo "FAIL nudge loop ran though the tracker publishes in frame world, not base_link"; exit 1
fi
kill -TERM "$sp"
for _ in $(seq 1000); do kill -0 "$sp" 2>/dev/null || break; sleep 0.01; done  # its exit, bounded
wait "$sp" || true
sp=0
python3 - "$dir/loop.json" "$dir/wrong.txt" <<'PY'
import json, sys
loop = json.load(open(sys.argv[1]))
wrong = open(sys.argv[2]).read()
ok = True
def check(cond, what):
    global ok
    print(("ok   " if cond else "FAIL ") + what)
    ok = ok and cond
o = loop["object"]
check(o["source"] == "ros2 tracker", f"object source {o['source']}")
check(o["topic"] == "/tracker/block" and o["frame_id"] == "world", f"topic {o['topic']} frame {o['frame_id']}")
check(loop["ticks"] > 200, f"ticks {loop['ticks']}")  # 2000 nominal; fewer on a loaded machine (843 seen)
check(o["accepted"] > 50, f"poses accepted {o['accepted']}")
check(o["accepted"] == o["received"], f"all {o['received']} received accepted")
check(o["fresh_senses"] > 200, f"fresh senses {o['fresh_senses']} of {loop['ticks']} ticks")
check(o["stale_senses"] == 0, f"stale senses {o['stale_senses']}")
check(loop["check_rejections"] == 0, f"check rejections {loop['check_rejections']}")
check("in frame 'world', not 'base_link'" in wrong, "wrong frame named: " + wrong.strip().splitlines()[-1])
sys.exit(0 if ok else 1)
PY
