#!/usr/bin/env bash
# dmoc-solve --json writes valid JSON whatever the scenario's name holds (quotes,
# backslashes, newlines, non-ASCII): scenario A renamed so, solved, the file parsed; it
# carries the plan's continuous-time defect.
# usage: tests/solve_json_test.sh BIN_DIR
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=$1
out=$(mktemp -d /tmp/dmoc-solve-json.XXXXXX)
trap 'rm -rf "$out"' EXIT
sed -e 's|^  name: .*|  name: "a \\"quoted\\" \\\\ name\\nwith a newline, ü"|' \
    -e "s|vehicle: ../vehicle/helicopter.yaml|vehicle: $top/config/vehicle/helicopter.yaml|" \
    "$top/config/scenarios/a_reach.yaml" >"$out/scenario.yaml"
grep -q 'quoted' "$out/scenario.yaml"
"$bin/dmoc-solve" "$out/scenario.yaml" --quiet --json "$out/solve.json" >/dev/null
python3 - "$out/solve.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["scenario"] == 'a "quoted" \\ name\nwith a newline, ü', d["scenario"]
assert d["status"] == "converged", d["status"]
assert len(d["trajectory"]) == d["N"] + 1
# The continuous-time defect: scenario A at N = 16 (h ~ 0.2 s) flies 3.9 cm and 25 deg off
# its plan in its worst segment, above the 2 deg tolerance.
defect = d["max_defect"]
assert 0.01 < defect["position_m"] < 0.1 and 10 < defect["attitude_deg"] < 40, defect
assert defect["within_tolerance"] is False and 0 <= defect["segment"] < d["N"], defect
print("valid JSON:", repr(d["scenario"]))
PY
# --max-iterations caps the solve: stopped at exactly 3, and said so (exit 1: not converged).
rc=0
"$bin/dmoc-solve" "$out/scenario.yaml" --quiet --max-iterations 3 --json "$out/capped.json" >/dev/null || rc=$?
[[ $rc -eq 1 ]] || { echo "dmoc-solve --max-iterations 3 exited $rc, not 1" >&2; exit 1; }
python3 - "$out/capped.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["status"] == "iteration_limit" and d["iterations"] == 3, (d["status"], d["iterations"])
print("capped at", d["iterations"], "iterations")
PY
