#!/usr/bin/env bash
# Every test: colcon test (each package's own tests), then the system tests in test/.
# Exits non-zero on any failure or error.
set -o pipefail
cd "$(dirname "$0")/.."
source tools/env.sh
# Isolation: the tests pick their own ROS_DOMAIN_ID per graph; discovery stays on loopback.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
status=0
# The linter, configured once for the workspace (ruff.toml).
ruff check . || status=1
# two packages at a time, one a core: each graph test leases a domain of its own
colcon --log-base log test --parallel-workers 2 --event-handlers console_direct- console_cohesion+ \
  --pytest-args -q -p no:cacheprovider || status=1
colcon test-result --verbose --test-result-base build || status=1
# the two-host tests (network namespaces, root) and the soak run in `make test-faults` only
SWARM_FUZZ_SCALE=${SWARM_FUZZ_SCALE:-0.2} python -m pytest -q -p no:cacheprovider -m "not netns and not long" test/ || status=1
exit $status
