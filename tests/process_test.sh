#!/usr/bin/env bash
# The process test: dmoc-sim, dmoc-planner and lcm-logger over real UDP multicast in a
# private network namespace (loopback only, ttl=0) for a few seconds of real time, flying
# a short hop in the canyon. The log must carry every channel at its rate, and every
# message must be valid (plans: the discrete dynamics to 1e-6).
# usage: tests/process_test.sh BIN_DIR MIN_PLAN_HZ [PLANNER_ARGS]   (exit 77: skipped)
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=$1 min_plan_hz=${2:-15} planner_args=${3:-}
cd "$top"
# shellcheck source=tests/namespace.sh
source tests/namespace.sh
dmoc_require_namespaces "process test"
out=$(mktemp -d /tmp/dmoc-process-test.XXXXXX)
trap 'rm -rf "$out"' EXIT
status=0
DMOC_BIN=$bin tools/scripts/flight --output "$out" --goal "10 6 3 0" --timeout 6 --settle 1 \
  --planner-args "$planner_args" || status=$?
if [[ $status -ne 0 && $status -ne 3 ]]; then  # 3: not arrived in time (allowed here)
  echo "process test: the flight failed ($status)" >&2
  cat "$out"/*.log >&2 || true
  exit 1
fi
"$bin/dmoc-log-check" "$out/flight.lcmlog" --vehicle config/vehicle/helicopter.yaml \
  --expect DMOC_STATE:80 --expect DMOC_PLAN:"$min_plan_hz" \
  --expect DMOC_PLANNER_STATUS:"$min_plan_hz"
grep -q '"undecodable_messages": 0' "$out/summary.json"
cat "$out/summary.json"
