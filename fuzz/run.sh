#!/usr/bin/env bash
# Builds the libFuzzer targets with clang-14 in build-fuzz/ (ASan + UBSan, coverage-guided)
# and runs each for a bounded time from the committed seed corpus (fuzz/corpus/<target>/)
# after replaying every saved crash input (fuzz/regressions/<target>/).
#   NUDGE_FUZZ_SECONDS  seconds per target (default 20; 8 targets -> under 3 minutes)
#   NUDGE_FUZZ_TARGETS  space-separated subset (default: all that were built)
# New inputs found go to build-fuzz/corpus/<target>/ (not committed); a crash leaves its
# input in build-fuzz/artifacts/<target>/ and fails the script. To keep a fixed crash as a
# regression: copy that file to fuzz/regressions/<target>/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build-fuzz"
seconds="${NUDGE_FUZZ_SECONDS:-20}"
jobs="${NUDGE_JOBS:-$(nproc)}"

cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_C_FLAGS="-fsanitize=fuzzer-no-link" -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link" \
  -DNUDGE_SANITIZE=address,undefined -DNUDGE_BUILD_FUZZERS=ON \
  -DNUDGE_BUILD_TESTS=OFF -DNUDGE_BUILD_BENCHMARKS=OFF \
  -DNUDGE_WITH_MUJOCO=OFF -DNUDGE_WITH_REFERENCE_LIBS=OFF >/dev/null
ninja -C "$build" -j "$jobs" nudge_fuzzers

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:symbolize=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
if [ -n "${NUDGE_FUZZ_TARGETS:-}" ]; then
  targets="$NUDGE_FUZZ_TARGETS"
else
  targets="$(cd "$build/fuzz" && ls fuzz_* 2>/dev/null | grep -v '\.' | sed 's/^fuzz_//' | tr '\n' ' ')"
fi
[ -n "$targets" ] || { echo "fuzz: no targets built" >&2; exit 1; }

failed=()
for t in $targets; do
  bin="$build/fuzz/fuzz_$t"
  work="$build/corpus/$t" art="$build/artifacts/$t/"
  mkdir -p "$work" "$art"
  # urdfdom 3.0 leaks the link graph of some malformed URDFs (a joint whose parent is its
  # own child forms a shared_ptr cycle inside liburdfdom_model): third-party, not nudge, so
  # leak detection is off for that target only.
  if [ "$t" = urdf ]; then export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:symbolize=1"
  else export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:symbolize=1"; fi
  if [ -d "$root/fuzz/regressions/$t" ] && [ -n "$(ls -A "$root/fuzz/regressions/$t")" ]; then
    echo "== fuzz_$t: replaying fuzz/regressions/$t"
    if ! "$bin" -runs=0 -artifact_prefix="$art" "$root/fuzz/regressions/$t" >"$build/artifacts/$t.replay.log" 2>&1; then
      tail -n 40 "$build/artifacts/$t.replay.log"; failed+=("$t(regression)"); continue
    fi
  fi
  echo "== fuzz_$t: ${seconds} s"
  if "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$art" "$work" "$root/fuzz/corpus/$t" >"$build/artifacts/$t.log" 2>&1; then
    grep -E '^stat::number_of_executed_units|^stat::new_units_added' "$build/artifacts/$t.log" | tr '\n' ' '; echo
  else
    tail -n 60 "$build/artifacts/$t.log"; failed+=("$t")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]} (inputs in $build/artifacts/)" >&2
  exit 1
fi
echo "fuzz: all targets ran clean"
