#!/usr/bin/env bash
# MPI overhead: the same job as 1 process x 2 threads and as `mpirun -np 2` x 1 thread, alternated
# A B A B in one session (this shared machine's speed drifts), compared by total wall time; then
# `hogel merge` + `hogel verify` time per 1000 hogels on jobs rendered as 4 shards.
#
#   bench/mpi_vs_threads.sh [--hogels N] [--rounds R] [--hogel PATH]
#
# The job: the built-in demo scene on the seed printer (1280 x 1024 per hogel), 2PP 320 x 256,
# N x N hogels (default 8). Skipped (exit 0, with a message) without mpirun.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
rounds=3 n=8 hogel="$root/build/bin/hogel"
while [ $# -gt 0 ]; do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --hogels) n="$2"; shift 2 ;;
    --hogel) hogel="$2"; shift 2 ;;
    *) echo "usage: $0 [--hogels N] [--rounds R] [--hogel PATH]" >&2; exit 2 ;;
  esac
done
command -v mpirun > /dev/null || { echo "skipped: mpirun not found (Debian: openmpi-bin)"; exit 0; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed -e "s/hogels = \[16, 16\]/hogels = [$n, $n]/" -e "s|^dir = .*|dir = \"$work/out\"|" \
  -e 's|^builtin = .*|builtin = "demo"|' "$root/jobs/demo.toml" > "$work/job.toml"
seconds() { local t0 t1; t0=$(date +%s.%N); "$@" > /dev/null 2>&1; t1=$(date +%s.%N); echo "$t1 - $t0" | bc -l; }
ratios=()
for r in $(seq 1 "$rounds"); do
  a=$(seconds "$hogel" run --quiet -j 2 "$work/job.toml" --out "$work/threads")
  b=$(seconds mpirun --oversubscribe --bind-to none -np 2 "$hogel" run --quiet -j 1 "$work/job.toml" --out "$work/mpi")
  cmp -s "$work/threads/manifest.json" "$work/mpi/manifest.json" || { echo "outputs differ" >&2; exit 1; }
  ratio=$(echo "$b / $a" | bc -l)
  ratios+=("$ratio")
  printf 'round %d: 1 process x 2 threads %.2f s, 2 ranks x 1 thread %.2f s, ratio mpi/threads %.3f\n' "$r" "$a" "$b" "$ratio"
done
sorted=$(printf '%s\n' "${ratios[@]}" | sort -g)
printf 'mpi/threads wall: median %.3f [%.3f, %.3f] over %d rounds (load: %s)\n' \
  "$(echo "$sorted" | sed -n "$(( (rounds + 1) / 2 ))p")" "$(echo "$sorted" | head -1)" "$(echo "$sorted" | tail -1)" \
  "$rounds" "$(cut -d' ' -f1-3 /proc/loadavg)"

# Merge and verify: 4 shards of a 40 x 25 = 1000-hogel job on the small test printer (64 x 48 PNG
# per hogel, plus the preview pyramid), and the seed-printer job above (64 hogels of 1280 x 1024).
per_1000() {  # DIR HOGELS LABEL
  local m v files bytes
  m=$(seconds "$hogel" merge --quiet "$1")
  v=$(seconds "$hogel" verify --quiet "$1")
  files=$(grep -c '"xxh3"' "$1/manifest.json")
  bytes=$(du -sb "$1" | cut -f1)
  printf '%s: merge %.3f s, verify %.3f s for %d hogels (%d files, %d MB); per 1000 hogels merge %.2f s, verify %.2f s\n' \
    "$3" "$m" "$v" "$2" "$files" "$((bytes / 1000000))" "$(echo "$m * 1000 / $2" | bc -l)" "$(echo "$v * 1000 / $2" | bc -l)"
}
for i in 0 1 2 3; do "$hogel" run --quiet "$work/job.toml" --out "$work/shards" --shard "$i/4"; done
per_1000 "$work/shards" $((n * n)) "seed printer"
sed -e "s/hogels = \[$n, $n\]/hogels = [40, 25]/" -e 's/printer = "seed-2mm"/printer = "tiny"/' \
  -e 's/window = \[320, 256\]/window = [32, 24]/' "$work/job.toml" > "$work/small.toml"
for i in 0 1 2 3; do "$hogel" run --quiet "$work/small.toml" --out "$work/small" --shard "$i/4"; done
per_1000 "$work/small" 1000 "small printer"
