#!/usr/bin/env bash
# scripts/slurm/hogel-array.sbatch against a real single-node Slurm started for the test
# (tests/slurm/local_slurm.sh): a 3-task array renders a job into one folder, its dependent merge
# writes the manifest, and the output is the bytes of a single run; with MPI built,
# scripts/slurm/hogel-mpi.sbatch with 2 tasks gives the same bytes. Exits 77 (skipped, with the
# reason) where Slurm cannot start.
# Usage: slurm_test.sh HOGEL_BINARY [with-mpi]
set -euo pipefail
hogel=$(readlink -f "$1")
with_mpi=${2:-}
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
status=0
env=$("$root/tests/slurm/local_slurm.sh" start "$work/slurm") || status=$?
if [ "$status" -ne 0 ]; then
  rm -rf "$work"
  exit "$status"
fi
eval "$env"
trap '"$root/tests/slurm/local_slurm.sh" stop "$work/slurm"; rm -rf "$work"' EXIT
fail() { echo "slurm test: $*" >&2; for f in "$work"/*.log; do echo "--- $f" >&2; cat "$f" >&2; done; exit 1; }

cat > "$work/job.toml" <<JOB
[scene]
builtin = "demo"
[hologram]
hogels = [6, 5]
printer = "tiny"
[method]
name = "2pp"
window = [32, 24]
[output]
dir = "$work/single"
JOB
files() { (cd "$1" && find . -type f ! -name stats.json ! -name job.resolved.toml ! -path './cache/*' ! -path './shards/*' | sort | xargs md5sum); }
"$hogel" run --quiet "$work/job.toml"

cd "$work"
HOGEL="$hogel" HOGEL_THREADS=1 sbatch --wait --array=0-2 --cpus-per-task=1 --output="$work/task-%a.log" \
  "$root/scripts/slurm/hogel-array.sbatch" "$work/job.toml" "$work/array" > "$work/sbatch.log" 2>&1 ||
  fail "the array job failed"
# The merge job runs once the array has succeeded: wait until the queue is empty (no deadline;
# ctest's timeout catches a hang).
while [ -n "$(squeue -h 2> /dev/null)" ]; do sleep 0.5; done
[ -f "$work/array/manifest.json" ] || fail "the merge job wrote no manifest (queue: $(squeue 2>&1))"
for t in 0 1 2; do
  [ -f "$work/array/shards/$(printf '%04d-%04d' $((t * 5 / 3)) $(((t + 1) * 5 / 3))).stats.json" ] || fail "task $t left no shard stats"
done
cmp "$work/single/manifest.json" "$work/array/manifest.json" || fail "another manifest"
diff <(files "$work/single") <(files "$work/array") > /dev/null || fail "other files"
what="a 3-task array and its dependent merge"
if [ "$with_mpi" = with-mpi ] && command -v mpirun > /dev/null; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # CI runs as root
  export ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0"              # Open MPI's own leaks
  HOGEL="$hogel" HOGEL_THREADS=1 sbatch --wait --ntasks=2 --cpus-per-task=1 --output="$work/mpi.log" \
    "$root/scripts/slurm/hogel-mpi.sbatch" "$work/job.toml" "$work/mpi" > "$work/sbatch-mpi.log" 2>&1 ||
    fail "the MPI job failed"
  cmp "$work/single/manifest.json" "$work/mpi/manifest.json" || fail "MPI: another manifest"
  diff <(files "$work/single") <(files "$work/mpi") > /dev/null || fail "MPI: other files"
  [ "$(grep -c '"job_hash"' "$work/mpi/stats.json")" -eq 3 ] || fail "MPI: stats.json should hold the total and 2 ranks"
  what="$what, and a 2-task MPI job,"
fi
echo "slurm test: $what wrote the single run's bytes"
