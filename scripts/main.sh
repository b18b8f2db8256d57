#!/usr/bin/env bash
# Sets up the machine with what the program needs (no test tools), builds the nudge program
# (no tests, no benchmarks) and runs its main job: the virtual study.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup.sh --main
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1
bash scripts/build.sh --main
# The virtual study of the paper: 10 simulated subjects x 4 conditions x 2 repetitions,
# statistics and the Fig. 4 report in ./study (docs/study.md). Extra arguments go to
# `nudge study` (e.g. --slave mujoco, --subjects 20 --seed 7).
./build/apps/nudge/nudge study --out study --overwrite "$@"
