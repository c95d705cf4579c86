#!/usr/bin/env bash
# The restart test, over udpm in a private network namespace, in real time:
#  1. the planner is killed (SIGKILL) mid-flight through the canyon; the vehicle holds on
#     its own; the planner is restarted (the map read from its cache) and, with the goal
#     the mission resends, plans again from the vehicle's current state: it arrives;
#  2. the simulator is killed and restarted (the vehicle is back at its start, a jump of
#     ~120 m): the planner notices and replans from the new state; a second goal arrives.
# Every message in the log must be valid. The time from the restart to the first plan is
# printed (a measurement, not asserted: these machines are noisy).
# usage: tests/restart_test.sh BIN_DIR   (exit 77: no network namespaces)
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=$(cd "$1" && pwd)
cd "$top"
source tests/namespace.sh
dmoc_enter_namespace "$@"

now_us() { date +%s%6N; }
wait_for() {  # wait_for FILE PATTERN SECONDS
  for _ in $(seq $(($3 * 10))); do
    grep -q "$2" "$1" 2>/dev/null && return 0
    sleep 0.1
  done
  echo "restart test: '$2' not in $1 after $3 s" >&2
  cat "$out"/*.log >&2 || true
  exit 1
}
start_planner() {  # start_planner LOG
  # No --map-cache: the default cache (under XDG_CACHE_HOME, here in the test's folder).
  XDG_CACHE_HOME="$out/cache" "$bin/dmoc-planner" --lcm-url "$url" \
    --config config/scenarios/canyon.yaml --log-level info >"$1" 2>&1 &
  planner=$!
  pids+=("$planner")
  wait_for "$1" "ready" 60
}
start_sim() {  # start_sim LOG
  "$bin/dmoc-sim" --lcm-url "$url" --config config/sim/default.yaml >"$1" 2>&1 &
  sim=$!
  pids+=("$sim")
}

lcm-logger --lcm-url="$url&recv_buf_size=4194304" --quiet -f "$out/flight.lcmlog" \
  >"$out/logger.log" 2>&1 &
pids+=($!)
start_planner "$out/planner1.log"  # builds the map and writes the cache
start_sim "$out/sim1.log"
"$bin/dmoc-mission" --lcm-url "$url" --timeout 60 --settle 2 --id 1 120 0 3 0 \
  >"$out/mission1.log" 2>&1 &
mission=$!
sleep 6  # in flight
{ kill -KILL "$planner" && wait "$planner"; } 2>/dev/null || true
killed=$(now_us)
sleep "${DMOC_OUTAGE:-1}"
restarted=$(now_us)
start_planner "$out/planner2.log"
grep -q "map read from the cache" "$out/planner2.log" || { echo "restart test: the map was not read from the cache" >&2; exit 1; }
wait "$mission" || { echo "restart test: the first goal was not reached after the planner's restart" >&2; cat "$out"/*.log >&2; exit 1; }

# 2. The simulator restarts at its start; the planner follows the jump.
{ kill -KILL "$sim" && wait "$sim"; } 2>/dev/null || true
sleep 0.5
start_sim "$out/sim2.log"
"$bin/dmoc-mission" --lcm-url "$url" --timeout 60 --settle 2 --id 2 --goal-after 1 60 0 3 0 \
  >"$out/mission2.log" 2>&1 || { echo "restart test: the second goal was not reached after the simulator's restart" >&2; cat "$out"/*.log >&2; exit 1; }
grep -q "far from the plan" "$out/planner2.log" || { echo "restart test: the planner did not notice the jump" >&2; cat "$out/planner2.log" >&2; exit 1; }

kill -INT "${pids[@]}" 2>/dev/null || true
wait 2>/dev/null || true
pids=()
"$bin/dmoc-log-check" "$out/flight.lcmlog" --vehicle config/vehicle/helicopter.yaml
"$bin/dmoc-flight-report" "$out/flight.lcmlog" config/scenarios/canyon.yaml 60,0,3 \
  "$out/summary.json" >/dev/null
to=$(sed -n 's/.*"to_utime": \([0-9]*\).*/\1/p' "$out/summary.json")
holding=$(sed -n 's/.*"holding_s": \([0-9.]*\).*/\1/p' "$out/summary.json")
echo "restart test: planner down $(( (restarted - killed) / 1000 )) ms; first plan" \
  "$(( (to - restarted) / 1000 )) ms after the restart; the vehicle held for $(printf %.2f "$holding") s"
