#!/usr/bin/env bash
# tools/scripts/plot on a canyon plan (terrain and vehicle drawn) and tools/scripts/plot_study on a small
# study: each figure is written and is a PNG of a sensible size.
set -euo pipefail
bin=$1
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$bin/dmoc-solve" "$top/config/scenarios/canyon.yaml" --quiet --refinements 0 --json "$out/canyon.json" >/dev/null || true
python3 - "$out/canyon.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert len(d["body_hull"]) == 12, d["body_hull"]
z = d["terrain"]["z"]
# The heightmap interpolates the zero crossing: heights off the half-voxel grid exist.
assert any(abs(v * 4 - round(v * 4)) > 1e-3 for row in z for v in row), "heights are voxel steps"
PY
"$top/tools/scripts/plot" "$out/canyon.json" --output "$out/plots" >/dev/null
"$bin/dmoc-study" resolution --scenarios "$top/config/scenarios/a_reach.yaml" --N 8,16 \
  --reference-N 32 --spin-seconds 0 --json "$out/study.json" >/dev/null
"$top/tools/scripts/plot_study" "$out/study.json" --output "$out/plots/resolution.png" >/dev/null
for f in canyon_3d canyon_views canyon_state canyon_controls resolution; do
  png="$out/plots/$f.png"
  [[ -s "$png" ]] || { echo "missing $png" >&2; exit 1; }
  [[ $(head -c 8 "$png" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || { echo "$png is not a PNG" >&2; exit 1; }
  (( $(stat -c %s "$png") > 20000 )) || { echo "$png is too small" >&2; exit 1; }
done
echo "plots written"
