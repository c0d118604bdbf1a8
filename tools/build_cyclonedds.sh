#!/usr/bin/env bash
# The secure middleware (`--rmw cyclonedds`, `--secure`): Debian's Cyclone DDS 0.10.2, built
# with the DDS Security plugins, and ROS 2 Jazzy's rmw_cyclonedds_cpp 2.2.2 (vendor/) built
# against the PyPI wheels. Called by tools/setup.sh with the venv active; idempotent (a stamp).
# A sourced ROS 2 Jazzy brings its own rmw_cyclonedds_cpp: nothing is built then.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
STAMPS=$ROOT/.venv/.stamps
PREFIX=$ROOT/install/rmw_cyclonedds_cpp
# librcl and rclpy of the wheels link librmw_fastrtps_cpp.so by name, so RMW_IMPLEMENTATION
# alone does not switch them: this directory, first on LD_LIBRARY_PATH, holds a
# librmw_fastrtps_cpp.so that is librmw_cyclonedds_cpp.so (swarm_processes.middleware_env).
SHIM=$PREFIX/lib/rmw_shim

if [[ "${ROS_DISTRO:-}" == "jazzy" ]]; then
  if ros2 pkg prefix rmw_cyclonedds_cpp >/dev/null 2>&1; then
    echo "setup: using the sourced ROS 2 Jazzy's rmw_cyclonedds_cpp"
  else
    echo "setup: the sourced ROS 2 Jazzy has no rmw_cyclonedds_cpp: everything runs on Fast DDS" \
         "(install ros-jazzy-rmw-cyclonedds-cpp for Cyclone DDS, the default, and --secure)" >&2
  fi
  exit 0
fi

if ! dpkg -s cyclonedds-dev >/dev/null 2>&1; then
  if [[ $(id -u) -ne 0 ]] && ! command -v sudo >/dev/null; then
    echo "setup: cyclonedds-dev (Debian) is missing and this user cannot install it: everything runs on" \
         "Fast DDS (\`apt-get install cyclonedds-dev\` as root, then make setup, for Cyclone DDS and --secure)" >&2
    exit 0
  fi
  echo "setup: apt-get install cyclonedds-dev (Cyclone DDS with DDS Security)"
  as_root() { if [[ $(id -u) -eq 0 ]]; then "$@"; else sudo "$@"; fi; }
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q cyclonedds-dev >/dev/null 2>&1 \
    || { as_root apt-get update -q >/dev/null && as_root env DEBIAN_FRONTEND=noninteractive \
           apt-get install -y -q cyclonedds-dev >/dev/null; }
fi

inputs=$(cd vendor && find rmw_cyclonedds-2.2.2 -type f -print0 | sort -z | xargs -0 sha256sum | sha256sum | cut -c1-16)
stamp="$inputs $(dpkg-query -W -f '${Version}' cyclonedds-dev)"
if [[ -f $SHIM/librmw_fastrtps_cpp.so && "$(cat "$STAMPS/cyclonedds" 2>/dev/null)" == "$stamp" ]]; then
  exit 0
fi

echo "setup: building rmw_cyclonedds_cpp 2.2.2 (vendor/, about a minute)"
# The tracetools CMake export names lttng-ust, which the wheel ships only under a hashed name.
LTTNG_DIR=$ROOT/build/lttng_link
mkdir -p "$LTTNG_DIR"
lttng=$(python -c "import glob, os, sys; print((glob.glob(os.path.join(sys.prefix, 'lib', 'python3*', 'site-packages', 'ros_tracetools.libs', 'liblttng-ust-*.so*')) + [''])[0])")
[[ -n $lttng ]] && ln -sf "$lttng" "$LTTNG_DIR/liblttng-ust.so"
set +e
# BUILD_TESTING off: the wheels have no ament_lint_auto; a colcon run of its own for that
# (vendor/COLCON_IGNORE keeps the workspace build and `colcon test` out of vendor/).
colcon --log-base log build --paths vendor/rmw_cyclonedds-2.2.2/rmw_cyclonedds_cpp \
  --event-handlers console_cohesion- status- \
  --cmake-args -DBUILD_TESTING=OFF -DCMAKE_BUILD_TYPE=Release \
    "-DCMAKE_SHARED_LINKER_FLAGS=-L$LTTNG_DIR -Wl,-rpath-link,$LTTNG_DIR" \
  2>&1 | grep -v -E "has no local_setup|doesn.t exist in the current|from the environment variable|^$"
rc=${PIPESTATUS[0]}
set -e
if [[ $rc -ne 0 ]]; then echo "setup: building rmw_cyclonedds_cpp failed (exit $rc), see log/latest_build" >&2; exit 1; fi
mkdir -p "$SHIM"
ln -sf ../librmw_cyclonedds_cpp.so "$SHIM/librmw_fastrtps_cpp.so"
echo "$stamp" > "$STAMPS/cyclonedds"
