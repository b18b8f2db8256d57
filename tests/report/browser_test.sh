#!/usr/bin/env bash
# ctest `report_browser`: write the fixture's report, then check it in headless Chromium.
# Exit 77 (skipped) when chromium, node or playwright-core is absent.
set -euo pipefail
writer="$1"; fixture="$2"; work="$3"; web="$4"
chromium="${NUDGE_CHROMIUM:-/usr/bin/chromium}"
if [ ! -x "$chromium" ]; then echo "SKIP: $chromium not found (apt-get install chromium)"; exit 77; fi
if ! command -v node >/dev/null; then echo "SKIP: node not found"; exit 77; fi
node_major="$(node -p 'process.versions.node.split(".")[0]')"
if [ "$node_major" -lt 20 ]; then
  echo "SKIP: node $(node --version) < 20 (playwright-core needs 20; Debian 12's own nodejs is 18)"; exit 77
fi
if [ ! -d "$web/node_modules/playwright-core" ]; then
  echo "SKIP: playwright-core missing in $web/node_modules (run npm ci there or scripts/setup.sh)"; exit 77
fi
rm -rf "$work"; mkdir -p "$work"
cp -r "$fixture/." "$work/"
"$writer" "$work"
node "$web/test/browser_check.mjs" "$work/report/index.html" "$work/report/screenshot.png" "$chromium"
