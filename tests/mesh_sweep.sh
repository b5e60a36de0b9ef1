#!/usr/bin/env bash
# Every mesh Assimp can read among Debian's assimp-testmodels (and a few hand-made bad files),
# through `hogel run` on a small grid, one process each: the run must either render (exit 0) or
# refuse the file with exactly one message (exit 2, one line "hogel: error: ..."). A crash, an
# abort, another exit code or a second line fails the sweep. There is no time bound per model (a
# slow machine is not a failure): a hang is caught by ctest's timeout, and then the folder
# ${TMPDIR:-/tmp}/hogel-sweep-*/running/ names the models that were still running.
#
# usage: tests/mesh_sweep.sh HOGEL_BINARY [MODELS_DIR]
set -euo pipefail
trap 'echo "mesh sweep: a command failed at line $LINENO" >&2' ERR

hogel=${1:?usage: mesh_sweep.sh HOGEL_BINARY [MODELS_DIR]}
models=${2:-/usr/share/assimp/models}
work=$(mktemp -d "${TMPDIR:-/tmp}/hogel-sweep-XXXXXX")
mkdir -p "$work/running"
trap 'rm -rf "$work"' EXIT

# Hand-made files that once crashed, hung or ran away (each refused now with a message).
bad="$work/bad"
mkdir -p "$bad"
printf 'ply\nformat ascii 1.0\nelement vertex 9999\n' > "$bad/no_end_header.ply"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n' > "$bad/point_cloud.ply"
printf 'ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n' > "$bad/huge_count.ply"
printf 'OFF\n4000000000 1 0\n0 0 0\n' > "$bad/huge_count.off"
printf 'v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n' > "$bad/nan.obj"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nmtllib missing.mtl\nusemtl none\n' > "$bad/missing_mtl.obj"
: > "$bad/empty.stl"
head -c 4096 /dev/urandom > "$bad/noise.glb"

# The models: every file whose extension Assimp reads (the list `hogel formats` prints).
mapfile -t exts < <("$hogel" formats --mesh-extensions)
list="$work/models.txt"
: > "$list"
while IFS= read -r -d '' f; do
  ext="${f##*.}"
  ext="${ext,,}"
  for e in "${exts[@]}"; do
    if [[ "$ext" == "$e" ]]; then
      printf '%s\n' "$f" >> "$list"
      break
    fi
  done
done < <(find "$models" "$bad" -type f -print0 | sort -z)

probe() {
  local mesh=$1 dir
  dir=$(mktemp -d "$work/job-XXXXXX")
  cat > "$dir/job.toml" <<EOF
[scene]
mesh = "$mesh"
fit = { center_mm = [0.0, 0.0, -2.0], radius_mm = 3.0 }

[hologram]
hogels = [2, 2]
printer = "tiny"

[method]
name = "2pp"
window = [16, 12]

[output]
dir = "$dir/out"
EOF
  local start end code=0 marker
  marker="$work/running/$(basename "$dir")"
  printf '%s\n' "$mesh" > "$marker"
  start=$(date +%s%N)
  "$hogel" run --quiet "$dir/job.toml" > "$dir/log" 2>&1 || code=$?
  end=$(date +%s%N)
  rm -f "$marker"
  local lines verdict=ok
  lines=$(wc -l < "$dir/log")
  if [[ $code -eq 0 ]]; then
    [[ $lines -eq 0 && -f "$dir/out/manifest.json" ]] || verdict="rendered but said $lines lines or wrote no manifest"
  elif [[ $code -eq 2 ]]; then
    [[ $lines -eq 1 ]] && grep -q '^hogel: error: ' "$dir/log" || verdict="exit 2 with $lines lines"
    [[ ! -e "$dir/out/manifest.json" ]] || verdict="refused but left a manifest"
  else
    verdict="exit $code"
  fi
  printf '%s\t%d\t%d\t%s\t%s\n' "$verdict" "$code" $(((end - start) / 1000000)) "$mesh" \
    "$(head -c 160 "$dir/log" | tr '\n\t' '  ')"
  rm -rf "$dir"
}
export -f probe
export hogel work

results="$work/results.tsv"
xargs -a "$list" -d '\n' -P "$(nproc)" -I{} bash -c 'probe "$1"' _ {} > "$results"

total=$(wc -l < "$results")
rendered=$(awk -F'\t' '$1 == "ok" && $2 == 0' "$results" | wc -l)
refused=$(awk -F'\t' '$1 == "ok" && $2 == 2' "$results" | wc -l)
failed=$(awk -F'\t' '$1 != "ok"' "$results" | wc -l)
# (One awk, no `sort | head`: under pipefail, head closing the pipe early kills sort with SIGPIPE.)
slowest=$(awk -F'\t' '$3 + 0 >= max { max = $3 + 0; name = $4 } END { printf "%.1f s (%s)", max / 1000, name }' "$results")
echo "mesh sweep: $total files: $rendered render, $refused refused with one message, $failed failed; slowest $slowest"
if [[ $failed -gt 0 ]]; then
  awk -F'\t' '$1 != "ok" {print "FAILED: " $4 ": " $1 ": " $5}' "$results"
  exit 1
fi
