#!/usr/bin/env bash
# Sets up the machine, builds nudge and runs its main job.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup.sh
bash scripts/build.sh
./build/apps/nudge/nudge demo "$@"
