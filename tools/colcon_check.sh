#!/usr/bin/env bash
# colcon check: in a temporary workspace holding a copy of this repo, `colcon list` must
# show p15035_autopilot as ros.ament_python and `colcon build` must install the node
# executables under lib/p15035_autopilot and the ament index entry.
# Usage: tools/colcon_check.sh [VENV]   (a venv with colcon-core, colcon-ros,
# colcon-python-setup-py and ros-ament-package; default .venv)
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
venv="$(cd "${1:-$repo/.venv}" && pwd)"  # absolute: the script cds into a temp workspace
export PATH="$venv/bin:$PATH"
ws="$(mktemp -d)"
trap 'rm -rf "$ws"' EXIT
mkdir -p "$ws/src/p15035_autopilot"
# Tracked and new (not ignored) files only: no .venv, build output or recordings.
(cd "$repo" && git ls-files -z -co --exclude-standard | xargs -0 -I{} sh -c 'test -e "{}" && echo "{}"' \
  | tar -cf - -T -) | tar -xf - -C "$ws/src/p15035_autopilot"
cd "$ws"
list="$(colcon list)"
echo "colcon list: $list"
grep -Eq '^p15035_autopilot[[:space:]].*\(ros\.ament_python\)' <<<"$list" \
  || { echo "FAIL: p15035_autopilot is not listed as ros.ament_python" >&2; exit 1; }
colcon build --event-handlers console_direct- >"$ws/build.log" 2>&1 \
  || { cat "$ws/build.log" >&2; echo "FAIL: colcon build" >&2; exit 1; }
prefix="$ws/install/p15035_autopilot"
for f in lib/p15035_autopilot/controller lib/p15035_autopilot/plant_sim \
         lib/p15035_autopilot/reference \
         share/ament_index/resource_index/packages/p15035_autopilot \
         share/p15035_autopilot/package.xml share/p15035_autopilot/config/controller.yaml \
         share/p15035_autopilot/launch/closed_loop.launch.py; do
  test -e "$prefix/$f" || { echo "FAIL: missing install/p15035_autopilot/$f" >&2; exit 1; }
  echo "ok: install/p15035_autopilot/$f"
done
echo "colcon check passed"
