#!/usr/bin/env bash
# `nudge slave` seen by an independent ROS 2 client, @foxglove/ros2 (tests/ros2/peer), in a
# private network namespace (multicast discovery on its loopback only):
#   - `nudge slave` (kinematic UR5 from its URDF file) and `nudge master --device sim` run the
#     link; the slave publishes /tf, /tf_static, /robot_description, /nudge/guidance and
#     /joint_states in the default partition;
#   - the peer joins after the slave has published /robot_description and /tf_static (a late
#     joiner: their transient-local writers must still deliver them) and decodes every topic
#     with ROS 2's own .msg definitions;
#   - checks: /robot_description equals the URDF file; /tf_static is flange -> tool; /tf holds
#     base -> flange and base -> object, and base -> flange equals `nudge kinematics` (the
#     model's forward kinematics of the flange) at the joints of the /joint_states sample with
#     the same stamp; /nudge/guidance has the documented layout with finite values (NaN exactly
#     in the fields a slave does not have: period_s, compute_s);
#   - the link itself, in the default partition (nudge's default, no --partition), decoded with
#     nudge's own ROS 2 interface package (ros2/nudge_msgs): /nudge/slave_state and
#     /nudge/operator_command carry protocol 2, the arm's fingerprint of the summaries, the
#     master's session as the slave's commander, increasing sequence numbers, finite joints.
# Usage: slave_peer_netns.sh NUDGE PEER_DIR MSG_DIRS UR5_URDF (MSG_DIRS: ':'-separated). Exit 0 pass, 1 fail, 77 skipped.
set -uo pipefail
nudge="$1"; peer_dir="$2"; msg_dir="$3"; urdf="$4"
# shellcheck source=peer_netns_common.sh
source "$(dirname "$0")/peer_netns_common.sh"
fail() {
  echo "FAIL: $*"
  [ -f "$work/peer.json" ] && python3 -c 'import json,sys; g=json.load(open(sys.argv[1])); [print("peer:", t, v["count"], "samples, writers", v["writer_types"], "first", json.dumps(v["first"][:1])[:400]) for t, v in g.items()]' "$work/peer.json"
  for f in "$work"/*.log; do echo "--- $f"; head -c 3000 "$f"; done
  exit 1
}
ARM=(--robot "$urdf" --base base_link --tip tool0)
NET=(--domain "$domain" --iface lo)

# The slave first; its endpoint (and the transient-local samples) exist once it says it waits.
inns nice -n -10 "$nudge" slave "${NET[@]}" "${ARM[@]}" --duration 20 --exit-idle 0.5 --summary "$work/slave.json" \
  > "$work/slave.log" 2>&1 &
pids+=($!); slave_pid=$!
for _ in $(seq 1 300); do grep -q "waiting for a master" "$work/slave.log" && break; kill -0 "$slave_pid" 2>/dev/null || break; sleep 0.1; done
grep -q "waiting for a master" "$work/slave.log" || fail "the slave did not start"

inns node "$peer_dir/peer.cjs" --domain "$domain" --msg-dir "$msg_dir" --out "$work/peer.json" --timeout-s 25 \
  --min-count 100 \
  --topic /robot_description=std_msgs/msg/String@transient_local:1 \
  --topic /tf_static=tf2_msgs/msg/TFMessage@transient_local:1 \
  --topic /tf=tf2_msgs/msg/TFMessage \
  --topic /joint_states=sensor_msgs/msg/JointState \
  --topic /nudge/guidance=std_msgs/msg/Float64MultiArray \
  --topic /nudge/slave_state=nudge_msgs/msg/SlaveState@best_effort \
  --topic /nudge/operator_command=nudge_msgs/msg/OperatorCommand@best_effort > "$work/peer.log" 2>&1 &
pids+=($!); peer_pid=$!

# The master: the simulated operator for 4 s (the slave exits 0.5 s after it stops).
inns nice -n -10 "$nudge" master "${NET[@]}" "${ARM[@]}" --device sim --duration 4 --wait-peer 20 \
  --summary "$work/master.json" > "$work/master.log" 2>&1
master_rc=$?
[ "$master_rc" -le 1 ] || fail "master exited with $master_rc"
for _ in $(seq 1 300); do kill -0 "$peer_pid" 2>/dev/null || break; sleep 0.1; done
wait "$peer_pid" 2>/dev/null
for _ in $(seq 1 200); do kill -0 "$slave_pid" 2>/dev/null || break; sleep 0.1; done
wait "$slave_pid"; slave_rc=$?
[ "$slave_rc" = 0 ] || fail "slave exited with $slave_rc"
[ -f "$work/peer.json" ] || fail "the peer wrote nothing"

# q of /joint_states samples that share their stamp with a /tf sample -> nudge kinematics.
python3 "$(dirname "$0")/tf_fk.py" pairs "$work/peer.json" "$work/q.txt" || fail "no /tf sample paired with a /joint_states sample"
"$nudge" kinematics "${ARM[@]}" < "$work/q.txt" > "$work/fk.jsonl" 2> "$work/kinematics.log" || fail "nudge kinematics failed"

TF_FK_DIR="$(dirname "$0")" python3 - "$work/peer.json" "$work/fk.jsonl" "$urdf" "$work/slave.json" "$work/master.json" <<'PY'
import json, math, os, sys
sys.path.insert(0, os.environ["TF_FK_DIR"])
import tf_fk
got = json.load(open(sys.argv[1]))
fk = [json.loads(l) for l in open(sys.argv[2]) if l.strip()]
urdf = open(sys.argv[3]).read()
slave_summary, master_summary = json.load(open(sys.argv[4])), json.load(open(sys.argv[5]))
fail = 0
def check(ok, what):
    global fail
    print(("ok   " if ok else "FAIL ") + what)
    if not ok: fail = 1
def count(t): return got.get(t, {}).get("count", 0)
for t in ("/robot_description", "/tf_static", "/tf", "/joint_states", "/nudge/guidance"):
    check(count(t) >= (1 if t in ("/robot_description", "/tf_static") else 50), f"{t}: {count(t)} samples decoded ({got.get(t, {}).get('durability')} reader)")
if count("/robot_description"):
    check(got["/robot_description"]["first"][0]["data"] == urdf, "/robot_description equals the URDF file (a late-joining reader got it)")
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
    from itertools import chain
    fields = ["lambda_%d" % i for i in range(6)] + ["cue_%d" % i for i in range(6)] + [
        "cost_H", "operator_dof", "mode", "step_result", "slave_status", "task_status", "guard_flags", "distance_m",
        "gripper_opening_m", "close_gripper", "gripper_closed", "object_grasped", "table_contact"] + [
        "energy_in_J_%d" % i for i in range(6)] + ["energy_out_J_%d" % i for i in range(6)] + ["tick", "period_s", "compute_s", "n_joints"]
    msgs = got["/nudge/guidance"]["first"] + got["/nudge/guidance"]["last"]
    ok_layout = all(len(m["layout"]["dim"]) == 1 and m["layout"]["dim"][0]["label"] == "guidance" and
                    m["layout"]["dim"][0]["size"] == 41 and m["layout"]["dim"][0]["stride"] == 41 and
                    m["layout"]["data_offset"] == 0 and len(m["data"]) == 41 for m in msgs)
    check(ok_layout, "/nudge/guidance layout: one dim 'guidance', size = stride = 41, offset 0, 41 values")
    nan = {"period_s", "compute_s"}
    d = lambda m, k: m["data"][fields.index(k)]
    ok_finite = all((d(m, k) is None or (isinstance(d(m, k), float) and math.isnan(d(m, k)))) if k in nan
                    else (d(m, k) is not None and math.isfinite(d(m, k))) for m in msgs for k in fields)
    check(ok_finite, "every value finite, except period_s and compute_s (NaN: a slave has no loop timing)")
    last = got["/nudge/guidance"]["last"][-1]
    check(d(last, "n_joints") == 6 and d(last, "operator_dof") >= 1 and d(last, "cost_H") >= 0,
          f"n_joints {d(last, 'n_joints')}, operator_dof {d(last, 'operator_dof')}, cost_H {d(last, 'cost_H'):.4f}")
    ticks = [d(m, "tick") for m in got["/nudge/guidance"]["last"]]
    check(all(b > a for a, b in zip(ticks, ticks[1:])), "tick increases")
# The link's two streams (best effort; the peer's readers too), decoded from ros2/nudge_msgs.
for t in ("/nudge/slave_state", "/nudge/operator_command"):
    check(count(t) >= 50, f"{t}: {count(t)} samples decoded ({got.get(t, {}).get('reliability')} reader, writers {got.get(t, {}).get('writer_types')})")
arm = int(slave_summary["robot"]["arm"], 16)
check(int(master_summary["robot"]["arm"], 16) == arm, "master and slave summaries name the same arm")
text = lambda b: bytes(b).split(b"\0")[0].decode()
if count("/nudge/slave_state"):
    ss = got["/nudge/slave_state"]["first"] + got["/nudge/slave_state"]["last"]
    check(all(m["protocol_version"] == 2 and int(m["arm_fingerprint"]) == arm for m in ss),
          f"slave_state: protocol 2, arm fingerprint {arm:016x} of the summary")
    check(all(m["header"]["frame_id"] == "base" and len(m["q"]) == 7 and m["q"][6] == 0.0 and
              all(math.isfinite(v) for v in m["q"][:6] + m["qd_command"][:6]) for m in ss),
          "slave_state: frame 'base', 6 finite joints of the UR5 and the 7th entry 0")
    check(len(text(ss[0]["arm_name"])) > 0, f"slave_state: arm_name '{text(ss[0]['arm_name'])}'")
    seq = [int(m["sequence_number"]) for m in got["/nudge/slave_state"]["last"]]
    check(all(b > a for a, b in zip(seq, seq[1:])), "slave_state: sequence numbers increase")
    qn = [sum(m["base_pose_tool"]["orientation"][k] ** 2 for k in "xyzw") for m in ss]
    check(all(abs(n - 1) < 1e-9 for n in qn), "slave_state: base_pose_tool has a unit quaternion")
if count("/nudge/operator_command") and count("/nudge/slave_state"):
    oc = got["/nudge/operator_command"]["first"] + got["/nudge/operator_command"]["last"]
    sessions = {m["session"] for m in oc}
    check(len(sessions) == 1, f"operator_command: one master session ({sessions})")
    following = [m for m in got["/nudge/slave_state"]["last"] if m["link_state"] == 1]
    check(len(following) > 0 and all(m["commander_session"] in sessions for m in following),
          "slave_state: while following, the commander is the master's session")
    check(all(m["protocol_version"] == 2 and int(m["arm_fingerprint"]) == arm and m["header"]["frame_id"] == "master" and
              [m["handle_twist"]["linear"][k] for k in "xyz"] == m["handle_xd"][:3] and
              [m["handle_twist"]["angular"][k] for k in "xyz"] == m["handle_xd"][3:] for m in oc),
          "operator_command: protocol 2, the arm's fingerprint, frame 'master', handle_twist = handle_xd")
sys.exit(fail)
PY
rc=$?
[ "$rc" = 0 ] || fail "checks"
exit 0
