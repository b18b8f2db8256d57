#!/usr/bin/env bash
# ros2/nudge_msgs is a ROS 2 interface package a lab builds in its workspace (colcon): its
# package.xml must be well-formed format 3, its CMakeLists.txt must generate every .msg of
# msg/ (and nothing else), and both must depend on every package the messages use. nudge's
# own build generates the same files without ROS 2 (cmake/NudgeRos2Interfaces.cmake).
# Usage: nudge_msgs_package.sh PKG_DIR. Exit 0 pass, 1 fail.
set -euo pipefail
python3 - "$1" <<'PY'
import pathlib, re, sys
import xml.etree.ElementTree as ET
pkg = pathlib.Path(sys.argv[1])
fail = 0
def check(ok, what):
    global fail
    print(("ok   " if ok else "FAIL ") + what)
    fail |= not ok
root = ET.parse(pkg / "package.xml").getroot()
check(root.tag == "package" and root.get("format") == "3", "package.xml: format 3")
check(root.findtext("name") == pkg.name, f"package.xml: name {root.findtext('name')} = folder {pkg.name}")
deps = {e.text for e in root if e.tag in ("depend", "build_depend", "exec_depend")}
check(root.findtext("member_of_group") == "rosidl_interface_packages", "package.xml: member of rosidl_interface_packages")
msgs = sorted(p.name for p in (pkg / "msg").glob("*.msg"))
cm = (pkg / "CMakeLists.txt").read_text()
listed = sorted(pathlib.Path(m).name for m in re.findall(r'"(msg/[^"]+\.msg)"', cm))
check(msgs == listed and msgs, f"CMakeLists.txt generates exactly msg/: {listed}")
used = set()
for m in msgs:
    for line in (pkg / "msg" / m).read_text().splitlines():
        f = line.split("#")[0].split()
        if len(f) >= 2 and "/" in f[0]:
            used.add(f[0].split("/")[0])
cm_deps = set(re.search(r"DEPENDENCIES([^)]*)\)", cm).group(1).split())
check(used <= deps, f"package.xml depends on the packages used {sorted(used)}")
check(used <= cm_deps, f"CMakeLists.txt DEPENDENCIES has the packages used {sorted(used)}")
sys.exit(fail)
PY
