#!/usr/bin/env bash
# ctest `package_deb`: the Debian packages of this build, as a user gets them.
#   1. cpack -G DEB on this (Release) build: nudge_<v>_<arch>.deb and nudge-dev_<v>_<arch>.deb;
#   2. their metadata (Depends from dpkg-shlibdeps, every dependency a package this system
#      knows) and contents (program, configs, robots, web assets, man pages, completion,
#      headers, libraries, CMake package, licence);
#   3. both unpacked into a scratch root (dpkg-deb -x: nothing is installed on this machine);
#   4. `nudge study` run from that root in an empty folder: trials, statistics and the report;
#   5. tests/package/consumer configured with find_package(nudge) against that root, built, run.
#   check_deb.sh BUILD_DIR SOURCE_DIR WORK_DIR CMAKE_GENERATOR CXX_COMPILER CPACK
set -euo pipefail
build="$1" src="$2" work="$3" generator="$4" cxx="$5" cpack="$6"
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
step() { echo "== $*"; }

step "cpack -G DEB"
t0=$SECONDS
if ! "$cpack" -G DEB --config "$build/CPackConfig.cmake" -B "$work/pkg" > "$work/cpack.log" 2>&1; then
  cat "$work/cpack.log"; fail "cpack"
fi
runtime_deb="$(ls "$work"/pkg/nudge_*.deb)"
dev_deb="$(ls "$work"/pkg/nudge-dev_*.deb)"
echo "$(basename "$runtime_deb") $(du -h "$runtime_deb" | cut -f1), $(basename "$dev_deb") $(du -h "$dev_deb" | cut -f1) in $((SECONDS - t0)) s"

step "metadata"
depends="$(dpkg-deb -f "$runtime_deb" Depends)"
echo "nudge Depends: $depends"
echo "nudge Recommends: $(dpkg-deb -f "$runtime_deb" Recommends)"
[[ "$depends" == *libc6* && "$depends" == *libstdc++6* && "$depends" == *libyaml-cpp* ]] ||
  fail "nudge's Depends lack the libraries dpkg-shlibdeps finds: '$depends'"
dev_depends="$(dpkg-deb -f "$dev_deb" Depends)"
echo "nudge-dev Depends: $dev_depends"
version="$(dpkg-deb -f "$runtime_deb" Version)"
[[ "$dev_depends" == *"nudge (= $version)"* && "$dev_depends" == *libeigen3-dev* ]] ||
  fail "nudge-dev's Depends: '$dev_depends'"
# Every dependency names a package Debian has (installed here, the CI machine has them all;
# or provided by one: libspdlog1.10 provides libspdlog1.10-fmt9).
installed=" $(dpkg-query -W -f='${db:Status-Abbrev} ${Package} ${Provides}\n' | awk '/^ii/ {$1 = ""; print}' |
  sed -e 's/([^)]*)//g' -e 's/,/ /g' | tr -s ' \n' ' ') "
for field in "$depends" "$dev_depends"; do
  IFS=',' read -ra deps <<<"$field"
  for d in "${deps[@]}"; do
    name="$(sed -e 's/|.*//' -e 's/(.*//' -e 's/ //g' <<<"$d")"
    [ "$name" = nudge ] && continue
    [[ "$installed" == *" $name "* ]] || fail "dependency '$name' is not a package installed here"
  done
done

step "contents"
dpkg-deb -c "$runtime_deb" | awk '{print $6}' | sed 's|^\./|/|' > "$work/runtime.list"
dpkg-deb -c "$dev_deb" | awk '{print $6}' | sed 's|^\./|/|' > "$work/dev.list"
expect() {  # list, then extended regexes that must each match a path
  local list="$1"; shift
  for re in "$@"; do grep -qE "^$re$" "$list" || fail "$(basename "$list" .list) package has no $re"; done
}
expect "$work/runtime.list" /usr/bin/nudge /usr/share/nudge/configs/default.yaml \
  '/usr/share/nudge/robots/ur5_robot.urdf' /usr/share/nudge/robots/README.md \
  /usr/share/nudge/report/vega.min.js /usr/share/nudge/report/render_svg.cjs \
  /usr/share/nudge/console/index.html /usr/share/nudge/console/vendor/three.module.js \
  /usr/share/man/man1/nudge.1.gz /usr/share/man/man1/nudge-study.1.gz \
  /usr/share/bash-completion/completions/nudge \
  /usr/share/doc/nudge/LICENSE /usr/share/doc/nudge/THIRD_PARTY_NOTICES
expect "$work/dev.list" '/usr/include/nudge/control/controller.hpp' '/usr/lib/(.*/)?libnudge_control.a' \
  '/usr/lib/(.*/)?cmake/nudge/nudgeConfig.cmake' '/usr/lib/(.*/)?cmake/nudge/nudgeTargets.cmake'
grep -q '^/usr/include/' "$work/runtime.list" && fail "headers in the runtime package"
grep -qE '\.a$' "$work/runtime.list" && fail "static libraries in the runtime package"
# Every command has its man page.
for c in $("$build/apps/nudge/nudge" --help | awk '/^Subcommands:/ {on = 1; next} on && /^  [a-z]/ {print $1} on && /^[^ ]/ {on = 0}'); do
  grep -q "^/usr/share/man/man1/nudge-$c.1.gz$" "$work/runtime.list" || fail "no man page for nudge $c"
done
echo "nudge: $(grep -c . "$work/runtime.list") paths; nudge-dev: $(grep -c . "$work/dev.list") paths"

step "unpack into a scratch root"
root="$work/root"
dpkg-deb -x "$runtime_deb" "$root"
dpkg-deb -x "$dev_deb" "$root"
missing="$(ldd "$root/usr/bin/nudge" | grep 'not found' || true)"
[ -z "$missing" ] || fail "the packaged program needs libraries that are not found: $missing"
"$root/usr/bin/nudge" --version

step "nudge study from an empty folder"
mkdir "$work/empty"
(cd "$work/empty" && env -u NUDGE_REPORT_ASSETS -u NUDGE_CONSOLE_WEB \
   "$root/usr/bin/nudge" study --subjects 4 --repetitions 1 --out study --no-logs) > "$work/study.log" 2>&1 ||
  { cat "$work/study.log"; fail "nudge study"; }
tail -n 3 "$work/study.log"
for f in protocol.json trials.csv stats.json report/index.html; do
  [ -s "$work/empty/study/$f" ] || { cat "$work/study.log"; fail "the study wrote no $f"; }
done
grep -q "warning" "$work/study.log" && { cat "$work/study.log"; fail "the packaged study warned"; }
grep -q "vega" "$work/empty/study/report/index.html" || fail "the report does not inline the chart bundles"

step "find_package(nudge) from an outside project"
cmake -S "$src/tests/package/consumer" -B "$work/consumer" -G "$generator" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$root/usr" -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON \
  > "$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "configure the consumer"; }
found="$(sed -n 's/^nudge_DIR:PATH=//p' "$work/consumer/CMakeCache.txt")"
[[ "$found" == "$root"/usr/lib*/cmake/nudge ]] || fail "find_package(nudge) found '$found', not the package"
cmake --build "$work/consumer" >> "$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "build the consumer"; }
"$work/consumer/nudge_consumer"
echo "package_deb: ok"
