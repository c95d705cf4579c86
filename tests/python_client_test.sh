#!/usr/bin/env bash
# The Python client (tools/scripts/goal_client.py, PyPI's lcm) against a live dmoc-planner and
# dmoc-sim over udpm in a private network namespace: it sends a goal and receives plans.
# usage: tests/python_client_test.sh BIN_DIR [PLANNER_ARGS]        (exit 77: skipped)
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=$1 planner_args=${2:-}
python="$top/build/python-venv/bin/python"
if [[ -z "${DMOC_IN_NAMESPACE:-}" ]] && { [[ ! -x "$python" ]] || ! "$python" -c "import lcm" 2>/dev/null; }; then
  echo "python client test: no PyPI lcm (tools/scripts/setup installs it); skipped" >&2
  exit 77
fi
# shellcheck source=tests/namespace.sh
source "$top/tests/namespace.sh"
dmoc_enter_namespace "$@"
cd "$top"
# shellcheck disable=SC2086
"$bin/dmoc-planner" --lcm-url "$url" --config config/scenarios/canyon.yaml $planner_args \
  >"$out/planner.log" 2>&1 &
pids+=($!)
for _ in $(seq 600); do grep -q ready "$out/planner.log" && break; sleep 0.1; done
"$bin/dmoc-sim" --lcm-url "$url" --config config/sim/default.yaml >"$out/sim.log" 2>&1 &
pids+=($!)
DMOC_LCM_PYTHON_PATH="$(dirname "$bin")/lcmtypes/python" \
  "$python" tools/scripts/goal_client.py 10 6 3 0 --lcm-url "$url" --id 4 --count 5 --timeout 30 \
  | tee "$out/client.log" || { cat "$out/planner.log" >&2; exit 1; }
grep -q "goal 4" "$out/client.log"
[[ $(grep -c "^plan " "$out/client.log") -ge 5 ]]
