#!/usr/bin/env bash
# Adaptive DPP against uniform DPP at the same finest level, on the report scenes at the seed
# printer (the duck, the heavy mesh, the built-in demo, the deep scene; default the first two):
# uniform `level = L` and `adaptive = { max_level = L, tolerance = T }` for each T, alternated in
# one session. Prints, per scene and tolerance, the ratios adaptive/uniform of samples (traced +
# culled lines), trace thread time and total wall (median and range over the rounds), and the mean
# view PSNR against ground truth over a 3 x 3 sweep of eyes (`hogel preview --sweep --subsamples 8
# --exact`: the eye resolves inside hogels) for both, with the difference.
#
#   bench/adaptive_vs_uniform.sh [--hogels N] [--rounds R] [--level L] [--tolerances "T1 T2"]
#                                [--scenes "duck heavy demo deep"]
#
# Makes the heavy mesh (out/heavy/wuson-heavy.ply) first when it is missing.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
rounds=2 n=8 level=7 tolerances="0.01 0.04" scenes="duck heavy"
while [ $# -gt 0 ]; do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --hogels) n="$2"; shift 2 ;;
    --level) level="$2"; shift 2 ;;
    --tolerances) tolerances="$2"; shift 2 ;;
    --scenes) scenes="$2"; shift 2 ;;
    *) echo "usage: $0 [--hogels N] [--rounds R] [--level L] [--tolerances \"T1 T2\"] [--scenes \"duck heavy\"]" >&2; exit 2 ;;
  esac
done
hogel="$root/build/bin/hogel"
mesh="$root/out/heavy/wuson-heavy.ply"
if [[ " $scenes " == *" heavy "* ]] && [ ! -f "$mesh" ]; then
  mkdir -p "$(dirname "$mesh")"
  "$root/build/bin/hogel_make_heavy_mesh" /usr/share/assimp/models/PLY/Wuson.ply "$mesh"
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# job SCENE NAME METHOD_KEYS: the scene's job with N x N hogels, the given [method] and a fresh folder.
job() {
  local base
  case "$1" in
    duck) base="$root/jobs/duck-dpp.toml" ;;
    heavy) base="$root/jobs/heavy.toml" ;;
    demo|deep) base="$root/jobs/$1.toml" ;;
    *) echo "unknown scene $1 (duck, heavy, demo, deep)" >&2; exit 2 ;;
  esac
  python3 - "$base" "$work/$1-$2" "$n" "$3" "$mesh" > "$work/$1-$2.toml" <<'PY'
import re, sys
base, out, n, method, mesh = sys.argv[1:]
text = open(base).read()
text = re.sub(r"hogels = \[16, 16\]", "hogels = [%s, %s]" % (n, n), text)
text = re.sub(r'^mesh = "\.\./out/heavy/wuson-heavy\.ply"', 'mesh = "%s"' % mesh, text, flags=re.M)
text = re.sub(r"^dir = .*", 'dir = "%s"' % out, text, flags=re.M)
text = re.sub(r"^\[method\]\n(?:(?!\[).*\n)*", "[method]\nname = \"dpp\"\nkernel = \"linear\"\n%s\n\n" % method, text, flags=re.M)
print(text)
PY
}
stat() { python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(eval(sys.argv[2], {}, s))" "$1/stats.json" "$2"; }
psnr() { python3 -c "import json,sys; v=json.load(open(sys.argv[1]))['views']; print(sum(x['psnr_db'] for x in v)/len(v))" "$1/preview/metrics.json"; }
median() { printf '%s\n' $1 | sort -g | awk '{a[NR]=$1} END {printf "%.3f [%.3f, %.3f]", a[int((NR+1)/2)], a[1], a[NR]}'; }
for scene in $scenes; do
  job "$scene" uniform "level = $level"
  for t in $tolerances; do job "$scene" "t$t" "adaptive = { max_level = $level, tolerance = $t }"; done
  declare -A samples=() trace=() wall=()
  for r in $(seq 1 "$rounds"); do
    for config in uniform $(printf 't%s ' $tolerances); do
      rm -rf "${work:?}/$scene-$config"
      "$hogel" run --quiet "$work/$scene-$config.toml" > /dev/null
    done
    for t in $tolerances; do
      a="$work/$scene-uniform" b="$work/$scene-t$t"
      samples[$t]+="$(echo "$(stat "$b" 'samples_traced + lines_culled') / $(stat "$a" 'samples_traced + lines_culled')" | bc -l) "
      trace[$t]+="$(echo "$(stat "$b" trace_thread_s) / $(stat "$a" trace_thread_s)" | bc -l) "
      wall[$t]+="$(echo "$(stat "$b" total_wall_s) / $(stat "$a" total_wall_s)" | bc -l) "
    done
  done
  for config in uniform $(printf 't%s ' $tolerances); do
    "$hogel" preview --quiet --sweep --grid 3x3 --subsamples 8 --exact --no-floor "$work/$scene-$config" > /dev/null
  done
  u=$(psnr "$work/$scene-uniform")
  printf '%s, %dx%d hogels, uniform level %d: %s samples per hogel, trace %.2f s, wall %.2f s, view PSNR %.2f dB\n' \
    "$scene" "$n" "$n" "$level" "$(stat "$work/$scene-uniform" directions)" \
    "$(stat "$work/$scene-uniform" trace_thread_s)" "$(stat "$work/$scene-uniform" total_wall_s)" "$u"
  for t in $tolerances; do
    b="$work/$scene-t$t" p=$(psnr "$work/$scene-t$t")
    printf '  tolerance %s: samples per hogel %s..%s (by level %s); adaptive/uniform samples %s, trace %s, wall %s; view PSNR %.2f dB (%+.2f dB)\n' \
      "$t" "$(stat "$b" adaptive_samples_min)" "$(stat "$b" adaptive_samples_max)" "$(stat "$b" adaptive_samples_by_level)" \
      "$(median "${samples[$t]}")" "$(median "${trace[$t]}")" "$(median "${wall[$t]}")" "$p" "$(echo "$p - $u" | bc -l)"
  done
  unset samples trace wall
done
echo "rounds: $rounds; load: $(cut -d' ' -f1-3 /proc/loadavg)"
