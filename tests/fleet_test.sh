#!/usr/bin/env bash
# The fleet over udpm: four vehicles cross the circle to their antipodes
# (tools/scripts/fleet --lockstep: dmoc-fleet-clock, the one coordinator, steps all the
# simulators and waits for every planner; traffic between planners is not synchronized
# with it, so runs differ a little),
# each vehicle's simulator and planner in a namespace of its own, joined by a bridge
# (ttl=1). All arrive at their own goals (a goal for one moves that one only: each mission
# waits for its own vehicle at its own goal), traffic crossed the bridge, every message
# decoded, the separation monitor found no instant below d_v, and the summary sets the
# flown cost (18) against the joint reference's (the four planned as one NLP).
# usage: tests/fleet_test.sh BIN_DIR   (exit 77: skipped)
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=$1
cd "$top"
# shellcheck source=tests/namespace.sh
source tests/namespace.sh
dmoc_require_namespaces "fleet test"
out=$(mktemp -d /tmp/dmoc-fleet-test.XXXXXX)
trap 'rm -rf "$out"' EXIT
status=0
DMOC_BIN=$bin tools/scripts/fleet --fleet config/fleets/circle.yaml --vehicles 4 --seed 2 \
  --lockstep --output "$out" --timeout 20 || status=$?
if [[ $status -ne 0 ]]; then
  echo "fleet test: the fleet failed ($status)" >&2
  cat "$out"/*.log "$out"/vehicle_*/*.log >&2 || true
  exit 1
fi
"$bin/dmoc-log-check" "$out/fleet.lcmlog" --expect DMOC_STATE_1:1 --expect DMOC_STATE_4:1 \
  --expect DMOC_PLAN_4:1 --expect DMOC_TRAFFIC:1
/usr/bin/python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
sep = s["separation"]
assert sep["violations"] == 0 and sep["min_separation_m"] >= sep["d_v_m"], sep
assert len(s["vehicles"]) == 4, s["vehicles"]
for v in s["vehicles"]:
    assert v["arrived"], v
    assert v["undecodable_states"] == 0, v
    assert v["report"]["undecodable_messages"] == 0, v["report"]
    assert v["report"]["arrived"], v["report"]
    assert v["cost"] > 0, v
cost = s["cost"]
assert cost["reference"] == "converged", cost
assert abs(cost["flown"] - sum(v["cost"] for v in s["vehicles"])) < 1e-6 * cost["flown"], cost
assert cost["joint_closest_m"] >= 2.4, cost  # d_v plus both hulls' radii, 2.42 m
assert abs(cost["flown_over_joint"] - cost["flown"] / cost["joint"]) < 1e-12, cost
print("fleet test: closest %.2f m, arrived in %s s, cost %.3f of the joint reference's" % (
    sep["min_separation_m"], [round(v["arrival_time_s"], 2) for v in s["vehicles"]],
    cost["flown_over_joint"]))
PY
