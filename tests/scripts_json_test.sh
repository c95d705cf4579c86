#!/usr/bin/env bash
# The scripts that write flight and stress summaries write valid JSON: tools/scripts/stress's
# series summary (with --realtime, with a run that left no summary, and with a run whose
# summary is truncated) and tools/scripts/flight's planner_cpu_percent added to a flight summary.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/run_1" "$work/run_2" "$work/run_3"
cat >"$work/run_1/summary.json" <<'JSON'
{
  "arrived": true,
  "tracking_error_max_m": 0.0092,
  "min_clearance": 0.5827,
  "replan_ms": {"p50": 1.342, "p99": 7.067, "max": 17.816},
  "fallback_plans": 6,
  "holding_s": 0.000,
  "end_game": {"arrival_delay_s": 0.12, "settle_delay_s": 0.68, "max_distance_at_equal_times_m": 0.24,
               "max_sink_m": 0.13, "max_heading_deviation_deg": 4.3}
}
JSON
echo done >"$work/run_1/outcome"
echo "timed out" >"$work/run_2/outcome"
echo '{"arrived": tr' >"$work/run_3/summary.json"
echo "error 1" >"$work/run_3/outcome"
"$top/tools/scripts/stress_summary.py" "$work" 3 --load "stress-ng --cpu 2" --realtime >/dev/null 2>&1
python3 - "$work/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["realtime_options"] is True, s
assert s["runs"] == 3 and s["arrived"] == 1 and s["missions_done"] == 1, s
first, second, third = s["flights"]
assert first["replan_ms"] == {"p50": 1.342, "p99": 7.067, "max": 17.816}, first
assert first["fallbacks"] == 6 and first["min_clearance_m"] == 0.5827, first
assert first["end_game"]["settle_delay_s"] == 0.68 and first["end_game"]["max_sink_m"] == 0.13, first
assert second == {"run": 2, "mission": "timed out", "arrived": False}, second
assert third["mission"] == "error 1" and third["arrived"] is False, third
PY
grep -q "| 2 | timed out | no summary |" "$work/table.md"
grep -q "| 0.120 / 0.680 / 0.240 / 0.130 / 4.300 |" "$work/table.md"
"$top/tools/scripts/stress_summary.py" "$work" 1 >/dev/null 2>&1
python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['realtime_options'] is False" \
  "$work/summary.json"

"$top/tools/scripts/json_set.py" "$work/run_1/summary.json" planner_cpu_percent 7.3
"$top/tools/scripts/json_set.py" "$work/run_1/summary.json" planner_cpu_percent null
"$top/tools/scripts/json_set.py" "$work/run_1/summary.json" planner_cpu_percent 9.5
python3 - "$work/run_1/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["planner_cpu_percent"] == 9.5 and s["arrived"] is True, s
assert list(s)[-1] == "planner_cpu_percent" and len(s) == 8, s
PY
grep -q '^  "replan_ms": {"p50": 1.342, "p99": 7.067, "max": 17.816},$' "$work/run_1/summary.json"
if "$top/tools/scripts/json_set.py" "$work/run_1/summary.json" planner_cpu_percent "7%" 2>/dev/null; then
  echo "json_set.py took a value that is not a number" >&2
  exit 1
fi
echo "scripts_json_test: ok"
