# Source me: the workspace environment (the venv, the ament prefix, the install overlay).
_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$_root/.venv/bin/activate"
if [[ "${ROS_DISTRO:-}" != "jazzy" ]]; then
  export AMENT_PREFIX_PATH="$VIRTUAL_ENV" CMAKE_PREFIX_PATH="$VIRTUAL_ENV"
fi
# shellcheck disable=SC1091
source "$_root/install/setup.bash"
export SWARM_ROOT="$_root"
export SWARM_SHARED="${SWARM_SHARED:-$(cd "$_root/.." && pwd)/shared}"
unset _root
