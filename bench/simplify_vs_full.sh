#!/usr/bin/env bash
# Mesh simplification on a heavy mesh: the same 2PP job (jobs/heavy.toml: 3.8 M triangles, seed
# printer) with scene.simplify = "none" and "auto", alternated A B A B in one session, compared by
# the ratios auto/none of BVH build, trace thread time and total wall (from each run's stats);
# then, when `hogel report compare` has run on the heavy job (REPORT, the folder holding
# compare.json), the view error of 2PP W/4 on the full and the simplified mesh.
#
#   bench/simplify_vs_full.sh [--hogels N] [--rounds R] [--report DIR]
#
# Makes the heavy mesh (out/heavy/wuson-heavy.ply) first when it is missing.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
rounds=3 n=8 report=""
while [ $# -gt 0 ]; do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --hogels) n="$2"; shift 2 ;;
    --report) report="$2"; shift 2 ;;
    *) echo "usage: $0 [--hogels N] [--rounds R] [--report DIR]" >&2; exit 2 ;;
  esac
done
hogel="$root/build/bin/hogel"
mesh="$root/out/heavy/wuson-heavy.ply"
if [ ! -f "$mesh" ]; then
  mkdir -p "$(dirname "$mesh")"
  "$root/build/bin/hogel_make_heavy_mesh" /usr/share/assimp/models/PLY/Wuson.ply "$mesh"
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for mode in none auto; do
  sed -e "s/hogels = \[16, 16\]/hogels = [$n, $n]/" -e "s|^mesh = .*|mesh = \"$mesh\"|" \
    -e "s|^dir = .*|dir = \"$work/$mode\"|" -e "s|^background = .*|&\nsimplify = \"$mode\"|" \
    "$root/jobs/heavy.toml" > "$work/$mode.toml"
done
stat() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1/stats.json" "$2"; }
declare -A ratios
for r in $(seq 1 "$rounds"); do
  for mode in none auto; do
    rm -rf "${work:?}/$mode"
    "$hogel" run --quiet "$work/$mode.toml" > /dev/null
  done
  line="round $r:"
  for key in bvh_build_s trace_thread_s total_wall_s; do
    a=$(stat "$work/none" "$key") b=$(stat "$work/auto" "$key")
    ratio=$(echo "$b / $a" | bc -l)
    ratios[$key]+="$ratio "
    line+=$(printf ' %s %.3f -> %.3f s (%.3f)' "$key" "$a" "$b" "$ratio")
  done
  echo "$line"
done
simplify=$(stat "$work/auto" simplify_s) load=$(stat "$work/auto" scene_load_s)
printf 'triangles %s -> %s; simplification %.2f s, %.0f%% of the scene load (%.2f s, which holds it), error reached %.3f mm (bound %.3f mm)\n' \
  "$(stat "$work/auto" triangles_before_simplify)" "$(stat "$work/auto" triangles)" \
  "$simplify" "$(echo "100 * $simplify / $load" | bc -l)" "$load" \
  "$(stat "$work/auto" simplify_error_mm)" "$(stat "$work/auto" simplify_bound_max_mm)"
for key in bvh_build_s trace_thread_s total_wall_s; do
  sorted=$(printf '%s\n' ${ratios[$key]} | sort -g)
  printf 'auto/none %-15s median %.3f [%.3f, %.3f] over %d rounds\n' "$key" \
    "$(echo "$sorted" | sed -n "$(( (rounds + 1) / 2 ))p")" "$(echo "$sorted" | head -1)" "$(echo "$sorted" | tail -1)" "$rounds"
done
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
if [ -n "$report" ]; then
  python3 - "$report/compare.json" <<'PY'
import json, sys
rows = {r["name"]: r for r in json.load(open(sys.argv[1]))["configurations"]}
for n, r in rows.items():
    if "-simplify-" in n:
        full = rows[n.split("-simplify-")[0]]  # the same configuration on the full mesh
        print("%s: %d triangles, view PSNR %.2f dB (full mesh %.2f dB: %+.2f dB), over the floor %.2f dB (full %.2f dB)"
              % (n, r["triangles"], r["view_psnr_db"], full["view_psnr_db"], r["view_psnr_db"] - full["view_psnr_db"],
                 r["over_floor_db"], full["over_floor_db"]))
PY
fi
