#!/usr/bin/env bash
# dmoc-solve --json writes valid JSON whatever the scenario's name holds (quotes,
# backslashes, newlines, non-ASCII): scenario A renamed so, solved, the file parsed; it
# carries the plan's continuous-time defect, and a plan above the defect tolerance is refined.
# usage: tests/solve_json_test.sh BIN_DIR
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=$1
out=$(mktemp -d /tmp/dmoc-solve-json.XXXXXX)
trap 'rm -rf "$out"' EXIT
sed -e 's|^  name: .*|  name: "a \\"quoted\\" \\\\ name\\nwith a newline, ü"|' \
    -e "s|vehicle: ../vehicle/helicopter_paper.yaml|vehicle: $top/config/vehicle/helicopter_paper.yaml|" \
    "$top/config/scenarios/a_reach.yaml" >"$out/scenario.yaml"
grep -q 'quoted' "$out/scenario.yaml"
"$bin/dmoc-solve" "$out/scenario.yaml" --quiet --json "$out/solve.json" >/dev/null
python3 - "$out/solve.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["scenario"] == 'a "quoted" \\ name\nwith a newline, ü', d["scenario"]
assert d["status"] == "converged", d["status"]
assert len(d["trajectory"]) == d["N"] + 1
# The continuous-time defect: scenario A at N = 16 (h ~ 0.19 s) flies 2.8 cm and 26 deg off
# its plan in its worst segment, above the 2 deg tolerance; refined to N = 32 (4.8 deg),
# then N = 64 (0.74 deg), which is within it.
assert d["refined_from_N"] == [16, 32] and d["N"] == 64, (d["refined_from_N"], d["N"])
defect = d["max_defect"]
assert defect["within_tolerance"] is True and defect["attitude_deg"] < 2.0, defect
assert d["end_conditions"] == "exact", d["end_conditions"]
assert d["transcription"] == "cayley_dmoc", d["transcription"]
print("valid JSON:", repr(d["scenario"]))
PY
# The same scenario by trapezoidal collocation: its own N = 16 plan is refined too (12.8
# deg at N = 16, 2.01 at 32), to an optimum within 0.1 % of DMOC's.
"$bin/dmoc-solve" "$out/scenario.yaml" --quiet --transcription trapezoidal --json "$out/trapezoidal.json" >/dev/null
python3 - "$out/solve.json" "$out/trapezoidal.json" <<'PY'
import json, sys
dmoc, collocation = (json.load(open(p)) for p in sys.argv[1:])
assert collocation["transcription"] == "trapezoidal", collocation["transcription"]
assert collocation["status"] == "converged", collocation["status"]
assert collocation["refined_from_N"] == [16, 32] and collocation["N"] == 64, collocation["refined_from_N"]
assert abs(collocation["cost"] - dmoc["cost"]) < 1e-3 * dmoc["cost"], (collocation["cost"], dmoc["cost"])
print("trapezoidal:", collocation["cost"], "against", dmoc["cost"])
PY
# Without refinement the N = 16 plan is never reported as converged: exit 1.
rc=0
"$bin/dmoc-solve" "$out/scenario.yaml" --quiet --refinements 0 --json "$out/coarse.json" >/dev/null || rc=$?
[[ $rc -eq 1 ]] || { echo "dmoc-solve --refinements 0 exited $rc, not 1" >&2; exit 1; }
python3 - "$out/coarse.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["status"] == "defect_above_tolerance" and d["N"] == 16, (d["status"], d["N"])
defect = d["max_defect"]
assert 0.01 < defect["position_m"] < 0.1 and 10 < defect["attitude_deg"] < 40, defect
assert defect["within_tolerance"] is False and 0 <= defect["segment"] < d["N"], defect
print("N = 16 unrefined:", d["status"])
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
