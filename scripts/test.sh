#!/usr/bin/env bash
# Sets up the machine, builds nudge and runs the whole test suite:
#   1. Release build, every ctest test (unit, integration, browser, network namespaces);
#   2. the core suites again under AddressSanitizer + UndefinedBehaviorSanitizer;
#   3. every libFuzzer target for a bounded time (when fuzz/ exists).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup.sh
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-5G}"
# Clones in other folders (CI) hit the same cache entries.
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1
jobs="${NUDGE_JOBS:-$(nproc)}"

echo "== Release build and tests"
bash scripts/build.sh
# NUDGE_CONSOLE_E2E=0 leaves out the console's end-to-end run in headless Chromium (1-2 min).
exclude=()
if [ "${NUDGE_CONSOLE_E2E:-1}" = 0 ]; then exclude=(-E '^console_browser_e2e$'); fi
ctest --test-dir build --output-on-failure -j "$jobs" --timeout 900 "${exclude[@]}"

if [ "${NUDGE_SKIP_SANITIZERS:-0}" != 1 ]; then
  echo "== ASan + UBSan build and tests"
  bash scripts/sanitize.sh
fi
if [ "${NUDGE_SKIP_FUZZ:-0}" != 1 ] && [ -f fuzz/run.sh ]; then
  echo "== Bounded fuzzing"
  bash fuzz/run.sh
fi
