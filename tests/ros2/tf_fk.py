"""/tf against forward kinematics, for the @foxglove/ros2 peer tests (slave_peer_netns.sh,
loop_peer_netns.sh): pairs the peer's /tf samples with the /joint_states samples of the same
stamp, and compares their first transform with `nudge kinematics` at those joints.

  python3 tf_fk.py pairs PEER_JSON Q_TXT   writes the paired joints (the last 10), one line
                                            each, for `nudge kinematics`; exit 1 if none
  compare(got, fk) -> (pairs, worst |dp| m, worst |dR|), from a script that imports this
"""
import json
import sys


def _stamp(m):
    s = m["header"]["stamp"]
    return (s["sec"], s.get("nanosec", s.get("nsec")))


def paired(got, last=10):
    """(tf message, joint state message) of equal stamps, the last `last` of them."""
    js = {_stamp(m): m for m in got.get("/joint_states", {}).get("last", [])}
    return [(m, js[_stamp(m["transforms"][0])]) for m in got.get("/tf", {}).get("last", [])
            if m["transforms"] and _stamp(m["transforms"][0]) in js][-last:]


def compare(got, fk):
    """The pairs' first /tf transform against fk (nudge kinematics' JSON lines, same order)."""
    pairs = paired(got)
    worst_p = worst_r = 0.0
    for (tf, j), f in zip(pairs, fk):
        assert all(abs(a - b) < 1e-12 for a, b in zip(j["position"], f["q"])), "fk of other joints"
        t = tf["transforms"][0]["transform"]
        p = [t["translation"][k] for k in "xyz"]
        x, y, z, w = (t["rotation"][k] for k in "xyzw")
        R = [1 - 2*(y*y + z*z), 2*(x*y - w*z), 2*(x*z + w*y),
             2*(x*y + w*z), 1 - 2*(x*x + z*z), 2*(y*z - w*x),
             2*(x*z - w*y), 2*(y*z + w*x), 1 - 2*(x*x + y*y)]
        worst_p = max(worst_p, max(abs(a - b) for a, b in zip(p, f["position"])))
        worst_r = max(worst_r, max(abs(a - b) for a, b in zip(R, f["rotation"])))
    return len(pairs), worst_p, worst_r


if __name__ == "__main__" and len(sys.argv) == 4 and sys.argv[1] == "pairs":
    pairs = paired(json.load(open(sys.argv[2])))
    if not pairs:
        sys.exit(1)
    with open(sys.argv[3], "w") as f:
        f.write("\n".join(" ".join(repr(v) for v in j["position"]) for _, j in pairs) + "\n")
