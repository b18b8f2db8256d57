#!/usr/bin/env bash
# kill -9 during a virtual study, then --resume: the study folder stays consistent and the
# resumed study's trials.csv equals an uninterrupted run's.
#   study_kill.sh <nudge binary> <scratch dir> [subjects]
# Consistent after SIGKILL: every trials/*.json parses as a JSON object, no file other than
# *.tmp temporaries is partial (the CSV logs are written atomically too), and the folder
# can be resumed.
set -euo pipefail
nudge="$1"
work="$2"
subjects="${3:-4}"
rm -rf "$work"
mkdir -p "$work"
common=(study --subjects "$subjects" --no-report --no-progress --threads 2)

# 1. Uninterrupted reference.
t0=$(date +%s.%N)
"$nudge" "${common[@]}" --no-logs --out "$work/ref" >"$work/ref.log" 2>&1
t1=$(date +%s.%N)
echo "reference study: $(python3 -c "print(round($t1 - $t0, 2))") s"

# 2. Killed run (with logs, so partially written log files are exercised too).
delay="${NUDGE_KILL_DELAY_S:-$(python3 -c 'import random; print(round(random.uniform(0.3, 1.0), 2))')}"
"$nudge" "${common[@]}" --out "$work/killed" >"$work/killed.log" 2>&1 &
pid=$!
sleep "$delay"
if kill -0 "$pid" 2>/dev/null; then
  kill -9 "$pid"
  wait "$pid" 2>/dev/null || true
  echo "killed after ${delay} s"
else
  wait "$pid" || true
  echo "warning: the study finished before the kill at ${delay} s (nothing interrupted)" >&2
fi

# 3. Consistency of the interrupted folder.
python3 - "$work/killed" <<'PY'
import json, os, sys, csv
root = sys.argv[1]
if not os.path.isdir(root):
    print("study folder not created yet: nothing to check"); sys.exit(0)
n = 0
for d in ("trials",):
    p = os.path.join(root, d)
    if not os.path.isdir(p):
        continue
    for f in sorted(os.listdir(p)):
        if f.endswith(".tmp"):
            continue  # a temporary being written when the process died: ignored by design
        with open(os.path.join(p, f)) as fh:
            try:
                obj = json.load(fh)
            except Exception as e:
                sys.exit(f"partial or corrupt trial file {d}/{f}: {e}")
        if not isinstance(obj, dict):
            sys.exit(f"{d}/{f} is not a JSON object")
        n += 1
logs = os.path.join(root, "logs")
if os.path.isdir(logs):
    for f in sorted(os.listdir(logs)):
        if f.endswith(".tmp"):
            continue
        with open(os.path.join(logs, f), newline="") as fh:
            rows = list(csv.reader(fh))
        if not rows:
            sys.exit(f"empty log logs/{f}")
        width = len(rows[0])
        bad = [i for i, r in enumerate(rows) if len(r) != width]
        if bad:
            sys.exit(f"logs/{f}: row {bad[0] + 1} has a different width (partial file)")
pj = os.path.join(root, "protocol.json")
if os.path.exists(pj):
    json.load(open(pj))
print(f"consistent: {n} finished trials kept")
PY

# 4. Resume and compare.
"$nudge" "${common[@]}" --no-logs --resume --out "$work/killed" >"$work/resume.log" 2>&1 || {
  cat "$work/resume.log"; exit 1; }
if ! cmp -s "$work/ref/trials.csv" "$work/killed/trials.csv"; then
  echo "trials.csv of the resumed study differs from the uninterrupted run:" >&2
  diff "$work/ref/trials.csv" "$work/killed/trials.csv" | head -20 >&2
  exit 1
fi
echo "resumed trials.csv equals the uninterrupted run's ($(($(wc -l <"$work/ref/trials.csv") - 1)) trials)"
