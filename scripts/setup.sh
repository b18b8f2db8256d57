#!/usr/bin/env bash
# Installs every Debian package nudge needs on a fresh Debian 12 machine, then the npm
# packages of the web front ends (npm ci, from the lock files).
# Idempotent and non-interactive; run as root (or as a user with sudo).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
mapfile -t pkgs < <(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' "$here/apt-packages.txt")

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if ! command -v sudo >/dev/null 2>&1; then
    echo "setup: not root and sudo is not installed: run this script as root" >&2
    exit 1
  fi
  SUDO="sudo"
fi

# sudo resets the environment (env_reset), so an exported DEBIAN_FRONTEND would not reach
# apt-get: pass it on apt-get's own command line. confdef/confold: never ask about config files.
apt_updated=0
apt_install() {
  if [ "$apt_updated" -eq 0 ]; then
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    apt_updated=1
  fi
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    -o Dpkg::Options::=--force-confdef -o Dpkg::Options::=--force-confold "$@" >/dev/null
}

missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${#missing[@]} package(s): ${missing[*]}"
  apt_install "${missing[@]}"
else
  echo "setup: all ${#pkgs[@]} Debian packages present"
fi

# node and npm. An image may carry a node that bundles npm (NodeSource's nodejs, which
# conflicts with Debian's npm package); Debian 12's own nodejs (18.x) has no npm. So: a
# missing node gets Debian's nodejs, and a missing npm Debian's npm; nothing else is touched.
if ! command -v node >/dev/null 2>&1; then
  echo "setup: node not found: installing Debian's nodejs"
  apt_install nodejs
fi
if ! command -v npm >/dev/null 2>&1; then
  echo "setup: npm not found: installing Debian's npm"
  apt_install npm
fi
node_major="$(node -p 'process.versions.node.split(".")[0]' 2>/dev/null || echo 0)"
if [ "$node_major" -lt 20 ]; then
  # npm ci still works (engine warnings only) and the report's SVG figures render with node
  # 18, but playwright-core (browser tests only) refuses to start on node < 20.
  echo "setup: warning: node $(node --version 2>/dev/null) < 20: the headless-browser tests need node >= 20 (playwright-core)" >&2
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
