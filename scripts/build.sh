#!/usr/bin/env bash
# Configures and builds nudge (Release) in build/ (or $NUDGE_BUILD_DIR).
#   scripts/build.sh [extra cmake args]         everything: program, libraries, tests, benchmarks
#   scripts/build.sh --main [extra cmake args]  only what `nudge study` needs: the program, its
#                                               libraries, the web and report assets, man pages
# Both set NUDGE_BUILD_TESTS/NUDGE_BUILD_BENCHMARKS explicitly, so one build folder can go
# from one to the other (the product's objects are shared).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${NUDGE_BUILD_DIR:-$root/build}"
jobs="${NUDGE_JOBS:-$(nproc)}"
profile=(-DNUDGE_BUILD_TESTS=ON -DNUDGE_BUILD_BENCHMARKS=ON)
if [ "${1:-}" = --main ]; then
  shift
  profile=(-DNUDGE_BUILD_TESTS=OFF -DNUDGE_BUILD_BENCHMARKS=OFF)
fi
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "${profile[@]}" "$@" >/dev/null
ninja -C "$build" -j "$jobs"
