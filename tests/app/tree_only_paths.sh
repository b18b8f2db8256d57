#!/usr/bin/env bash
# ctest `tree_only_paths`: the tests read only files in the tree. A test that reads a fixture
# from outside (../shared/robots/ur5_robot.urdf was one) passes on the machine that has it and
# fails on every clean clone, so this scans the code the test run executes (tests/, fuzz/,
# bench/, web/*/test, their CMake files) for paths that leave the tree:
#   - a sibling or parent folder: ../shared, a SOURCE_DIR followed by /.., three or more ../
#     in a row (from tests/<module>/ two reach the root);
#   - a machine's own folders: /work/, /home/, /root/, /mnt/, /media/, ~/ and $HOME;
#   - an environment variable naming a shared data folder (*SHARED_DIR*).
# System paths (/usr, /etc, /proc, /dev, /tmp, ...) and the tree (NUDGE_SOURCE_DIR/...) are fine;
# a line that only computes such a path without reading it says so with `tree_only_paths: ok`.
# Before scanning the tree it scans a planted example of each kind and fails unless every one
# is found, so the check itself is checked.
#   tree_only_paths.sh SOURCE_DIR
set -uo pipefail
src="$1"

pattern='(^|[^.])\.\./shared|SOURCE_DIR[})"]*[ ]*"?/\.\.|(\.\./){3}|/work/|/home/|/root/|/mnt/|/media/|(^|[ "'"'"'=(:])~/|\$\{?HOME\b|getenv\("HOME"\)|SHARED_DIR'

scan() {  # folder -> violations on stdout (file:line:text)
  local dir="$1"
  (cd "$dir" && find tests fuzz bench web/report/test web/console/test -type f \
      \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.c' -o -name '*.sh' -o -name '*.cmake' \
         -o -name 'CMakeLists.txt' -o -name '*.js' -o -name '*.mjs' -o -name '*.cjs' -o -name '*.R' \
         -o -name '*.py' -o -name '*.yaml' -o -name '*.in' \) \
      -not -path '*/node_modules/*' -not -name 'tree_only_paths.sh' -print0 2>/dev/null |
    xargs -0 -r grep -nHE "$pattern" 2>/dev/null | grep -v 'tree_only_paths: ok')
}

# The check of the check: one planted line per kind, each must be reported.
planted="$(mktemp -d)"
trap 'rm -rf "$planted"' EXIT
mkdir -p "$planted/tests/x" "$planted/fuzz" "$planted/bench"
cat > "$planted/tests/x/test_bad.cpp" <<'EOF'
const char* a = "../shared/robots/ur5_robot.urdf";
const std::string b = std::string(NUDGE_SOURCE_DIR) + "/../shared/robots/panda.urdf";
const char* c = NUDGE_SOURCE_DIR "/../../data/x.csv";
const char* d = "/work/shared/spec/paper.txt";
const char* e = std::getenv("NUDGE_SHARED_DIR");
const std::string f = std::string(getenv("HOME")) + "/data";
EOF
cat > "$planted/tests/x/CMakeLists.txt" <<'EOF'
set(FIXTURE ${PROJECT_SOURCE_DIR}/../fixtures/ur5.urdf)
EOF
cat > "$planted/tests/x/run.sh" <<'EOF'
cp ~/robots/ur5.urdf "$work"
cat "$HOME/data.csv"
here="$(dirname "$0")/../../../shared"
ls /home/someone/robots
EOF
cat > "$planted/fuzz/ok.cpp" <<'EOF'
// Fine: in the tree, system and temporary paths, a relative path inside the tree.
const std::string ok1 = std::string(NUDGE_SOURCE_DIR) + "/robots/ur5_robot.urdf";
const char* ok2 = "/usr/share/nudge/robots"; const char* ok3 = "/tmp/nudge_x"; const char* ok4 = "/proc/self/exe";
const char* ok5 = "../../robots/panda.urdf";
const char* ok6 = "/home/user/x";  // tree_only_paths: ok (a path the code under test resolves, never read)
EOF
expected=11
found="$(scan "$planted")"
n="$(grep -c . <<<"$found")"
if [ "$n" -ne "$expected" ] || grep -q '^fuzz/ok.cpp' <<<"$found"; then
  echo "FAIL: the scan found $n of the $expected planted paths (and none in fuzz/ok.cpp):"
  echo "$found"
  exit 1
fi

bad="$(scan "$src")"
if [ -n "$bad" ]; then
  echo "FAIL: paths outside the tree (copy the file into the tree, with its licence, and read it"
  echo "from NUDGE_SOURCE_DIR; see robots/README.md):"
  echo "$bad"
  exit 1
fi
echo "tree_only_paths: ok (no path outside the tree in the test code; $expected planted ones found)"
