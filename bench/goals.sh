#!/usr/bin/env bash
# The speed and memory goals of nudge's issues, measured and judged in one run
# (docs/performance.md, section "Goals"). Usage:
#   bench/goals.sh [build dir (default: build)] [repetitions (default: 5)] [--mujoco]
# Needs a Release build of nudge_benchmarks and nudge. --mujoco also runs the 10-subject
# study with the physics slave (about 20-30 s). Judge the numbers on a quiet machine: the
# load average at the start and the end is printed, and CPU time is reported for the
# benchmarks (wall time for the study commands, which is what the goals name).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
reps=5
mujoco=0
pos=0
for a in "$@"; do
  case "$a" in
    --mujoco) mujoco=1 ;;
    *) if [ $pos -eq 0 ]; then build="$a"; else reps="$a"; fi; pos=$((pos + 1)) ;;
  esac
done
bench="$build/bench/nudge_benchmarks"
nudge="$build/apps/nudge/nudge"
for x in "$bench" "$nudge"; do
  [ -x "$x" ] || { echo "no $x (build nudge and nudge_benchmarks in Release first)" >&2; exit 1; }
done
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

echo "machine: $(lscpu | sed -n 's/^Model name: *//p') ($(nproc) cores), $(. /etc/os-release; echo "$PRETTY_NAME")"
echo "commit: $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"

filter='BM_SharedControlTick/|BM_Trial_(S|T)_(PV|VV)$|BM_Study80'
[ $mujoco -eq 1 ] && filter="$filter|BM_Mujoco_Step$"
"$bench" --benchmark_filter="$filter" --benchmark_repetitions="$reps" \
  --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/bench.json" --benchmark_out_format=json >/dev/null 2>"$out/bench.err" \
  || { cat "$out/bench.err" >&2; exit 1; }

# Wall time and peak memory of a command (the child's max RSS from getrusage).
run_timed() {  # name, then the command
  local name="$1"; shift
  python3 - "$out/$name.json" "$@" <<'PY'
import json, resource, subprocess, sys, time
t0 = time.monotonic()
rc = subprocess.run(sys.argv[2:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
wall = time.monotonic() - t0
rss_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
json.dump({"rc": rc, "wall_s": wall, "max_rss_MB": rss_mb}, open(sys.argv[1], "w"))
PY
}
# Best of three for the short study commands: the goal is about nudge, not about the
# other processes that happen to share the two cores.
for variant in nologs logs full; do
  for i in 1 2 3; do
    rm -rf "$out/study"
    case $variant in
      nologs) args=(--no-logs --no-report) ;;
      logs) args=(--no-report) ;;
      full) args=() ;;
    esac
    run_timed "study_${variant}_$i" "$nudge" study --out "$out/study" --overwrite "${args[@]}"
  done
done
rm -rf "$out/study"
for n in 40; do
  run_timed "study_mem_$n" "$nudge" study --subjects $n --out "$out/study" --overwrite --no-report
  rm -rf "$out/study"
done
if [ $mujoco -eq 1 ]; then
  run_timed study_mujoco "$nudge" study --slave mujoco --out "$out/study" --overwrite
  rm -rf "$out/study"
fi
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$out" "$mujoco" <<'PY'
import json, os, sys
out, mujoco = sys.argv[1], sys.argv[2] == "1"
bench = json.load(open(os.path.join(out, "bench.json")))["benchmarks"]
med = {b["run_name"]: b for b in bench if b.get("aggregate_name") == "median"}
for b in bench:  # one repetition: no aggregates, take the run itself
    if b.get("run_type") == "iteration":
        med.setdefault(b["run_name"], b)
def cpu_s(name):
    b = med[name]
    return b["cpu_time"] * {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b["time_unit"]]
def timed(name):
    return json.load(open(os.path.join(out, name + ".json")))
def verdict(ok):
    return "met" if ok else "NOT met"
rows = []
ticks = {c: cpu_s("BM_SharedControlTick/" + c) for c in ("S_PV", "S_VV", "T_PV", "T_VV")}
worst = max(ticks.values())
rows.append(("2", "shared-control tick, median CPU per tick (BM_SharedControlTick/*)", "<= 0.4 us",
             ", ".join(f"{c} {t * 1e9:.0f} ns" for c, t in ticks.items()), verdict(worst <= 0.4e-6)))
xrt = {c: med["BM_Trial_" + c]["x_realtime"] for c in ("S_PV", "S_VV", "T_PV", "T_VV")}
rows.append(("3", "whole trial, kinematic slave, x real time on one core (BM_Trial_*)", ">= 20 000x",
             ", ".join(f"{c} {x:.0f}x" for c, x in xrt.items()), verdict(min(xrt.values()) >= 20000)))
s80 = [b for n, b in med.items() if n.startswith("BM_Study80")][0]
s80_s = s80["cpu_time"] * {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[s80["time_unit"]]
rows.append(("3", "the paper's 80 trials on one core (BM_Study80, CPU)", "< 1 s", f"{s80_s:.2f} s", verdict(s80_s < 1.0)))
for variant, label in (("nologs", "--no-logs --no-report"), ("logs", "--no-report (100 Hz logs)"),
                       ("full", "default (logs, statistics, report with node-rendered SVGs)")):
    runs = [timed(f"study_{variant}_{i}") for i in (1, 2, 3)]
    if any(r["rc"] != 0 for r in runs):
        rows.append(("4", f"nudge study {label}", "< 1 s", "FAILED (exit code)", "NOT met"))
        continue
    best = min(r["wall_s"] for r in runs)
    rows.append(("4", f"nudge study {label}, 10 subjects, 2 cores, wall (best of 3)", "< 1 s",
                 f"{best:.2f} s (runs " + ", ".join("%.2f" % r["wall_s"] for r in runs) + ")", verdict(best < 1.0)))
m10 = max(timed(f"study_logs_{i}")["max_rss_MB"] for i in (1, 2, 3))
m40 = timed("study_mem_40")["max_rss_MB"]
rows.append(("4", "peak memory, 10 and 40 subjects with logs (max RSS)", "bounded, << 200 MB",
             f"{m10:.0f} MB, {m40:.0f} MB", verdict(max(m10, m40) < 200)))
if mujoco:
    step = cpu_s("BM_Mujoco_Step")
    rows.append(("5", "MuJoCo physics step + joint controller, holding the block (BM_Mujoco_Step)", "report",
                 f"{step * 1e6:.1f} us", "-"))
    r = timed("study_mujoco")
    rows.append(("5", "nudge study --slave mujoco, 10 subjects, wall (with report + snapshot)", "<= 30 s",
                 f"{r['wall_s']:.1f} s, {r['max_rss_MB']:.0f} MB" if r["rc"] == 0 else "FAILED",
                 verdict(r["rc"] == 0 and r["wall_s"] <= 30)))
print()
print("| issue | what | goal | measured | verdict |")
print("|---|---|---|---|---|")
for r in rows:
    print("| " + " | ".join(r) + " |")
PY
