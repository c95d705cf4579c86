#!/usr/bin/env bash
# The impaired LAN of a real-time fleet (tools/scripts/fleet with an impairment:
# dmoc-fleet-relay between the vehicles' namespaces): two vehicles swap over 100 ms of
# delay, 20 % loss, 10 % duplicates and vehicle 1 cut off for a second mid-swap. The relay
# did what it was told (every datagram between them offered to the model, never delivered
# sooner than the delay, the outage cut, duplicates sent, nothing failed to send), the
# logger heard both vehicles directly, both arrived, and no instant came below d_v.
# usage: tests/fleet_relay_test.sh BIN_DIR   (exit 77: skipped)
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=$1
cd "$top"
# shellcheck source=tests/namespace.sh
source tests/namespace.sh
dmoc_require_namespaces "fleet relay test"
out=$(mktemp -d /tmp/dmoc-fleet-relay-test.XXXXXX)
trap 'rm -rf "$out"' EXIT
status=0
DMOC_BIN=$bin tools/scripts/fleet --fleet config/fleets/circle.yaml --vehicles 2 --seed 3 \
  --output "$out" --timeout 30 --delay 100 --loss 20 --duplicate 10 --outage 1:4-5 || status=$?
if [[ $status -ne 0 ]]; then
  echo "fleet relay test: the fleet failed ($status)" >&2
  cat "$out"/*.log "$out"/vehicle_*/*.log >&2 || true
  exit 1
fi
"$bin/dmoc-log-check" "$out/fleet.lcmlog" --expect DMOC_STATE_1:1 --expect DMOC_STATE_2:1 \
  --expect DMOC_TRAFFIC:1
/usr/bin/python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
sep = s["separation"]
assert sep["violations"] == 0 and sep["min_separation_m"] >= sep["d_v_m"], sep
for v in s["vehicles"]:
    assert v["arrived"], v
n = s["network"]
assert n["links"] == 2 and n["offered"] > 1000, n
assert n["send_errors"] == 0 and n["overflowed"] == 0, n
# Independent 20 % loss over >1000 datagrams, and a 1 s cut of one of two vehicles' links.
assert 0.15 * (n["offered"] - n["cut"]) < n["lost"] < 0.25 * (n["offered"] - n["cut"]), n
assert n["cut"] > 0 and n["duplicated"] > 0, n
delivered = n["offered"] - n["lost"] - n["cut"] + n["duplicated"]
# Every datagram the model delivered went out, but those still delayed at the end; and
# those before the flight's start and from the hub, unimpaired.
sent = n["measured_delay_ms"]["datagrams"]
assert sent == delivered + n["unimpaired"] - n["in_flight_at_end"], n
# The model's delay is the fixed 100 ms; none went through sooner.
assert n["delay_ms"]["p50"] == 100.0 and n["delay_ms"]["max"] == 100.0, n
assert n["measured_delay_ms"]["p50"] >= 100.0, n
print("fleet relay test: closest %.2f m; %d datagrams, %.1f %% lost or cut, delay p50 %.1f ms" % (
    sep["min_separation_m"], n["offered"], n["lost_percent"], n["measured_delay_ms"]["p50"]))
PY
