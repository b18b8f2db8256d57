#!/usr/bin/env bash
# ctest `cli_seed_checks`: every seed option of the nudge CLI refuses what CLI11 would
# silently wrap into a uint64 (negative numbers, text, values above 2^64 - 1) with a message
# naming the option, before doing any work; the largest seed is accepted.
set -uo pipefail
nudge="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail=0
expect_refused() {  # option, value, then the command line before it (subcommand first)
  local opt="$1" val="$2"; shift 2
  local out rc
  # A subcommand built without its backend (e.g. master without Cyclone DDS) has no options.
  if ! "$nudge" "$1" --help 2>&1 | grep -q -- "$opt"; then return 0; fi
  out="$("$nudge" "$@" "$opt" "$val" 2>&1)"; rc=$?
  if [ $rc -eq 0 ] || ! grep -q -- "$opt: .*seed" <<<"$out"; then
    echo "FAIL: '$* $opt $val' exit $rc: $out"; fail=1
  fi
}
for bad in -1 abc 18446744073709551616 ""; do
  expect_refused --subject-seed "$bad" trial --condition S+PV --out "$work/t"
  expect_refused --trial-seed "$bad" trial --condition S+PV --out "$work/t"
  expect_refused --seed "$bad" study --out "$work/s"
  expect_refused --subject-seed "$bad" loop --operator --seconds 0.01
  expect_refused --trial-seed "$bad" master
  expect_refused --seed "$bad" console --no-browser
  expect_refused --trial-seed "$bad" render --trial --out "$work/r"
done
# The largest seed is a seed.
if ! "$nudge" trial --condition T+VV --subject-seed 18446744073709551615 --trial-seed 0 --no-log --out "$work/big" >/dev/null 2>"$work/err"; then
  rc=$?
  [ $rc -eq 3 ] || { echo "FAIL: largest seed refused (exit $rc): $(cat "$work/err")"; fail=1; }
fi
[ -d "$work/s" ] && { echo "FAIL: a refused study wrote its folder"; fail=1; }
[ $fail -eq 0 ] && echo "cli_seed_checks: ok"
exit $fail
