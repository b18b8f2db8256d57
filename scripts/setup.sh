#!/usr/bin/env bash
# Installs every Debian package nudge needs on a fresh Debian 12 machine.
# Idempotent and non-interactive; run as root (or with sudo available).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
mapfile -t pkgs < <(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' "$here/apt-packages.txt")

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${#missing[@]} package(s): ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "setup: all ${#pkgs[@]} Debian packages present"
fi

# Front-end packages (npm registry only), for each folder listed in npm-dirs.txt.
if [ -f "$here/npm-dirs.txt" ]; then
  root="$(cd "$here/.." && pwd)"
  while read -r d; do
    d="${d%%#*}"; d="$(echo "$d" | xargs)"; [ -n "$d" ] || continue
    if [ -f "$root/$d/package.json" ]; then
      if [ ! -d "$root/$d/node_modules" ] || [ "$root/$d/package-lock.json" -nt "$root/$d/node_modules" ]; then
        echo "setup: npm ci in $d"
        (cd "$root/$d" && npm ci --no-audit --no-fund --loglevel=error && touch node_modules)
      fi
    fi
  done < "$here/npm-dirs.txt"
fi
