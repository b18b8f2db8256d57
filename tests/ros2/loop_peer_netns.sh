#!/usr/bin/env bash
# `nudge loop --ros2-topics` seen by the independent ROS 2 client @foxglove/ros2
# (tests/ros2/peer), in a private network namespace (multicast discovery on its loopback):
#   - `nudge loop --operator` (the built-in arm, a simulated operator) publishes /tf,
#     /tf_static, /robot_description, /nudge/guidance and /joint_states, started first so that
#     the peer joins late (the transient-local writers must still deliver);
#   - checks: /robot_description is the built-in arm's URDF (`nudge kinematics --urdf`-free:
#     its root link `base` and the model's joint names, as /joint_states names them);
#     /tf_static is flange -> tool; /tf holds base -> flange and base -> object, and base ->
#     flange equals `nudge kinematics` at the joints of the /joint_states sample with the same
#     stamp; /nudge/guidance has the 41-field layout, every value finite (a loop has its tick
#     timing, unlike a slave), the tick increasing by the decimation; the loop's summary counts
#     what it published.
# Usage: loop_peer_netns.sh NUDGE PEER_DIR MSG_DIR. Exit 0 pass, 1 fail, 77 skipped.
set -uo pipefail
nudge="$1"; peer_dir="$2"; msg_dir="$3"
# shellcheck source=peer_netns_common.sh
source "$(dirname "$0")/peer_netns_common.sh"
fail() {
  echo "FAIL: $*"
  for f in "$work"/*.log "$work"/*.txt; do [ -f "$f" ] && { echo "--- $f"; head -c 3000 "$f"; }; done
  exit 1
}

inns nice -n -10 "$nudge" loop --operator --duration 6 --ros2-topics --ros2-topics-option interface=lo \
  --ros2-topics-option domain="$domain" --json "$work/loop.json" > "$work/loop.txt" 2>&1 &
pids+=($!); loop_pid=$!
inns node "$peer_dir/peer.cjs" --domain "$domain" --msg-dir "$msg_dir" --out "$work/peer.json" --timeout-s 25 \
  --min-count 100 \
  --topic /robot_description=std_msgs/msg/String@transient_local:1 \
  --topic /tf_static=tf2_msgs/msg/TFMessage@transient_local:1 \
  --topic /tf=tf2_msgs/msg/TFMessage \
  --topic /joint_states=sensor_msgs/msg/JointState \
  --topic /nudge/guidance=std_msgs/msg/Float64MultiArray > "$work/peer.log" 2>&1 &
pids+=($!); peer_pid=$!
for _ in $(seq 1 300); do kill -0 "$peer_pid" 2>/dev/null || break; sleep 0.1; done
wait "$peer_pid" 2>/dev/null
for _ in $(seq 1 300); do kill -0 "$loop_pid" 2>/dev/null || break; sleep 0.1; done
wait "$loop_pid"; loop_rc=$?
# 3: the simulated operator did not lift the block within the run (this test is about the topics).
[ "$loop_rc" = 0 ] || [ "$loop_rc" = 3 ] || fail "nudge loop exited with $loop_rc"
[ -f "$work/peer.json" ] || fail "the peer wrote nothing"

python3 "$(dirname "$0")/tf_fk.py" pairs "$work/peer.json" "$work/q.txt" || fail "no /tf sample paired with a /joint_states sample"
"$nudge" kinematics < "$work/q.txt" > "$work/fk.jsonl" 2> "$work/kinematics.txt" || fail "nudge kinematics failed"

TF_FK_DIR="$(dirname "$0")" python3 - "$work/peer.json" "$work/fk.jsonl" "$work/loop.json" <<'PY'
import json, math, os, sys
sys.path.insert(0, os.environ["TF_FK_DIR"])
import tf_fk
got = json.load(open(sys.argv[1]))
fk = [json.loads(l) for l in open(sys.argv[2]) if l.strip()]
loop = json.load(open(sys.argv[3]))
fail = 0
def check(ok, what):
    global fail
    print(("ok   " if ok else "FAIL ") + what)
    if not ok: fail = 1
def count(t): return got.get(t, {}).get("count", 0)
for t in ("/robot_description", "/tf_static", "/tf", "/joint_states", "/nudge/guidance"):
    check(count(t) >= (1 if t in ("/robot_description", "/tf_static") else 50), f"{t}: {count(t)} samples decoded")
names = got["/joint_states"]["last"][-1]["name"] if count("/joint_states") else []
if count("/robot_description"):
    urdf = got["/robot_description"]["first"][0]["data"]
    check(urdf.lstrip().startswith("<?xml") and '<link name="base"' in urdf and all(f'<joint name="{n}"' in urdf for n in names),
          f"/robot_description: the built-in arm's URDF (root base, joints {names})")
if count("/tf_static"):
    ts = got["/tf_static"]["first"][0]["transforms"]
    check(len(ts) == 1 and ts[0]["header"]["frame_id"] == "flange" and ts[0]["child_frame_id"] == "tool",
          f"/tf_static: {[(t['header']['frame_id'], t['child_frame_id']) for t in ts]}")
if count("/tf"):
    frames = {tuple((t["header"]["frame_id"], t["child_frame_id"]) for t in m["transforms"]) for m in got["/tf"]["last"]}
    check(frames == {(("base", "flange"), ("base", "object"))}, f"/tf frames {sorted(frames)}")
    n_pairs, worst_p, worst_r = tf_fk.compare(got, fk)
    check(n_pairs == len(fk) and len(fk) > 0, f"{len(fk)} /tf samples paired with /joint_states by stamp")
    check(worst_p < 1e-6 and worst_r < 1e-6, f"base -> flange = forward kinematics of the flange at the same joints: |dp| {worst_p:.2e} m, |dR| {worst_r:.2e}")
if count("/nudge/guidance"):
    msgs = got["/nudge/guidance"]["first"] + got["/nudge/guidance"]["last"]
    check(all(len(m["layout"]["dim"]) == 1 and m["layout"]["dim"][0]["label"] == "guidance" and
              m["layout"]["dim"][0]["size"] == 41 and len(m["data"]) == 41 for m in msgs),
          "/nudge/guidance layout: one dim 'guidance', size 41, 41 values")
    check(all(v is not None and math.isfinite(v) for m in msgs for v in m["data"]),
          "every value finite (the loop has its tick timing too)")
    ticks = [m["data"][37] for m in got["/nudge/guidance"]["last"]]
    check(all(b > a and (b - a) % 10 == 0 for a, b in zip(ticks, ticks[1:])), "tick increases by multiples of 10 (every 10th tick)")
    last = got["/nudge/guidance"]["last"][-1]["data"]
    check(last[40] == 6 and 0 < last[38] < 0.1, f"n_joints {last[40]}, period_s {last[38]}")
t = loop.get("ros2_topics", {})
check(t.get("offered") == loop["ticks"] and t.get("published", 0) >= count("/nudge/guidance") and
      t.get("published") == (loop["ticks"] + 9) // 10,
      f"the loop's summary: {t.get('offered')} offered, {t.get('published')} published of {loop['ticks']} ticks")
sys.exit(fail)
PY
rc=$?
[ "$rc" = 0 ] || fail "checks"
exit 0
