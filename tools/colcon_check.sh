#!/usr/bin/env bash
# colcon check, as a ROS user runs it: in a temporary workspace holding a copy of this repo
# (`git archive HEAD` plus uncommitted changes in a git checkout, a plain copy otherwise:
# no .git needed), `colcon list` must show p15035_autopilot as ros.ament_python, `colcon
# build` must install the node executables under lib/p15035_autopilot, the launch and
# config files and the ament index entry, and `source install/setup.bash` must work and
# find the package. With --test, `colcon test` then runs the test suite against the
# install (executables found through the ament index) and must pass.
# Usage: tools/colcon_check.sh [VENV] [--test [PYTEST ARGS...]]
#   VENV: a venv with colcon-core, colcon-ros, colcon-python-setup-py, colcon-bash,
#   colcon-test-result and ros-ament-package (default .venv)
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
venv_arg="${1:-$repo/.venv}"
[ "$#" -gt 0 ] && shift
venv="$(cd "$venv_arg" && pwd)"  # absolute: the script cds into a temp workspace
run_tests=0
if [ "${1:-}" = "--test" ]; then run_tests=1; shift; fi
export PATH="$venv/bin:$PATH"
ws="$(mktemp -d)"
trap 'rm -rf "$ws"' EXIT
src="$ws/src/p15035_autopilot"
mkdir -p "$src"
if git -C "$repo" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  # Tracked and new (not ignored) files as they are now: no .venv, build output, recordings.
  (cd "$repo" && git ls-files -z -co --exclude-standard \
     | xargs -0 -I{} sh -c 'test -e "{}" && echo "{}"' | tar -cf - -T -) | tar -xf - -C "$src"
else
  (cd "$repo" && tar -cf - --exclude=./.venv --exclude=./build --exclude=./install \
     --exclude=./log --exclude=./out --exclude='*.egg-info' --exclude=__pycache__ .) \
    | tar -xf - -C "$src"
fi
cd "$ws"
list="$(colcon list)"
echo "colcon list: $list"
grep -Eq '^p15035_autopilot[[:space:]].*\(ros\.ament_python\)' <<<"$list" \
  || { echo "FAIL: p15035_autopilot is not listed as ros.ament_python" >&2; exit 1; }
colcon build --event-handlers console_direct- >"$ws/build.log" 2>&1 \
  || { cat "$ws/build.log" >&2; echo "FAIL: colcon build" >&2; exit 1; }
prefix="$ws/install/p15035_autopilot"
for f in lib/p15035_autopilot/controller lib/p15035_autopilot/plant_sim \
         lib/p15035_autopilot/reference lib/p15035_autopilot/recorder \
         lib/p15035_autopilot/live_view lib/p15035_autopilot/mavlink_bridge \
         lib/p15035_autopilot/px4_bridge \
         share/ament_index/resource_index/packages/p15035_autopilot \
         share/p15035_autopilot/package.xml share/p15035_autopilot/config/controller.yaml \
         share/p15035_autopilot/config/foxglove_layout.json \
         share/p15035_autopilot/launch/closed_loop.launch.py \
         share/p15035_autopilot/launch/mavlink_bridge.launch.py; do
  test -e "$prefix/$f" || { echo "FAIL: missing install/p15035_autopilot/$f" >&2; exit 1; }
  echo "ok: install/p15035_autopilot/$f"
done
test -f "$ws/install/setup.bash" || { echo "FAIL: no install/setup.bash (colcon-bash)" >&2; exit 1; }
# shellcheck disable=SC1091
found="$(bash -c "source '$ws/install/setup.bash' && python3 -c \"
from ament_index_python.packages import get_package_prefix
print(get_package_prefix('p15035_autopilot'))\"" 2>&1)" \
  || { echo "FAIL: after source install/setup.bash: $found" >&2; exit 1; }
[ "$found" = "$prefix" ] || { echo "FAIL: ament index gives '$found', not $prefix" >&2; exit 1; }
echo "ok: source install/setup.bash; ament index prefix $found"
if [ "$run_tests" = 1 ]; then
  pytest_args=("$@")
  colcon test --event-handlers console_direct- --return-code-on-test-failure \
    ${pytest_args[@]:+--pytest-args "${pytest_args[@]}"} >"$ws/test.log" 2>&1 \
    || { tail -60 "$ws/test.log" >&2; colcon test-result --verbose >&2 || true
         echo "FAIL: colcon test" >&2; exit 1; }
  # console_direct- keeps pytest's own lines out of test.log: the summary comes from
  # colcon test-result (the JUnit files of build/), which exits 1 on a failure too.
  grep -E 'Finished <<<' "$ws/test.log" || true
  summary="$(colcon test-result)" || { echo "$summary" >&2; echo "FAIL: colcon test-result" >&2; exit 1; }
  echo "$summary" | tail -1
  echo "ok: colcon test"
fi
echo "colcon check passed"
