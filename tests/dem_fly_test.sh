#!/usr/bin/env bash
# tools/dmoc fly over a procedural DEM written as ESRI ASCII (dmoc-terrain --ridges
# --asc-output): every refusal names its cause before anything is built, and a 1.13 km
# diagonal flight over three ridges, run from another directory, plans in a distance field
# turned along it (the guide's route, exactly clear; from the straight line it fails) and
# arrives in lockstep over LCM; so does the same flight over the ridges at 10 m posts.
# usage: tests/dem_fly_test.sh BIN_DIR
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=$1
out=$(mktemp -d /tmp/dmoc-dem-fly.XXXXXX)
trap 'rm -rf "$out"' EXIT
"$bin/dmoc-terrain" --ridges --ridges-length 1000 --ridges-width 1000 --ridges-count 3 \
  --ridges-seed 7 --resolution 2 --asc-output "$out/ridges.asc" >/dev/null

# Refusals, each with its cause (exit 1, nothing written).
refused() {  # expected-text, then the arguments
  local expected=$1
  shift
  if "$bin/dmoc-dem-scenario" --dem "$out/ridges.asc" --output "$out/refused.yaml" "$@" \
    2>"$out/stderr"; then
    echo "FAIL: accepted $*" >&2
    exit 1
  fi
  grep -q "$expected" "$out/stderr" || { echo "FAIL: '$*' said: $(cat "$out/stderr")" >&2; exit 1; }
  [[ ! -e "$out/refused.yaml" ]] || { echo "FAIL: '$*' wrote a scenario" >&2; exit 1; }
}
refused "the goal (1400.0, 0.0) is off the DEM, which spans x \[0.0, 1000.0\], y \[-500.0, 500.0\]" \
  --from 20,0 --to 1400,0
refused "the start (20.0, 0.0, -50.0) is inside the terrain: the ground there is at" \
  --from 20,0,-50 --to 600,0
refused "too large for the memory budget" --from 20,0 --to 600,0 --resolution 0.1
refused "too long for one plan" --from 20,-480 --to 990,480 --speed-max 10
# A DEM with one absurd height (1e30 m): over the budget, the heights named.
python3 -c "
print('ncols 50\nnrows 50\nxllcorner 0\nyllcorner 0\ncellsize 2')
for r in range(50):
    print(' '.join('1e30' if r == c == 10 else '1.0' for c in range(50)))" >"$out/spike.asc"
if "$bin/dmoc-dem-scenario" --dem "$out/spike.asc" --from 10,10 --to 80,80 \
  --output "$out/refused.yaml" 2>"$out/stderr"; then
  echo "FAIL: accepted a 1e30 m spike" >&2
  exit 1
fi
grep -q "too large for the memory budget: .* heights 1 to 1e+30 m" "$out/stderr" ||
  { echo "FAIL: the spike said: $(cat "$out/stderr")" >&2; exit 1; }
# Without --resolution, a budget too small for the DEM's cells is met at a coarser one.
"$bin/dmoc-dem-scenario" --dem "$out/ridges.asc" --output "$out/coarse.yaml" --from 20,0 \
  --to 600,0 --memory-budget 0.02 2>"$out/stderr" >/dev/null
grep -q "using 4.00 m" "$out/stderr" || { echo "FAIL: $(cat "$out/stderr")" >&2; exit 1; }
grep -q "resolution: 4.000" "$out/coarse.yaml"

# The flight, from another directory with relative paths.
mkdir -p "$out/elsewhere"
cp "$out/ridges.asc" "$out/elsewhere/my.asc"
(cd "$out/elsewhere" && "$top/tools/dmoc" fly --dem my.asc --from 100,-400 --to 900,400 \
  --resolution 2 --output flight --lockstep >"$out/fly.log" 2>&1) || {
  echo "FAIL: tools/dmoc fly"; tail -30 "$out/fly.log"; exit 1; }
python3 - "$out/elsewhere/flight" <<'PY'
import json, os, sys
d = sys.argv[1]
plan = json.load(open(os.path.join(d, "plan.json")))
assert plan["status"] == "converged", plan["status"]
assert plan["clearance_ok"] is True and plan["min_clearance"] >= 0.5, plan["min_clearance"]
summary = json.load(open(os.path.join(d, "summary.json")))
assert summary["arrived"] is True, summary
assert summary["min_clearance"] > 0.4, summary["min_clearance"]
for figure in ("flight_views.png", "dem_flight_3d.png"):
    assert os.path.getsize(os.path.join(d, figure)) > 10000, figure
print("flew %.0f s, min clearance %.2f m, %d of %d replans fell back" % (
    summary["arrival_time_s"], summary["min_clearance"], summary["fallback_plans"],
    summary["replans"]))
PY
grep -q "^guide          routed" "$out/fly.log" || { echo "FAIL: no guide route"; exit 1; }
# At --resolution 2 (the default, 1 m, is flown below): the field is a corridor 160 m wide
# along the flight (80 voxels: the guide found a route in it in a coarse field), not the box
# around it (~480 x 480 voxels).
grep -q "field_corridor: {from: \[100.000, -400.000\], to: \[900.000, 400.000\], width: 160.0, route_resolution: 8.0}" \
  "$out/elsewhere/flight/scenario.yaml" || { echo "FAIL: no corridor"; exit 1; }
grep -q "^field          a corridor .* turned 45.0 deg; the guide in a coarse field found a route in it (routed" \
  "$out/fly.log" || { echo "FAIL: $(grep "^field\|^map" "$out/fly.log")"; exit 1; }
ny=$(sed -n 's/^map .*distance field [0-9]* x \([0-9]*\) x [0-9]*,.*/\1/p' "$out/fly.log")
(( ny == 80 )) || { echo "FAIL: the corridor is $ny voxels wide"; exit 1; }
# From the straight line (no guide) the same plan fails: through a ridge.
if "$bin/dmoc-solve" "$out/elsewhere/flight/scenario.yaml" --coarse-to-fine --quiet --no-guide \
  >"$out/unguided.log" 2>&1; then
  echo "FAIL: converged without the guide"; exit 1
fi
grep -q "^status         \(numerical_failure\|iteration_limit\|locally_infeasible\|clearance_violation\)" \
  "$out/unguided.log" || { echo "FAIL: $(grep status "$out/unguided.log")"; exit 1; }

# A DEM with 10 m posts (the same ridges resampled): its map is built at 1 m, heights
# bilinear between posts, and the flight arrives (at the posts' 10 m voxels, windows near
# the goal failed the exact check and the goal was refused short of it).
"$bin/dmoc-terrain" --ridges --ridges-length 1000 --ridges-width 1000 --ridges-count 3 \
  --ridges-seed 7 --resolution 10 --asc-output "$out/posts10.asc" >/dev/null
"$top/tools/dmoc" fly --dem "$out/posts10.asc" --from 100,-400 --to 900,400 \
  --output "$out/posts10" --lockstep >"$out/posts10.log" 2>&1 || {
  echo "FAIL: the 10 m-post flight"; tail -30 "$out/posts10.log"; exit 1; }
grep -q "resolution: 1.000" "$out/posts10/scenario.yaml" || { echo "FAIL: 10 m posts not at 1 m"; exit 1; }
python3 - "$out/posts10" <<'PY'
import json, os, sys
summary = json.load(open(os.path.join(sys.argv[1], "summary.json")))
assert summary["arrived"] is True, summary
assert summary["min_clearance"] > 0.4, summary["min_clearance"]
print("10 m posts: flew %.0f s, min clearance %.2f m, %d of %d replans fell back" % (
    summary["arrival_time_s"], summary["min_clearance"], summary["fallback_plans"],
    summary["replans"]))
PY

# The same flight with only the paper's weights and no bounds: the vehicle's limits and
# shaping (config/vehicle/helicopter.yaml) still give a plan a pilot would accept.
sed -e 's/^  weights: .*/  weights: {w_u: 1.0, w_alpha: 1.0, w_T: 0.0}/' -e '/^  bounds:/d' \
  "$out/posts10/scenario.yaml" >"$out/paper_weights.yaml"
! grep -q "bounds\|w_du\|w_sideslip" "$out/paper_weights.yaml" || { echo "FAIL: sed"; exit 1; }
"$bin/dmoc-solve" "$out/paper_weights.yaml" --coarse-to-fine --quiet --json "$out/paper.json" \
  >"$out/paper.log" 2>&1 || { echo "FAIL: paper weights"; tail -20 "$out/paper.log"; exit 1; }
python3 - "$out/paper.json" <<'PY'
import json, math, sys
plan = json.load(open(sys.argv[1]))
shape = plan["plan_shape"]
assert plan["status"] == "converged" and plan["clearance_ok"] is True, plan["status"]
assert shape["max_tilt_deg"] <= 35.0 * 1.02, shape       # the vehicle's 35 deg
assert shape["max_speed_m_s"] <= 55.0 * 1.02, shape      # and 55 m/s
assert shape["max_rate_rad_s"] <= 5.0 * 1.02, shape
assert shape["max_sideslip_m_s"] <= 3.0, shape            # the nose along the path
assert shape["u_psi_at_bound"] <= 0.05 and shape["u_psi_alternation"] == 0.0, shape
print("paper weights: tilt %.1f deg, speed %.1f m/s, sideslip %.2f m/s, u_psi at bound %.0f %%" % (
    shape["max_tilt_deg"], shape["max_speed_m_s"], shape["max_sideslip_m_s"],
    100 * shape["u_psi_at_bound"]))
PY
echo "dem fly: refusals named, flights arrived (2 m and 10 m posts), paper weights flyable"
