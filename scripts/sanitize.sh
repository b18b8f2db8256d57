#!/usr/bin/env bash
# Builds the test suites with AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/
# and runs them (tests labelled browser or netns are left to the Release pass).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build-asan"
jobs="${NUDGE_JOBS:-$(nproc)}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DNUDGE_SANITIZE=address,undefined -DNUDGE_BUILD_BENCHMARKS=OFF >/dev/null
ninja -C "$build" -j "$jobs" nudge nudge_model_tests nudge_control_tests nudge_sim_tests nudge_study_tests \
  nudge_stats_tests nudge_stats_cli_tests nudge_model_cli_tests nudge_faults_tests nudge_faults_adversarial nudge_fuzz_replay
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The suites of the control path and the study pipeline (model, control, sim, study, stats,
# faults: fault injection, adversarial operator, fuzz regressions). Device, console, network
# and physics suites, whose third-party libraries (SDL, websocketpp/asio, Cyclone, MuJoCo,
# Mesa) are not sanitizer-clean, run in the Release pass.
ctest --test-dir "$build" --output-on-failure -j "$jobs" --timeout 600 \
  -L "${NUDGE_SANITIZE_LABELS:-model|control|sim|study|stats|faults}" -LE "browser|netns|slow"
