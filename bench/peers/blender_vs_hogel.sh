#!/usr/bin/env bash
# Peer benchmark: hogel's `direct` method against Blender Cycles on the same scene and hogel set,
# in the same session, alternated A B A B (this shared 2-vCPU machine's speed drifts).
#
#   bench/peers/blender_vs_hogel.sh [--hogels N] [--rounds R] [--threads T] [--hogel PATH]
#
# The scene: Debian's assimp-testmodels 2CylinderEngine (glTF, 121 k triangles) fitted into a
# 12 mm sphere 14 mm behind the plate; the seed printer at 320 x 256 pixels per hogel
# (bench/peers/seed-320x256.toml); N x N hogels (default 16 x 16), one line per pixel. Blender gets
# one camera per hogel at 1 sample per pixel, direct light only, no shadows, no denoising, one LZW
# TIFF per hogel (bench/peers/blender_direct.py says what matches and what does not).
#
# Compared: hogels per second while rendering, each side's scene load and BVH build excluded —
# hogel's stats.json render_wall_s; Blender's frames after the first (the first builds the BVH;
# persistent data keeps it), timed from the moments each frame's file was written.
# Skipped, with a message and exit status 0, when Blender is not installed (Debian: `apt install
# blender python3-numpy`).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
hogels=16 rounds=3 threads=2 hogel="$root/build/bin/hogel"
while [ $# -gt 0 ]; do
  case "$1" in
    --hogels) hogels="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --hogel) hogel="$2"; shift 2 ;;
    *) echo "usage: $0 [--hogels N] [--rounds R] [--threads T] [--hogel PATH]" >&2; exit 2 ;;
  esac
done
if ! command -v blender > /dev/null; then
  echo "blender_vs_hogel: skipped: Blender is not installed (Debian: apt install blender python3-numpy)"
  exit 0
fi
if blender -b --factory-startup --python-expr "import numpy" 2>&1 | grep -q "ModuleNotFoundError"; then
  echo "blender_vs_hogel: skipped: Blender's glTF importer needs numpy (Debian: apt install python3-numpy)"
  exit 0
fi
[ -x "$hogel" ] || { echo "blender_vs_hogel: $hogel not found; build first (scripts/build.sh)" >&2; exit 1; }
mesh=/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb
[ -f "$mesh" ] || { echo "blender_vs_hogel: $mesh not found (Debian: apt install assimp-testmodels)" >&2; exit 1; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cat > "$work/job.toml" <<JOB
[scene]
mesh = "$mesh"
fit = { center_mm = [0.0, 0.0, -14.0], radius_mm = 12.0 }
[hologram]
hogels = [$hogels, $hogels]
printer = "$here/seed-320x256.toml"
[method]
name = "direct"
[output]
dir = "$work/hogel-out"
JOB

echo "blender_vs_hogel: $(blender --version 2> /dev/null | head -1), $("$hogel" --version), $hogels x $hogels hogels of 320 x 256, $threads threads, $rounds rounds"
ours=() theirs=()
for round in $(seq "$rounds"); do
  rm -rf "$work/hogel-out" "$work/blender-out"
  "$hogel" run "$work/job.toml" -j "$threads" -q
  ours+=("$(python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(s['hogels'] / s['render_wall_s'])" "$work/hogel-out/stats.json")")
  blender -b --factory-startup --python "$here/blender_direct.py" -- "$mesh" 0 0 -14 12 \
    "$hogels" "$hogels" 2 110 98 320 256 "$threads" "$work/blender-out" > "$work/blender.log" 2>&1 ||
    { tail -20 "$work/blender.log" >&2; echo "blender_vs_hogel: Blender failed" >&2; exit 1; }
  frames=$(ls "$work/blender-out" | wc -l)
  [ "$frames" -eq $((hogels * hogels)) ] ||
    { echo "blender_vs_hogel: Blender wrote $frames files, expected $((hogels * hogels))" >&2; exit 1; }
  theirs+=("$(python3 -c "
import sys
t = [float(l.split()[3]) for l in open(sys.argv[1]) if l.startswith('frame ') and ' done ' in l]
print((len(t) - 1) / (t[-1] - t[0]))" "$work/blender.log")")
  printf '  round %d: hogel %.1f hogels/s, Blender Cycles %.1f hogels/s\n' "$round" "${ours[-1]}" "${theirs[-1]}"
done
python3 - "${ours[*]}" "${theirs[*]}" <<'PY'
import statistics, sys
ours = [float(x) for x in sys.argv[1].split()]
theirs = [float(x) for x in sys.argv[2].split()]
ratios = [a / b for a, b in zip(ours, theirs)]
print(f"  median: hogel {statistics.median(ours):.1f} hogels/s, Blender {statistics.median(theirs):.1f} hogels/s; "
      f"hogel / Blender = {statistics.median(ratios):.1f} [{min(ratios):.1f}, {max(ratios):.1f}]")
PY
