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
# The documentation: every page and link there, the reference pages generated from the code.
NO_MKDOCS_2_WARNING=1 mkdocs build --strict -q -d log/site || status=1
# The package tests run one package at a time beside the system tests: those mostly wait on
# their graphs (about 0.7 of a core on this 2-core VM), so the two together take little longer
# than the system tests alone. Each graph test leases a ROS domain of its own. The package
# tests' output is shown when both are done, in one piece.
mkdir -p log
colcon --log-base log test --parallel-workers 1 --event-handlers console_direct- console_cohesion+ \
  --pytest-args -q -p no:cacheprovider > log/colcon_test.txt 2>&1 &
package_tests=$!
trap 'kill $package_tests 2>/dev/null' EXIT
# the two-host tests (network namespaces, root) and the soak run in `make test-faults` only
SWARM_FUZZ_SCALE=${SWARM_FUZZ_SCALE:-0.2} python -m pytest -q -p no:cacheprovider --durations=12 \
  -m "not netns and not long" test/ || status=1
wait $package_tests || status=1
echo "--- colcon test (the packages' own tests) ---"
cat log/colcon_test.txt
colcon test-result --verbose --test-result-base build || status=1
exit $status
