#!/usr/bin/env bash
# ctest `cli_hostile_inputs` (issue 17): hostile inputs through the real commands.
#  - YAML: a self-referencing alias (a: &a [*a], which crashed trial, study, loop and slave
#    with SIGSEGV) and a 396-byte "billion laughs" file (ran > 15 s) are refused at once with
#    a ConfigError naming the place; a setting of 1e9 is refused naming its range;
#  - the CLI: NaN and infinities in floating-point options (--hand-force nan was accepted);
#  - `nudge study --resume`: a trial record edited to 1e308 is refused and the trial rerun.
#   cli_hostile_inputs.sh <nudge binary>
set -uo pipefail
nudge="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail=0
has() { "$nudge" "$1" --help >/dev/null 2>&1; }  # subcommand built (with its backend)

# A refused run: exit code 1 or 2 (never a signal), within 10 s, with the expected message.
expect_refused() {  # message-regex, command...
  local re="$1"; shift
  local out rc t0 t1
  t0=$(date +%s.%N)
  out="$(timeout 10 "$nudge" "$@" 2>&1)"; rc=$?
  t1=$(date +%s.%N)
  if [ $rc -eq 0 ] || [ $rc -ge 124 ] || ! grep -qE -- "$re" <<<"$out"; then
    echo "FAIL: '$*' exit $rc: $(head -c 400 <<<"$out")"; fail=1
  else
    echo "ok: $1 refused in $(python3 -c "print(round($t1 - $t0, 2))") s: $(grep -E -m1 -- "$re" <<<"$out")"
  fi
}

printf 'a: &a [*a]\n' >"$work/alias.yaml"
{
  echo 'a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]'
  prev=a
  for n in b c d e f g h i; do
    printf '%s: &%s [' "$n" "$n"
    for k in 1 2 3 4 5 6 7 8 9; do printf '%s*%s' "$([ $k = 1 ] || echo ', ')" "$prev"; done
    echo ']'
    prev=$n
  done
} >"$work/laughs.yaml"
[ "$(wc -c <"$work/laughs.yaml")" -le 400 ] || { echo "FAIL: billion laughs file is $(wc -c <"$work/laughs.yaml") bytes"; fail=1; }
printf 'control:\n  coupling:\n    shared_pv: {max_force_N: 1e9}\n' >"$work/force.yaml"

for f in alias laughs; do
  re='alias refers to a node that contains it|expands to more than 100000 nodes'
  expect_refused "$re" trial --condition S+PV --no-log --config "$work/$f.yaml" --out "$work/t_$f"
  expect_refused "$re" study --subjects 3 --no-report --no-progress --config "$work/$f.yaml" --out "$work/s_$f"
  expect_refused "$re" loop --duration 0.1 --config "$work/$f.yaml"
  has slave && expect_refused "$re" slave --iface lo --duration 0.1 --config "$work/$f.yaml"
  has master && expect_refused "$re" master --iface lo --duration 0.1 --config "$work/$f.yaml"
done
expect_refused 'max_force_N: value 1e\+09 out of range \(0, 1000\]' trial --condition S+PV --no-log \
  --config "$work/force.yaml" --out "$work/t_force"

for v in nan NaN inf -inf infinity; do
  expect_refused "hand-force: must be a finite number" loop --hand-force "$v" --duration 0.1
  expect_refused "duration: must be a finite number" loop --duration "$v"
  has master && expect_refused "stale-ms" master --iface lo --stale-ms "$v"
  has console && expect_refused "state-rate" console --state-rate "$v"
done

# --resume: a record edited to 1e308 is refused (and rerun), never taken into trials.csv.
if "$nudge" study --subjects 3 --repetitions 1 --no-report --no-progress --no-logs --out "$work/study" >"$work/s1.log" 2>&1; then
  rec="$(ls "$work"/study/trials/*.json | head -1)"
  python3 - "$rec" <<'PY'
import json, sys
p = sys.argv[1]
d = json.load(open(p))
d["time"] = 1e308
json.dump(d, open(p, "w"))
PY
  cp "$work/study/trials.csv" "$work/trials_before.csv"
  if ! "$nudge" study --subjects 3 --repetitions 1 --no-report --no-progress --no-logs --resume --out "$work/study" \
      >"$work/s2.log" 2>&1; then
    echo "FAIL: --resume failed: $(tail -3 "$work/s2.log")"; fail=1
  elif ! grep -q "'time' = 1e+308 is not a finite number in \[0, 100000\]: the trial is run again" "$work/s2.log"; then
    echo "FAIL: the edited record was not refused: $(tail -3 "$work/s2.log")"; fail=1
  elif grep -qi "e+308\|inf" "$work/study/trials.csv" || ! cmp -s "$work/study/trials.csv" "$work/trials_before.csv"; then
    echo "FAIL: trials.csv took the edited record or changed"; fail=1
  else
    echo "ok: --resume refused the record edited to 1e308, reran the trial, trials.csv unchanged"
  fi
else
  echo "FAIL: the reference study failed: $(tail -3 "$work/s1.log")"; fail=1
fi
[ $fail -eq 0 ] && echo PASS
exit $fail
