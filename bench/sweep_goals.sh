#!/usr/bin/env bash
# The sweep goals of issue 16, measured (docs/performance.md, section "Sweeps"). Usage:
#   bench/sweep_goals.sh [build dir (default: build)] [--big]
#   1. per-core throughput: 12 studies of the paper's size (10 subjects x 4 conditions x 2
#      repetitions = 80 trials, kinematic slave, no logs) with --jobs 1: studies/s (goal >= 2);
#   2. the same with --jobs 2: the speed-up (goal >= 1.8);
#   3. memory: peak RSS of sweeps of 60 and of 600 small studies (goal: flat);
#   4. --big: 1000 studies of the paper's size on --jobs 2 (goal <= 10 min; about 5-9 min).
# Wall times of whole `nudge sweep` runs (folder, journal, merge; no report). The machine's load
# average is printed at the start and the end: judge the numbers on a quiet machine.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
big=0
for a in "$@"; do
  case "$a" in
    --big) big=1 ;;
    *) build="$a" ;;
  esac
done
nudge="$build/apps/nudge/nudge"
[ -x "$nudge" ] || { echo "no $nudge (build nudge in Release first)" >&2; exit 1; }
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

echo "machine: $(lscpu | sed -n 's/^Model name: *//p') ($(nproc) cores), $(. /etc/os-release; echo "$PRETTY_NAME")"
echo "commit: $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"

spec() {  # file, replicates, subjects, repetitions
  printf 'name: bench\nstudy: {subjects: %s, repetitions: %s}\nreplicates: %s\nseed: 1\n' "$3" "$4" "$2" >"$1"
}
# Wall time and peak RSS of one command (the child's, from getrusage).
timed() {  # json file, then the command
  python3 - "$@" <<'PY'
import json, resource, subprocess, sys, time
t0 = time.monotonic()
rc = subprocess.run(sys.argv[2:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
wall = time.monotonic() - t0
rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
json.dump({"rc": rc, "wall_s": wall, "max_rss_MB": rss}, open(sys.argv[1], "w"))
PY
}
field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }

spec "$out/paper12.yaml" 12 10 2
timed "$out/j1.json" "$nudge" sweep "$out/paper12.yaml" --out "$out/j1" --jobs 1 --no-report --no-progress
timed "$out/j2.json" "$nudge" sweep "$out/paper12.yaml" --out "$out/j2" --jobs 2 --no-report --no-progress
cmp "$out/j1/studies.csv" "$out/j2/studies.csv" && echo "studies.csv: identical for --jobs 1 and 2"
w1="$(field "$out/j1.json" wall_s)"; w2="$(field "$out/j2.json" wall_s)"
python3 -c "
w1, w2 = $w1, $w2
print(f'--jobs 1: 12 studies in {w1:.2f} s = {12 / w1:.2f} studies/s per core (goal >= 2)')
print(f'--jobs 2: 12 studies in {w2:.2f} s = {12 / w2:.2f} studies/s, speed-up {w1 / w2:.2f}x (goal >= 1.8)')"

spec "$out/small60.yaml" 60 3 1
spec "$out/small600.yaml" 600 3 1
timed "$out/m60.json" "$nudge" sweep "$out/small60.yaml" --out "$out/m60" --jobs 2 --no-report --no-progress
timed "$out/m600.json" "$nudge" sweep "$out/small600.yaml" --out "$out/m600" --jobs 2 --no-report --no-progress
echo "peak RSS: 60 studies $(field "$out/m60.json" max_rss_MB) MB, 600 studies $(field "$out/m600.json" max_rss_MB) MB (goal: flat)"

if [ $big -eq 1 ]; then
  spec "$out/paper1000.yaml" 1000 10 2
  timed "$out/big.json" "$nudge" sweep "$out/paper1000.yaml" --out "$out/big" --jobs 2 --no-report --no-progress
  echo "1000 studies of 80 trials on --jobs 2: $(field "$out/big.json" wall_s) s, peak RSS $(field "$out/big.json" max_rss_MB) MB (goal <= 600 s), rc $(field "$out/big.json" rc)"
fi
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
