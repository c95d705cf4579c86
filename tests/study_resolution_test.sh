#!/usr/bin/env bash
# dmoc-study resolution on scenario A, small: the orders of the replay error it reports and
# the invariants of the spin, asserted on its JSON.
set -euo pipefail
bin=$1
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$bin/dmoc-study" resolution --scenarios "$top/config/scenarios/a_reach.yaml" --N 16,32 \
  --reference-N 128 --spin-seconds 500 --json "$out/study.json" >/dev/null
python3 - "$out/study.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
(a,) = d["scenarios"]
variants = {v["name"]: v for v in a["variants"]}
assert set(variants) == {"cayley_dmoc", "cayley_dmoc_average", "exponential_dmoc", "trapezoidal",
                         "hermite_simpson"}, variants.keys()
for v in variants.values():
    assert v["reference"]["status"] == "converged" and v["reference"]["N"] == 128, v["reference"]
    assert all(r["status"] == "converged" for r in v["rows"]), [r["status"] for r in v["rows"]]
# The transcriptions discretize one problem: their fine references agree (329.36, 329.34).
dmoc, collocation = variants["cayley_dmoc"]["reference"]["cost"], variants["trapezoidal"]["reference"]["cost"]
assert abs(dmoc - collocation) < 5e-4 * dmoc, (dmoc, collocation)
# The replay error from N = 16 to 32: second order with exact end conditions (x3.6 DMOC,
# x3.9 collocation measured), first order with the paper's (x1.85).
def ratio(name):
    rows = {r["N"]: r["replay"]["end_position_m"] for r in variants[name]["rows"]}
    return rows[16] / rows[32]
assert ratio("cayley_dmoc") > 3.0 and ratio("trapezoidal") > 3.0, (ratio("cayley_dmoc"), ratio("trapezoidal"))
assert ratio("exponential_dmoc") > 3.0, ratio("exponential_dmoc")
assert ratio("cayley_dmoc_average") < 2.5, ratio("cayley_dmoc_average")
# Hermite-Simpson: fourth order (x19.9 measured) and below the trapezoid at both N.
assert ratio("hermite_simpson") > 8.0, ratio("hermite_simpson")
for N in (16, 32):
    rows = {name: {r["N"]: r["replay"]["end_position_m"] for r in variants[name]["rows"]}
            for name in ("hermite_simpson", "trapezoidal")}
    assert rows["hermite_simpson"][N] < rows["trapezoidal"][N], (N, rows)
# The spin: DMOC conserves the discrete momentum to round-off and its energy error does not
# grow; RK4's momentum drifts (its error over the run well above its first tenth's).
spin = d["spin"]
for name in ("cayley_dmoc", "exponential_dmoc"):
    assert spin[name]["momentum_error"] < 1e-12, spin[name]
    assert spin[name]["energy_error"] <= 1.01 * spin[name]["energy_error_first_tenth"], spin[name]
rk4 = spin["rk4"]
assert rk4["momentum_error"] > 1e-6 and rk4["momentum_error"] > 3 * rk4["momentum_error_first_tenth"], rk4
print("study: ratios", ratio("cayley_dmoc"), ratio("trapezoidal"), ratio("cayley_dmoc_average"),
      ratio("hermite_simpson"))
PY
