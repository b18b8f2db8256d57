#!/usr/bin/env bash
# Style as code, on what a change touches (the rest of the tree is left as it is):
#   1. clang-format (.clang-format) on the changed lines of C++ files;
#   2. unit suffixes in the SI symbol's case on changed lines: a force is `_N`, a torque
#      `_Nm` (not `_n`, `_nm`, `_n_s_m`);
#   3. clang-tidy (.clang-tidy: naming, a few bugprone checks) on the changed .cpp files,
#      with the compile commands of a build folder (NUDGE_STYLE_BUILD, default build/).
# "Changed" is relative to NUDGE_STYLE_BASE, default the commit in .ci/style-base (moved
# forward when a session lands). Usage: scripts/check_style.sh [--fix] [--no-tidy]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
fix=0 tidy=1
for a in "$@"; do
  case "$a" in
    --fix) fix=1 ;;
    --no-tidy) tidy=0 ;;
    *) echo "usage: $0 [--fix] [--no-tidy]" >&2; exit 2 ;;
  esac
done
base="${NUDGE_STYLE_BASE:-$(sed -e 's/#.*//' .ci/style-base | tr -d '[:space:]')}"
if ! git cat-file -e "$base^{commit}" 2>/dev/null; then
  echo "check_style: base commit '$base' not in this clone (shallow?): checking nothing" >&2
  exit 0
fi
fmt_diff="$(command -v clang-format-diff-14 || command -v clang-format-diff || true)"
[ -n "$fmt_diff" ] || { echo "check_style: clang-format-diff not found (apt install clang-format)" >&2; exit 1; }
paths=(':(glob)**/*.cpp' ':(glob)**/*.hpp' ':(exclude)web/**' ':(exclude)fuzz/regressions/**')
fail=0

# 1. Formatting of the changed lines.
if [ "$fix" = 1 ]; then
  git diff -U0 --no-color "$base" -- "${paths[@]}" | "$fmt_diff" -p1 -i -binary "$(command -v clang-format-14 || command -v clang-format)"
else
  out="$(git diff -U0 --no-color "$base" -- "${paths[@]}" | "$fmt_diff" -p1 -binary "$(command -v clang-format-14 || command -v clang-format)")"
  if [ -n "$out" ]; then
    echo "check_style: these changed lines are not formatted (.clang-format); run scripts/check_style.sh --fix:" >&2
    echo "$out" | head -200 >&2
    fail=1
  fi
fi

# 2. Unit suffixes on added lines.
bad="$(git diff -U0 --no-color "$base" -- "${paths[@]}" | grep -E '^\+[^+]' |
  grep -oE '\b[a-z][a-z0-9_]*(force|torque|damping|stiffness|wrench)[a-z0-9_]*_(n|nm|n_s_m|n_per_m|nm_per_rad)\b' | sort -u || true)"
if [ -n "$bad" ]; then
  echo "check_style: unit suffixes must keep the SI symbol's case (_N, _Nm, _Ns_per_m, _N_per_m): $bad" >&2
  fail=1
fi

# 3. clang-tidy on the changed translation units that the build compiles.
if [ "$tidy" = 1 ]; then
  build="${NUDGE_STYLE_BUILD:-$root/build}"
  tidy_bin="$(command -v clang-tidy-14 || command -v clang-tidy || true)"
  if [ -z "$tidy_bin" ] || [ ! -f "$build/compile_commands.json" ]; then
    echo "check_style: clang-tidy or $build/compile_commands.json missing: naming not checked" >&2
  else
    mapfile -t files < <(git diff --name-only --diff-filter=AM "$base" -- ':(glob)**/*.cpp' ':(exclude)fuzz/**' |
      while read -r f; do grep -q "\"file\": \"$root/$f\"" "$build/compile_commands.json" && echo "$f"; done)
    if [ "${#files[@]}" -gt 0 ]; then
      # GCC-only flags in the compile commands are dropped for clang.
      if ! printf '%s\n' "${files[@]}" | xargs -P "${NUDGE_JOBS:-$(nproc)}" -n 4 "$tidy_bin" -p "$build" --quiet \
          --extra-arg=-Wno-unknown-warning-option --extra-arg=-Wno-unused-command-line-argument 2>/dev/null; then
        echo "check_style: clang-tidy found problems (above)" >&2
        fail=1
      fi
    fi
  fi
fi
if [ "$fail" = 0 ]; then echo "check_style: ok (changes since ${base:0:12})"; fi
exit "$fail"
