#!/usr/bin/env bash
# Speed of nudge against reference libraries and its headline throughput numbers
# (docs/performance.md, section "Anchors"). Usage:
#   bench/anchors.sh [build dir (default: build)] [repetitions (default: 5)]
# Needs a Release build of nudge_benchmarks and nudge. Prints:
#   - the shared-control tick with nudge / KDL / ViSP kinematics (medians, ratios), and the
#     real Controller::step (BM_SharedControlTick/*);
#   - FK + Jacobian alone in each library;
#   - closed-loop trial throughput (× real time, BM_Trial_*), MuJoCo µs per step
#     (BM_Mujoco_Step), DDS loopback round trip (BM_DdsRoundTripLoopback), when built;
#   - the wall time of `nudge study --no-logs --no-report` (defaults: 10 subjects).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
reps="${2:-5}"
bench="$build/bench/nudge_benchmarks"
nudge="$build/apps/nudge/nudge"
[ -x "$bench" ] || { echo "no $bench (build nudge_benchmarks in Release first)" >&2; exit 1; }
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

echo "machine: $(lscpu | sed -n 's/^Model name: *//p') ($(nproc) cores), $(. /etc/os-release; echo "$PRETTY_NAME")"
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"

"$bench" --benchmark_filter='BM_Anchor|BM_SharedControlTick/' --benchmark_repetitions="$reps" \
  --benchmark_report_aggregates_only=true --benchmark_min_time=0.2 \
  --benchmark_out="$out/ticks.json" --benchmark_out_format=json >/dev/null 2>"$out/ticks.err" || true
"$bench" --benchmark_filter='BM_Trial_(S|T)_(PV|VV)$|BM_Mujoco_Step$|BM_DdsRoundTripLoopback' \
  --benchmark_out="$out/system.json" --benchmark_out_format=json >/dev/null 2>"$out/system.err" || true

python3 - "$out/ticks.json" "$out/system.json" <<'PY'
import json, sys
def load(p):
    try:
        return json.load(open(p))["benchmarks"]
    except Exception:
        return []
ticks = load(sys.argv[1])
med = {b["run_name"]: b for b in ticks if b.get("aggregate_name") == "median"}
errs = {b["run_name"]: b.get("error_message") for b in ticks if b.get("error_occurred")}
def ns(name):
    b = med.get(name)
    if not b: return None
    scale = {"ns": 1, "us": 1e3, "ms": 1e6}[b["time_unit"]]
    return b["cpu_time"] * scale
print("\nshared-control tick (CPU time, median of repetitions):")
base = ns("BM_AnchorTick_nudge")
for label, name in [("nudge kinematics (same harness)", "BM_AnchorTick_nudge"),
                    ("KDL FK + Jacobian + 6x6 LU", "BM_AnchorTick_KDL"),
                    ("ViSP vpViper850 + pseudoInverse", "BM_AnchorTick_ViSP/pinv"),
                    ("ViSP vpViper850 + inverseByLU", "BM_AnchorTick_ViSP/lu"),
                    ("nudge Controller::step S+PV", "BM_SharedControlTick/S_PV"),
                    ("nudge Controller::step S+VV", "BM_SharedControlTick/S_VV"),
                    ("nudge Controller::step T+PV", "BM_SharedControlTick/T_PV"),
                    ("nudge Controller::step T+VV", "BM_SharedControlTick/T_VV")]:
    t = ns(name)
    if t is None:
        print(f"  {label:36s}  n/a {errs.get(name, '(not built)')}")
    else:
        ratio = f"{t / base:6.2f}x nudge" if base else ""
        print(f"  {label:36s} {t:9.0f} ns  {ratio}")
print("FK + Jacobian only:")
kb = ns("BM_AnchorKinematics_nudge")
for label, name in [("nudge", "BM_AnchorKinematics_nudge"), ("KDL", "BM_AnchorKinematics_KDL"),
                    ("ViSP", "BM_AnchorKinematics_ViSP")]:
    t = ns(name)
    print(f"  {label:36s} " + ("n/a" if t is None else f"{t:9.0f} ns  {t / kb:6.2f}x nudge"))
system = load(sys.argv[2])
print("system:")
for b in system:
    n = b["name"]
    if b.get("error_occurred"):
        print(f"  {n}: error {b.get('error_message')}")
    elif n.startswith("BM_Trial_"):
        print(f"  {n:36s} {b['real_time']:9.1f} {b['time_unit']} per trial, {b.get('x_realtime', 0):7.0f}x real time "
              f"({b.get('sim_s', 0):.1f} s simulated)")
    elif n.startswith("BM_Mujoco_Step"):
        print(f"  {n:36s} {b['cpu_time']:9.1f} {b['time_unit']} per step")
    elif n.startswith("BM_DdsRoundTrip"):
        print(f"  {n:36s} median {b.get('median_us', 0):.0f} us, p99 {b.get('p99_us', 0):.0f} us, "
              f"max {b.get('max_us', 0):.0f} us, lost {b.get('lost', 0):.0f}")
PY

if [ -x "$nudge" ]; then
  t0=$(date +%s.%N)
  "$nudge" study --no-logs --no-report --no-progress --out "$out/study" >/dev/null 2>&1
  t1=$(date +%s.%N)
  n=$(($(wc -l <"$out/study/trials.csv") - 1))
  echo "  nudge study --no-logs --no-report     $(python3 -c "print(f'{$t1 - $t0:.2f}')") s wall for $n trials ($(nproc) threads)"
fi
