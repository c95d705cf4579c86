#!/usr/bin/env bash
# Crafted LCM datagrams against live dmoc processes over udpm, in a private network
# namespace (loopback only, ttl=0): the fragment offset of lcm-proj/lcm#628 and other
# broken framings, 10^4 of them, while dmoc-planner and dmoc-sim run. Both must live, the
# planner must count the refusals, and afterwards it must still publish valid plans at
# its rate (checked with lcm-logger, started only after the burst: it is liblcm's own
# receive path, which the burst would crash).
# usage: tests/hostile_datagrams_test.sh BIN_DIR MIN_PLAN_HZ [PLANNER_ARGS]  (exit 77: skipped)
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=$1 min_plan_hz=${2:-15} planner_args=${3:-}
cd "$top"
# shellcheck source=tests/namespace.sh
source "$top/tests/namespace.sh"
dmoc_enter_namespace "$@"
# shellcheck disable=SC2086
"$bin/dmoc-planner" --lcm-url "$url" $planner_args >"$out/planner.log" 2>&1 &
planner=$!
pids+=("$planner")
for _ in $(seq 600); do grep -q ready "$out/planner.log" && break; sleep 0.1; done
"$bin/dmoc-sim" --lcm-url "$url" >"$out/sim.log" 2>&1 &
sim=$!
pids+=("$sim")
sleep 2
python3 tools/scripts/hostile_datagrams.py --count 10000
sleep 1
for name in planner sim; do
  pid=${!name}
  if ! kill -0 "$pid" 2>/dev/null; then
    echo "hostile datagrams test: dmoc-$name died" >&2
    cat "$out/$name.log" >&2
    exit 1
  fi
done
lcm-logger --lcm-url="$url" --quiet -f "$out/after.lcmlog" >"$out/logger.log" 2>&1 &
logger=$!
sleep 3
kill -INT "$logger"
wait "$logger" || true
"$bin/dmoc-log-check" "$out/after.lcmlog" --vehicle config/vehicle/helicopter.yaml \
  --expect DMOC_PLAN:"$min_plan_hz" --expect DMOC_PLANNER_STATUS:"$min_plan_hz"
kill -INT "$planner"
wait "$planner"
refused=$(sed -n 's/.*; \([0-9]*\) datagrams refused.*/\1/p' "$out/planner.log")
echo "hostile datagrams test: planner refused ${refused:-0} datagrams and kept planning"
[[ -n "$refused" && "$refused" -ge 5000 ]] || { cat "$out/planner.log" >&2; exit 1; }
