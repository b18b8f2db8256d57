#!/usr/bin/env bash
# Counts the Debian packages (and their download size) that `scripts/setup.sh --main` and
# `scripts/setup.sh` would install on a bare Debian 12 (minbase: every package of priority
# "required", apt, and what they depend on), whatever is installed on this machine: apt-get
# simulates the install against a dpkg status file that holds only that base system.
# Needs the apt package lists (apt-get update); runs as any user; installs nothing.
#   bash scripts/count-packages.sh
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# The base system as a dpkg status file, from the archive's own package index.
apt-cache dumpavail > "$work/avail"
awk -v RS= -v ORS='\n\n' '
  { name = ""; prio = ""; arch = ""; n = split($0, l, "\n")
    for (i = 1; i <= n; i++) {
      if (l[i] ~ /^Package: /) name = substr(l[i], 10)
      else if (l[i] ~ /^Priority: /) prio = substr(l[i], 11)
      else if (l[i] ~ /^Architecture: /) arch = substr(l[i], 15)
    }
    if (arch != "all" && arch != "amd64" && arch != "arm64") next
    if (name in seen) next
    seen[name] = 1; stanza[name] = $0; order[++count] = name
    if (prio == "required" || name == "apt") want[name] = 1
  }
  END {
    # Close over Depends and Pre-Depends (first alternative), as debootstrap does.
    top = 0
    for (p in want) queue[++top] = p
    while (top > 0) {
      p = queue[top--]
      n = split(stanza[p], l, "\n")
      for (i = 1; i <= n; i++) {
        if (l[i] !~ /^(Pre-)?Depends: /) continue
        deps = l[i]; sub(/^[^:]*: /, "", deps)
        m = split(deps, d, ",")
        for (j = 1; j <= m; j++) {
          alt = d[j]; sub(/\|.*/, "", alt); gsub(/^ +| +$/, "", alt); sub(/[ (:].*/, "", alt)
          if ((alt in seen) && !(alt in want)) { want[alt] = 1; queue[++top] = alt }
        }
      }
    }
    for (k = 1; k <= count; k++) {
      p = order[k]
      if (p in want) { s = stanza[p]; sub(/\n/, "\nStatus: install ok installed\n", s); print s }
    }
  }' "$work/avail" > "$work/status"
base="$(grep -c '^Package: ' "$work/status")"
echo "bare Debian 12 (minbase): $base packages"

count() {  # label, then setup.sh's profile flags
  local label="$1"; shift
  mapfile -t pkgs < <(bash "$here/setup.sh" "$@" --list)
  local sim n mb
  sim="$(apt-get -s -o Dir::State::status="$work/status" install --no-install-recommends "${pkgs[@]}" 2>&1)"
  n="$(sed -n 's/.* \([0-9][0-9]*\) newly installed.*/\1/p' <<<"$sim")"
  mb="$(sed -n 's/^Inst \([^ ]*\) .*/\1/p' <<<"$sim" | awk -v idx="$work/avail" '
        BEGIN { while ((getline line < idx) > 0) {
                  if (line ~ /^Package: /) p = substr(line, 10)
                  else if (line ~ /^Size: / && !(p in size)) size[p] = substr(line, 7) } }
        { s += size[$1] } END { printf "%.0f", s / 1e6 }')"
  printf '%-34s %3d listed -> %4s packages installed, %5s MB to download\n' "$label" "${#pkgs[@]}" "$n" "$mb"
}
count "main (setup.sh --main)" --main
count "everything (setup.sh, CI)" --all
