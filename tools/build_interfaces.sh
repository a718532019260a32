#!/usr/bin/env bash
# Build ROS 2 interface packages (ament_cmake + rosidl_generate_interfaces) with colcon against
# the ROS 2 wheels from PyPI (ros-rclpy 9.1.2 / ros-std-msgs 5.5.1 ..., a ROS 2 Kilted build),
# without a ROS install.
#
#   build_interfaces.sh VENV_DIR SRC_DIR OUT_PREFIX [extra colcon build args...]
#
# VENV_DIR   a venv with the pinned wheels installed (requirements-interfaces.txt); the venv
#            prefix itself is the ROS "underlay": VENV_DIR/share/<pkg>/cmake/<pkg>Config.cmake,
#            VENV_DIR/lib/lib*.so, VENV_DIR/share/ament_index.
# SRC_DIR    folder searched for packages (e.g. interfaces/ with p15035_msgs/ and px4_msgs/).
# OUT_PREFIX install prefix (colcon --merge-install). It gets
#              lib/lib<pkg>__rosidl_*.so
#              lib/python3.X/site-packages/<pkg>/        (the Python messages)
#              share/<pkg>/, share/ament_index/
#              env.sh                                     (exports for consumers, see below)
#            The build tree and colcon logs go to ${BUILD_DIR:-OUT_PREFIX.build}.
#
# Consumers: `. OUT_PREFIX/env.sh` (or export the same variables in a Makefile/launcher) before
# starting python: LD_LIBRARY_PATH must be set when the process starts.
#
# Needs on the machine: cmake >= 3.19 (3.25 here), a C and C++ compiler, make, and the
# headers of the venv's Python (pyenv's CPython has them; Debian python3 needs python3-dev).
set -euo pipefail

if [ $# -lt 3 ]; then
  echo "usage: $0 VENV_DIR SRC_DIR OUT_PREFIX [colcon build args...]" >&2
  exit 2
fi
abspath() { mkdir -p "$1" && (cd "$1" && pwd -P); }
VENV=$(cd "$1" && pwd -P)
SRC=$(cd "$2" && pwd -P)
OUT=$(abspath "$3")
shift 3
BUILD=$(abspath "${BUILD_DIR:-${OUT%/}.build}")

PY="$VENV/bin/python"
[ -x "$PY" ] || { echo "error: no $PY" >&2; exit 1; }
[ -x "$VENV/bin/colcon" ] || { echo "error: no colcon in $VENV (pip install colcon-core colcon-ros)" >&2; exit 1; }
for pkg in ament_cmake rosidl_default_generators rosidl_core_generators \
           ament_cmake_include_directories ament_cmake_ros_core; do
  [ -f "$VENV/share/$pkg/cmake/${pkg}Config.cmake" ] || {
    echo "error: $VENV/share/$pkg/cmake/${pkg}Config.cmake missing: install the pinned wheels" \
         "(ros-${pkg//_/-})" >&2
    exit 1
  }
done
PYVER=$("$PY" -c 'import sys; print("%d.%d" % sys.version_info[:2])')

# The wheels' exported <pkg>__rosidl_generator_py targets name the include directories of the
# machine that built them (/opt/python/cp311-cp311/...), which fails CMake's generate step;
# this file, injected with CMAKE_PROJECT_INCLUDE, points them at this venv's Python and NumPy.
FIXUP="$BUILD/pypi_ros_fixups.cmake"
cat > "$FIXUP" <<'EOF'
function(_pypi_ros_fix_imported_includes)
  if(NOT Python3_INCLUDE_DIRS OR NOT Python3_NumPy_INCLUDE_DIRS)
    find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
  endif()
  get_directory_property(_targets DIRECTORY "${CMAKE_SOURCE_DIR}" IMPORTED_TARGETS)
  foreach(_t IN LISTS _targets)
    get_target_property(_inc ${_t} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _inc)
      continue()
    endif()
    set(_new "")
    set(_changed FALSE)
    foreach(_d IN LISTS _inc)
      if(_d MATCHES "^/opt/python/cp[0-9]+-cp[0-9]+/include/")
        list(APPEND _new ${Python3_INCLUDE_DIRS})
        set(_changed TRUE)
      elseif(_d MATCHES "^/opt/python/cp[0-9]+-cp[0-9]+/.*numpy/_core/include$")
        list(APPEND _new ${Python3_NumPy_INCLUDE_DIRS})
        set(_changed TRUE)
      else()
        list(APPEND _new "${_d}")
      endif()
    endforeach()
    if(_changed)
      list(REMOVE_DUPLICATES _new)
      set_target_properties(${_t} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_new}")
    endif()
  endforeach()
endfunction()
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL _pypi_ros_fix_imported_includes)
endif()
EOF

# Only the venv is the underlay: drop whatever ROS environment the caller has.
unset PYTHONPATH COLCON_PREFIX_PATH ROS_DISTRO ROS_VERSION AMENT_CURRENT_PREFIX
export AMENT_PREFIX_PATH="$VENV"
export CMAKE_PREFIX_PATH="$VENV"
export PATH="$VENV/bin:$PATH"
export COLCON_HOME="$BUILD/colcon_home"   # no user defaults/mixins
mkdir -p "$COLCON_HOME"

# A build tree made for other sources (a venv copied from another checkout) makes CMake
# stop ("CMakeCache.txt directory ... is different"): start that package's build afresh.
for cache in "$BUILD"/build/*/CMakeCache.txt; do
  [ -f "$cache" ] || continue
  pkg=$(basename "$(dirname "$cache")")
  grep -qxF "CMAKE_HOME_DIRECTORY:INTERNAL=$SRC/$pkg" "$cache" || rm -rf "$(dirname "$cache")"
done

start=$(date +%s)
"$VENV/bin/colcon" --log-base "$BUILD/log" build \
  --base-paths "$SRC" \
  --build-base "$BUILD/build" \
  --install-base "$OUT" \
  --merge-install \
  --cmake-args \
    -DBUILD_TESTING=OFF \
    -DCMAKE_BUILD_TYPE=Release \
    -DPython3_EXECUTABLE="$PY" \
    -DPython3_FIND_VIRTUALENV=ONLY \
    -DCMAKE_PROJECT_INCLUDE="$FIXUP" \
  "$@"
end=$(date +%s)

cat > "$OUT/env.sh" <<EOF
# Generated by build_interfaces.sh: environment for processes that import the interfaces
# built into $OUT (messages of: $(ls "$OUT/share/colcon-core/packages" | tr '\n' ' ')).
# Source it before starting python (LD_LIBRARY_PATH is read when the process starts).
export AMENT_PREFIX_PATH="$OUT:$VENV\${AMENT_PREFIX_PATH:+:\$AMENT_PREFIX_PATH}"
export PYTHONPATH="$OUT/lib/python$PYVER/site-packages\${PYTHONPATH:+:\$PYTHONPATH}"
export LD_LIBRARY_PATH="$OUT/lib\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH}"
EOF
echo "build_interfaces.sh: built into $OUT in $((end - start)) s; consumers: . $OUT/env.sh"
