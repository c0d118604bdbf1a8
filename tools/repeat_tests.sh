#!/usr/bin/env bash
# Run tests N times in a row, optionally under load, and stop at the first failure:
#   tools/repeat_tests.sh [-n 10] [--load] test/faults/test_rogue_neighbour.py ...
# --load keeps a CPU hog busy on every core for the whole run (a busy CI machine). Prints one
# line per run and a summary; exits non-zero on the first failing run (its output kept in
# log/repeat/<first test's name>/, so that two repeats can run at once).
set -o pipefail
cd "$(dirname "$0")/.."
runs=10 load=0 tests=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    -n) runs="$2"; shift 2 ;;
    --load) load=1; shift ;;
    *) tests+=("$1"); shift ;;
  esac
done
[[ ${#tests[@]} -gt 0 ]] || { echo "usage: $0 [-n N] [--load] TEST..." >&2; exit 2; }
source tools/env.sh
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
logs="log/repeat/$(basename "${tests[0]}" .py)"
mkdir -p "$logs"
hogs=()
stop_hogs() { for pid in "${hogs[@]}"; do kill "$pid" 2>/dev/null; done; }
trap stop_hogs EXIT
if [[ $load -eq 1 ]]; then
  for _ in $(seq "$(nproc)"); do python3 -c "while True: pass" & hogs+=($!); done
fi
for k in $(seq "$runs"); do
  start=$(date +%s)
  if python -m pytest -q -p no:cacheprovider "${tests[@]}" > "$logs/run_$k.log" 2>&1; then
    echo "repeat: run $k/$runs passed in $(( $(date +%s) - start )) s$([[ $load -eq 1 ]] && echo ' (under load)')"
  else
    echo "repeat: run $k/$runs FAILED after $(( $(date +%s) - start )) s; output in $logs/run_$k.log"
    tail -5 "$logs/run_$k.log"
    exit 1
  fi
done
echo "repeat: $runs of $runs passed: ${tests[*]}$([[ $load -eq 1 ]] && echo ' under load')"
